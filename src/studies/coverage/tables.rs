//! The coverage study's tables: CSV of the coverage and of every
//! replicate's fits, and the printed report.

use super::{CoverageReport, FitStatus, NX, UNKNOWN_NAMES};
use crate::analysis::fit::CiMethod;
use crate::io::table::{Cell, Table};
use std::fmt::Write as _;

impl CoverageReport {
    /// The coverage table as CSV, one row per skeleton, method and
    /// parameter.
    pub(crate) fn coverage_csv(&self) -> String {
        let mut table = Table::new(
            &[],
            "skeleton,method,parameter,with_interval,without_interval,covered,coverage,se"
                .split(','),
        );
        for c in &self.coverage {
            table.row(&[
                (&c.skeleton).into(),
                c.method.name().into(),
                (&c.parameter).into(),
                c.with_interval.into(),
                c.without_interval.into(),
                c.covered.into(),
                c.coverage.into(),
                c.se.into(),
            ]);
        }
        table.finish()
    }

    /// Every fit of every replicate as CSV: its truth, noise and seeds,
    /// status (or `error`), time, and per unknown the estimate, the
    /// interval ends and 0/1 covered (empty without an interval).
    pub(crate) fn replicates_csv(&self) -> String {
        let mut header: Vec<String> = "skeleton,replicate,method,noise,track_seed,boot_seed"
            .split(',')
            .map(String::from)
            .collect();
        header.extend(UNKNOWN_NAMES.map(|n| format!("true_{n}")));
        header.extend(["status".into(), "ms".into()]);
        for n in UNKNOWN_NAMES {
            header.extend([
                n.into(),
                format!("{n}_lo"),
                format!("{n}_hi"),
                format!("{n}_covered"),
            ]);
        }
        let mut table = Table::new(&[], header);
        for r in &self.replicate_fits {
            for f in &r.fits {
                let mut row = vec![
                    Cell::from(&r.skeleton),
                    r.index.into(),
                    f.method.name().into(),
                    r.noise.into(),
                    r.track_seed.into(),
                    r.boot_seed.into(),
                ];
                row.extend(r.truth.map(Cell::from));
                row.extend([
                    f.status.map_or("error", FitStatus::name).into(),
                    Cell::Fixed(f.ms, 3),
                ]);
                for j in 0..NX {
                    let [lo, hi] = f.ci95[j].map_or([None, None], |[a, b]| [Some(a), Some(b)]);
                    row.extend([
                        Cell::from(f.estimate[j]),
                        lo.into(),
                        hi.into(),
                        f.covered[j].map(u8::from).into(),
                    ]);
                }
                table.row(&row);
            }
        }
        table.finish()
    }

    /// The coverage table (percent, +- one SE), the cost and failures per
    /// method, and the methods within 93-97% everywhere.
    pub fn markdown(&self, methods: &[CiMethod]) -> String {
        let skels: Vec<&str> = self.cost.iter().fold(Vec::new(), |mut v, c| {
            if !v.contains(&c.skeleton.as_str()) {
                v.push(c.skeleton.as_str());
            }
            v
        });
        let fits = self.boot_seed.map_or_else(
            || "each fit at its own drawn --seed".to_string(),
            |b| format!("every fit at --seed {b}"),
        );
        let mut out = format!(
            "{} replicates per skeleton (seed {}, {fits}), noise {}-{}% of peak-to-peak\n\n| method | parameter |",
            self.replicates,
            self.seed,
            100.0 * self.noise[0],
            100.0 * self.noise[1]
        );
        for s in &skels {
            let _ = write!(out, " {s} |");
        }
        out.push_str("\n|---|---|");
        out.push_str(&"---|".repeat(skels.len()));
        out.push('\n');
        for &m in methods {
            let params: Vec<&str> = self
                .coverage
                .iter()
                .filter(|c| c.method == m && c.skeleton == skels[0])
                .map(|c| c.parameter.as_str())
                .collect();
            for param in params {
                let _ = write!(out, "| {} | {param} |", m.name());
                for s in &skels {
                    let cell = self
                        .coverage
                        .iter()
                        .find(|c| c.method == m && c.parameter == param && c.skeleton == *s)
                        .and_then(|c| c.coverage.zip(c.se))
                        .map_or("-".into(), |(c, se)| {
                            format!("{:.1} +- {:.1}", 100.0 * c, 100.0 * se)
                        });
                    let _ = write!(out, " {cell} |");
                }
                out.push('\n');
            }
        }
        out.push_str("\n| method | skeleton | fits | errors | not converged | mean ms per fit |\n|---|---|---|---|---|---|\n");
        for c in &self.cost {
            let _ = writeln!(
                out,
                "| {} | {} | {} | {} | {} | {:.1} |",
                c.method.name(),
                c.skeleton,
                c.fits,
                c.errors,
                c.not_converged,
                c.mean_ms
            );
        }
        let names: Vec<&str> = self.calibrated.iter().map(|m| m.name()).collect();
        let _ = writeln!(
            out,
            "\nwithin 93-97% for every parameter on every skeleton: {}",
            if names.is_empty() {
                "none".into()
            } else {
                names.join(", ")
            }
        );
        out
    }
}
