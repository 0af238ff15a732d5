//! `raygait irjp`: change a skeleton's inter-radial joint pattern and write
//! the new skeleton.

use super::simulate::load;
use anyhow::Context;
use clap::Args;
use raygait::geometry::irjp::{
    apply_pattern, default_pivot, length_change, slide_many, IrjpOptions, Pattern,
};
use raygait::io::write_atomic;
use raygait::request::{parse_pair, Fin};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Args)]
pub struct IrjpArgs {
    #[command(flatten)]
    input: Fin,
    /// Rotate the joint lines by this angle (degrees; positive turns lines
    /// parallel to the body outward toward the tail).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    alpha: f64,
    /// Scale the spacing of the joint lines about the pivot by this factor.
    #[arg(long, default_value_t = 1.0)]
    spacing: f64,
    /// Pivot as u,v (u = x/span, v = (y - y_min)/chord). Default: mean root
    /// x, mid-chord.
    #[arg(long, value_parser = parse_pair, allow_hyphen_values = true)]
    pivot: Option<[f64; 2]>,
    /// Slide one joint along its radial: RADIAL:JOINT:MM (positive toward
    /// the margin). Repeatable; applied after --alpha/--spacing.
    #[arg(long, value_parser = parse_slide, allow_hyphen_values = true)]
    slide: Vec<(usize, usize, f64)>,
    /// Shortest segment allowed, as a fraction of the radial's median segment.
    #[arg(long, default_value_t = 0.1)]
    min_segment_fraction: f64,
    /// The joint table CSV to write.
    #[arg(long, alias = "out", value_name = "FILE")]
    out_file: PathBuf,
}

fn parse_slide(s: &str) -> Result<(usize, usize, f64), String> {
    let bad = || format!("`{s}`: expected RADIAL:JOINT:MM, e.g. 12:5:0.5");
    let mut it = s.split(':');
    let (r, j, d) = (it.next(), it.next(), it.next());
    if it.next().is_some() {
        return Err(bad());
    }
    let r: usize = r.ok_or_else(bad)?.trim().parse().map_err(|_| bad())?;
    let j: usize = j.ok_or_else(bad)?.trim().parse().map_err(|_| bad())?;
    let d: f64 = d.ok_or_else(bad)?.trim().parse().map_err(|_| bad())?;
    if !d.is_finite() {
        return Err(bad());
    }
    Ok((r, j, d))
}

/// Runs `irjp`.
pub fn run(a: IrjpArgs) -> anyhow::Result<ExitCode> {
    let (skel, _) = load(&a.input)?;
    let src = a.input.file();
    let opts = IrjpOptions {
        min_segment_fraction: a.min_segment_fraction,
    };
    let pivot = a.pivot.unwrap_or_else(|| default_pivot(&skel));
    let pattern = Pattern {
        alpha: a.alpha.to_radians(),
        spacing: a.spacing,
        pivot: Some(pivot),
    };
    let mut out = apply_pattern(&skel, &pattern, &opts, src)?;
    if !a.slide.is_empty() {
        out = slide_many(&out, &a.slide, &opts, src)?;
    }
    let mut moved = (0.0f64, 1, 0);
    for r in 1..=skel.radials() {
        for j in 0..=skel.segments(r) {
            let d = (out.rest_joint(r, j) - skel.rest_joint(r, j)).norm();
            if d > moved.0 {
                moved = (d, r, j);
            }
        }
    }
    let (dl, dl_r) = length_change(&skel, &out);
    let mut header: Vec<String> = raygait::io::read_text(src)
        .map(|t| {
            t.lines()
                .take_while(|l| l.starts_with('#'))
                .map(|l| format!("source: {}", l.trim_start_matches('#').trim()))
                .collect()
        })
        .unwrap_or_default();
    let mut command = format!(
        "raygait irjp --skeleton {} --alpha {} --spacing {} --pivot {},{}",
        src.display(),
        a.alpha,
        a.spacing,
        pivot[0],
        pivot[1]
    );
    for (r, j, d) in &a.slide {
        command.push_str(&format!(" --slide {r}:{j}:{d}"));
    }
    command.push_str(&format!(
        " --min-segment-fraction {} --out-file {}",
        a.min_segment_fraction,
        a.out_file.display()
    ));
    header.insert(
        0,
        format!(
            "IRJP changed from {}: joints moved along their radials (raygait irjp module)",
            src.display()
        ),
    );
    header.insert(1, format!("Remake with: {command}"));
    write_atomic(&a.out_file, out.to_csv(&header).as_bytes())
        .with_context(|| "writing the skeleton")?;
    eprintln!(
        "wrote {}: R = {}, S = {}, {} links; largest joint move {:.4} mm (radial {}, joint {}); largest radial length change {:.2e} mm (radial {})",
        super::normalized(&a.out_file).display(),
        out.radials(),
        out.max_segments(),
        out.links().len(),
        moved.0,
        moved.1,
        moved.2,
        dl,
        dl_r
    );
    Ok(ExitCode::SUCCESS)
}
