//! The coverage study's tables: CSV of the coverage and of every
//! replicate's fits, and the printed report.

use super::{CoverageReport, FitStatus, NX, UNKNOWN_NAMES};
use crate::analysis::fit::CiMethod;
use std::fmt::Write as _;

fn opt(v: Option<f64>) -> String {
    v.map(|v| v.to_string()).unwrap_or_default()
}

impl CoverageReport {
    /// The coverage table as CSV, one row per skeleton, method and
    /// parameter.
    pub fn coverage_csv(&self) -> String {
        let mut out = String::from(
            "skeleton,method,parameter,with_interval,without_interval,covered,coverage,se\n",
        );
        for c in &self.coverage {
            let _ = writeln!(
                out,
                "{},{},{},{},{},{},{},{}",
                c.skeleton,
                c.method.name(),
                c.parameter,
                c.with_interval,
                c.without_interval,
                c.covered,
                opt(c.coverage),
                opt(c.se)
            );
        }
        out
    }

    /// Every fit of every replicate as CSV: its truth, noise and seeds,
    /// status (or `error`), time, and per unknown the estimate, the
    /// interval ends and 0/1 covered (empty without an interval).
    pub fn replicates_csv(&self) -> String {
        let mut out = String::from("skeleton,replicate,method,noise,track_seed,boot_seed");
        for n in UNKNOWN_NAMES {
            let _ = write!(out, ",true_{n}");
        }
        out.push_str(",status,ms");
        for n in UNKNOWN_NAMES {
            let _ = write!(out, ",{n},{n}_lo,{n}_hi,{n}_covered");
        }
        out.push('\n');
        for r in &self.replicate_fits {
            for f in &r.fits {
                let _ = write!(
                    out,
                    "{},{},{},{},{},{}",
                    r.skeleton,
                    r.index,
                    f.method.name(),
                    r.noise,
                    r.track_seed,
                    r.boot_seed
                );
                for t in r.truth {
                    let _ = write!(out, ",{t}");
                }
                let status = f.status.map_or("error", FitStatus::name);
                let _ = write!(out, ",{status},{:.3}", f.ms);
                for j in 0..NX {
                    let [lo, hi] = f.ci95[j].map_or([None, None], |[a, b]| [Some(a), Some(b)]);
                    let cov = f.covered[j].map_or(String::new(), |c| u8::from(c).to_string());
                    let _ = write!(out, ",{},{},{},{cov}", opt(f.estimate[j]), opt(lo), opt(hi));
                }
                out.push('\n');
            }
        }
        out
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
        let mut out = format!(
            "{} replicates per skeleton (seed {}), noise {}-{}% of peak-to-peak\n\n| method | parameter |",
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
