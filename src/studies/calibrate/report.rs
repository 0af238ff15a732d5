//! The calibration's report: every sample as CSV, the robustness table
//! and the chosen sample as markdown, and the chosen skeletons with their
//! provenance.

use super::{synth_params, CalibrateProblem, CalibrateReport};
use crate::error::Result;
use crate::io::skeleton::{skeleton_csv, PROVENANCE};
use crate::io::table::{Cell, Table};
use crate::studies::file::ProblemFile;
use crate::synth::skeleton::generate;
use std::fmt::Write as _;

impl CalibrateReport {
    /// Every sample as CSV: its parameters, whether it was refused, the
    /// calibration findings held, the worst margin and one 0/1 column per
    /// finding (empty when refused).
    pub fn csv(&self) -> String {
        let ids: Vec<&str> = self.robustness.iter().map(|r| r.id.as_str()).collect();
        let keys: Vec<String> = self.dims.iter().map(|d| d.key()).collect();
        let mut header = vec!["sample"];
        header.extend(keys.iter().map(String::as_str));
        header.extend(["refused", "calibrate_held", "worst_margin"]);
        header.extend(&ids);
        let mut table = Table::new(&[], header);
        for s in &self.samples {
            let mut row = vec![Cell::from(s.index)];
            row.extend(keys.iter().map(|k| Cell::from(s.parameters[k])));
            row.extend([
                Cell::from(u8::from(s.refused.is_some())),
                s.calibrate_held.into(),
                s.worst_margin.into(),
            ]);
            row.extend(
                ids.iter()
                    .map(|id| Cell::from(s.holds.get(*id).map(|&h| u8::from(h)))),
            );
            table.row(&row);
        }
        table.finish()
    }

    /// The robustness table, the chosen sample and its held-out outcome.
    pub fn markdown(&self) -> String {
        let n = self.samples.len();
        let refused = self.samples.iter().filter(|s| s.refused.is_some()).count();
        let c = &self.chosen;
        let mut out = format!(
            "{n} samples (seed {}), {refused} refused\n\n| finding | role | holds in (of evaluated) | fraction | SE | holds among the {} best-calibrated | holds on the files | holds at the chosen sample |\n|---|---|---|---|---|---|---|---|\n",
            self.seed, c.best
        );
        let chosen = &self.samples[c.index];
        for r in &self.robustness {
            let yes = |b: bool| if b { "yes" } else { "**no**" };
            let _ = writeln!(
                out,
                "| {} | {} | {} of {} | {:.3} | {:.3} | {} | {} | {} |",
                r.id,
                r.role,
                r.held,
                r.evaluated,
                r.fraction,
                r.se,
                r.held_among_best,
                yes(r.holds_on_files),
                yes(chosen.holds.get(&r.id) == Some(&true))
            );
        }
        let margin = chosen
            .worst_margin
            .map_or("none".into(), |m| format!("{m:.4}"));
        let _ = writeln!(
            out,
            "\nchosen: sample {}, {} of {} calibration findings hold (worst margin {margin})",
            c.index, c.calibrate_held, c.calibrate_total
        );
        for d in &self.dims {
            let _ = writeln!(
                out,
                "  {} = {:.4} (box [{}, {}])",
                d.key(),
                chosen.parameters[&d.key()],
                d.lo,
                d.hi
            );
        }
        let held = c.validate.values().filter(|&&h| h).count();
        let _ = writeln!(out, "held out: {held} of {} hold there", c.validate.len());

        for (id, h) in &c.validate {
            let _ = writeln!(
                out,
                "  {id}: {}",
                if *h { "holds" } else { "does not hold" }
            );
        }
        if !c.validate.is_empty() {
            let evaluated = self.robustness.first().map_or(0, |r| r.evaluated);
            let _ = writeln!(
                out,
                "every held-out finding together: in {} of the {} best-calibrated samples ({} calibration findings hold), against {} of all {evaluated}",
                c.validate_together_best, c.best, c.calibrate_held, c.validate_together_all
            );
        }
        let _ = writeln!(out, "remake the chosen skeletons with:");
        for cmd in &c.commands {
            let _ = writeln!(out, "  {cmd}");
        }
        if let Some(cv) = &self.cross_validation {
            out.push('\n');
            out.push_str(&cv.markdown());
        }
        out
    }
}

/// The chosen sample's skeleton of each boxed specimen, as `<name>.csv`
/// text: the synthetic header with every generator parameter, then the
/// `RECONSTRUCTED` block naming the sample, the findings it was calibrated
/// on and the held-out ones with their outcome there.
pub(super) fn reconstructed(
    file: &ProblemFile,
    p: &CalibrateProblem,
    report: &CalibrateReport,
) -> Result<Vec<(String, String)>> {
    let c = &report.chosen;
    let s = &report.samples[c.index];
    let x: Vec<f64> = report.dims.iter().map(|d| s.parameters[&d.key()]).collect();
    let margin = s.worst_margin.map_or("none".into(), |m| format!("{m:.4}"));
    let held_out: Vec<String> = c
        .validate
        .iter()
        .map(|(id, h)| format!("{id} ({})", if *h { "holds" } else { "does not hold" }))
        .collect();
    let mut files = Vec::new();
    for ((name, sp), cmd) in synth_params(p, &report.dims, &x).iter().zip(&c.commands) {
        let skel = generate(sp)?;
        let remake = format!(
            "raygait run {} (it writes {name}.csv to its output folder)",
            file.path.display()
        );
        let mut header = crate::synth::skeleton::header(sp, name, &remake);
        header.extend([
            format!(
                "{}`raygait run {}`: the generator parameters are its sample {} of {} (seed {}), the one making the most calibration findings hold ({} of {}, worst margin {margin}).",
                PROVENANCE[0],
                file.path.display(),
                c.index,
                report.samples.len(),
                report.seed,
                c.calibrate_held,
                c.calibrate_total
            ),
            format!("{}{}", PROVENANCE[1], p.calibrate.join(", ")),
            format!(
                "{}{}",
                PROVENANCE[2],
                if held_out.is_empty() { "none".into() } else { held_out.join(", ") }
            ),
            format!("The same joints under a plain synthetic header: {cmd}"),
        ]);
        files.push((format!("{name}.csv"), skeleton_csv(&skel, &header)));
    }
    Ok(files)
}
