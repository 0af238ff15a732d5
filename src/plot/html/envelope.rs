//! An envelope as one HTML page: the largest feasible theta_max over the
//! grid of two gait inputs as a heat map (hover a cell to read it, click it
//! to move the fin in the 3-D view with that cell's gait: the largest
//! feasible theta_max there, the cell's inputs and the envelope's fixed
//! ones), with the envelope's settings and provenance.

use super::fin3d::{FinScene, SceneGait};
use super::{escape, page, script_json, table, viewer};
use crate::analysis::envelope::Envelope;
use crate::error::Result;
use crate::plot::kit::viridis;
use plotters::style::RGBColor;
use serde::Serialize;
use std::fmt::Write as _;

static SCRIPT: &str = include_str!("../../../assets/report/envelope.js");

const MAP_W: f64 = 640.0;
const MAP_H: f64 = 400.0;
const LEFT: f64 = 70.0;
const TOP: f64 = 16.0;

/// One cell as the page reads it.
#[derive(Serialize)]
struct PageCell {
    k: usize,
    x: f64,
    y: f64,
    theta_max_deg: Option<f64>,
    amplitude_mm: Option<f64>,
    binding_region: Option<String>,
    status: String,
    gait: Option<SceneGait>,
}

#[derive(Serialize)]
struct Data<'a> {
    scene: &'a FinScene,
    x_name: &'a str,
    y_name: &'a str,
    cells: Vec<PageCell>,
    first: Option<usize>,
}

/// An axis's name with its unit, as the page shows it.
fn axis_name(name: &str) -> String {
    match name {
        "delta" => "delta (deg)".into(),
        "nc" => "Nc (chord-wise wave number)".into(),
        "ns" => "Ns (span-wise wave number)".into(),
        other => other.into(),
    }
}

/// `v` to at most three decimals, trailing zeros dropped.
fn short(v: f64) -> String {
    let text = format!("{v:.3}");
    let text = text.trim_end_matches('0').trim_end_matches('.');
    if text == "-0" {
        "0".into()
    } else {
        text.into()
    }
}

fn heat_map(env: &Envelope, lo: f64, hi: f64) -> String {
    let c = &env.config;
    let (nx, ny) = (c.x.n, c.y.n);
    let (w, h) = (MAP_W / nx as f64, MAP_H / ny as f64);
    let mut svg = format!(
        "<svg id=\"heatmap\" xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\" \
         font-family=\"sans-serif\" font-size=\"13\">\n",
        LEFT + MAP_W + 20.0,
        TOP + MAP_H + 60.0
    );
    for cell in &env.cells {
        let (i, j) = (cell.k % nx, cell.k / nx);
        let fill = match cell.theta_max_deg {
            Some(t) => {
                let RGBColor(r, g, b) = viridis((t - lo) / (hi - lo).max(1e-12));
                format!("rgb({r},{g},{b})")
            }
            None => "rgb(200,200,200)".into(),
        };
        let _ = writeln!(
            svg,
            "<rect class=\"cell\" data-k=\"{}\" x=\"{:.2}\" y=\"{:.2}\" width=\"{:.2}\" height=\"{:.2}\" fill=\"{fill}\"/>",
            cell.k,
            LEFT + i as f64 * w,
            TOP + MAP_H - (j + 1) as f64 * h,
            w + 0.3,
            h + 0.3
        );
    }
    let ticks = |n: usize| -> Vec<usize> {
        let mut t = vec![0, n / 2, n - 1];
        t.dedup();
        t
    };
    for i in ticks(nx) {
        let _ = writeln!(
            svg,
            "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{}</text>",
            LEFT + (i as f64 + 0.5) * w,
            TOP + MAP_H + 18.0,
            short(c.x.value(i).user())
        );
    }
    for j in ticks(ny) {
        let _ = writeln!(
            svg,
            "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\">{}</text>",
            LEFT - 6.0,
            TOP + MAP_H - (j as f64 + 0.5) * h + 4.0,
            short(c.y.value(j).user())
        );
    }
    let _ = writeln!(
        svg,
        "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{}</text>\n\
         <text transform=\"translate(16,{:.1}) rotate(-90)\" text-anchor=\"middle\">{}</text>\n</svg>",
        LEFT + 0.5 * MAP_W,
        TOP + MAP_H + 42.0,
        escape(&axis_name(c.x.param.name())),
        TOP + 0.5 * MAP_H,
        escape(&axis_name(c.y.param.name()))
    );
    svg
}

/// The envelope page of `env` on the fin `scene`; `inputs` are (role,
/// path, checksum) rows and `command` remakes the page.
pub fn envelope_page(
    env: &Envelope,
    scene: &FinScene,
    inputs: &[[String; 3]],
    command: &str,
    title: &str,
) -> Result<String> {
    let c = &env.config;
    let thetas: Vec<f64> = env.cells.iter().filter_map(|c| c.theta_max_deg).collect();
    let lo = thetas.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = thetas.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let (lo, hi) = if thetas.is_empty() {
        (0.0, 1.0)
    } else {
        (lo, hi)
    };
    let (xn, yn) = (c.x.param.name(), c.y.param.name());
    let cells: Vec<PageCell> = env
        .cells
        .iter()
        .map(|cell| PageCell {
            k: cell.k,
            x: cell.x,
            y: cell.y,
            theta_max_deg: cell.theta_max_deg,
            amplitude_mm: cell.amplitude_mm,
            binding_region: cell.binding_region.clone(),
            status: format!("{:?}", cell.status).to_lowercase(),
            gait: cell.theta_max_deg.map(|t| {
                SceneGait::new(
                    env.cell_gait(cell, t),
                    &format!("cell {xn} {}, {yn} {}", cell.x, cell.y),
                )
            }),
        })
        .collect();
    let first = env
        .cells
        .iter()
        .filter(|c| c.theta_max_deg.is_some())
        .max_by(|a, b| {
            a.amplitude_mm
                .unwrap_or(0.0)
                .total_cmp(&b.amplitude_mm.unwrap_or(0.0))
        })
        .map(|c| c.k);
    let rows = inputs
        .iter()
        .map(|[role, path, sum]| {
            vec![
                escape(role),
                format!("<code>{}</code>", escape(path)),
                format!("<code>{}</code>", escape(sum)),
            ]
        })
        .collect::<Vec<_>>();
    let body = format!(
        "<h1>{}</h1>\n<p class=\"lead\">Largest feasible theta_max over {} x {} gaits (level k = {}, target {}); \
         grey cells have no feasible flap. Hover a cell to read it; click it to move the fin below with that \
         cell's gait.</p>\n<section id=\"envelope\">\n<h2>The envelope</h2>\n<div class=\"two\">\n<div>{}</div>\n\
         <div><p>largest feasible theta_max (deg)</p><div id=\"colorbar-env\"><span>{lo:.3}</span> \
         <span id=\"env-bar\" style=\"display:inline-block;width:200px;height:14px\"></span> <span>{hi:.3}</span></div>\n\
         <p id=\"hover\">Hover a cell.</p></div>\n</div>\n</section>\n\
         <section id=\"fin\">\n<h2>The fin in 3-D</h2>\n{}</section>\n\
         <section id=\"provenance\">\n<h2>Provenance</h2>\n{}<p>raygait {}, three.js {} (vendored, MIT licence).</p>\n\
         <p>Remake this page with:</p>\n<p class=\"cmd\" id=\"command\">{}</p>\n</section>\n",
        escape(title),
        c.x.n,
        c.y.n,
        c.level,
        escape(&format!("{:?}", c.target).to_lowercase()),
        heat_map(env, lo, hi),
        viewer(!scene.regions.is_empty()),
        table("inputs", &["input", "file", "FNV-1a 64"], &rows),
        env!("CARGO_PKG_VERSION"),
        super::THREE_VERSION,
        escape(command)
    );
    let data = script_json(&Data {
        scene,
        x_name: xn,
        y_name: yn,
        cells,
        first,
    })?;
    page(title, &body, &data, SCRIPT)
}
