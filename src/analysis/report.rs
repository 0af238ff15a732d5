//! Summaries of one simulated gait (the `simulate` contract).
//!
//! JSON keys `radials`, `max_segments`, `links`, `peak_strain`,
//! `margin_amplitude_mm`, `up_down_ratio`. These names are contracts. The
//! links and positions tables are `crate::io::report`.

use crate::analysis::feasibility::Feasibility;
use crate::model::gait::{Gait, GaitDeg};
use crate::model::kinematics::Workspace;
use crate::model::regions::{failure_probability, Distribution, Verdict};
use crate::model::skeleton::Skeleton;
use serde::Serialize;
use std::fmt::Write as _;

/// Summary of one gait on one skeleton.
#[derive(Debug, Clone, Serialize)]
pub struct SimulateSummary {
    /// R.
    pub radials: usize,
    /// S.
    pub max_segments: usize,
    /// Number of cross-brace links.
    pub links: usize,
    /// Samples per cycle.
    pub samples: usize,
    /// Chord (mm).
    pub chord_mm: f64,
    /// Span (mm).
    pub span_mm: f64,
    /// The gait (degrees).
    pub gait: GaitDeg,
    /// Largest strain over links and samples (fraction).
    pub peak_strain: f64,
    /// Radial r of the link with the largest strain (link r-(r+1)).
    pub peak_radial: usize,
    /// Joint s of that link.
    pub peak_joint: usize,
    /// Largest peak-to-peak z among margin joints (mm).
    pub margin_amplitude_mm: f64,
    /// Radial whose margin joint has that amplitude.
    pub amplitude_radial: usize,
    /// max z / (-min z) at that margin joint; `null` when the joint never
    /// goes below the rest plane (upward-only flapping).
    pub up_down_ratio: Option<f64>,
}

/// Peak-to-peak range (max, min) of margin z of radial `r` over the samples.
pub fn margin_range(ws: &Workspace, r: usize) -> (f64, f64) {
    (0..ws.samples()).fold((f64::NEG_INFINITY, f64::INFINITY), |(hi, lo), k| {
        let z = ws.margin_z(k, r);
        (hi.max(z), lo.min(z))
    })
}

impl SimulateSummary {
    /// Summarizes an evaluated workspace.
    pub fn new(skel: &Skeleton, ws: &Workspace, gait: &Gait) -> Self {
        let (mut peak, mut peak_link) = (f64::NEG_INFINITY, 0);
        for l in 0..skel.links().len() {
            if ws.peak_strain(l) > peak {
                peak = ws.peak_strain(l);
                peak_link = l;
            }
        }
        let (mut amp, mut amp_r, mut hi_lo) = (f64::NEG_INFINITY, 1, (0.0, 0.0));
        for r in 1..=skel.radials() {
            let (hi, lo) = margin_range(ws, r);
            if hi - lo > amp {
                amp = hi - lo;
                amp_r = r;
                hi_lo = (hi, lo);
            }
        }
        let up_down_ratio = (hi_lo.1 < 0.0).then(|| hi_lo.0 / -hi_lo.1);
        let link = skel.links()[peak_link];
        SimulateSummary {
            radials: skel.radials(),
            max_segments: skel.max_segments(),
            links: skel.links().len(),
            samples: ws.samples(),
            chord_mm: skel.chord(),
            span_mm: skel.span(),
            gait: (*gait).into(),
            peak_strain: peak,
            peak_radial: link.radial,
            peak_joint: link.joint,
            margin_amplitude_mm: amp,
            amplitude_radial: amp_r,
            up_down_ratio,
        }
    }

    /// A short human-readable summary.
    pub fn human(&self) -> String {
        let g = &self.gait;
        let ratio = match self.up_down_ratio {
            Some(r) => format!("{r:.2}:1"),
            None => "upward only".into(),
        };
        format!(
            "skeleton: R = {} radials, S = {} segments, {} links, chord {:.1} mm, span {:.1} mm\n\
             gait: theta_max {:.3} deg, Nc {:.3}, Ns {:.3}, delta {:.3} deg, phase {:.3} cycles, {} samples\n\
             peak strain: {:.3}% (link radial {}-{}, joint {})\n\
             margin amplitude: {:.2} mm peak-to-peak (radial {}), up:down {}",
            self.radials,
            self.max_segments,
            self.links,
            self.chord_mm,
            self.span_mm,
            g.theta_max_deg,
            g.nc,
            g.ns,
            g.delta_deg,
            g.phase,
            self.samples,
            100.0 * self.peak_strain,
            self.peak_radial,
            self.peak_radial + 1,
            self.peak_joint,
            self.margin_amplitude_mm,
            self.amplitude_radial,
            ratio
        )
    }
}

impl Verdict {
    /// The verdict's detail: the area over the limits and each region's
    /// margin (the line that states the verdict is [`VerdictLine`], which
    /// needs the probability that the gait holds).
    pub fn human(&self) -> String {
        let mut out = format!(
            "  {:.1}% of the fin area over its limit at level k = {}",
            100.0 * self.exceed_area_fraction,
            self.level
        );
        for r in &self.regions {
            match (r.peak_strain, r.margin) {
                (Some(p), Some(m)) => {
                    let _ = write!(
                        out,
                        "\n  region {:>4}: limit {:6.2}%  peak {:6.2}%  margin {:+7.2}%  ({} of {} links over)",
                        r.name,
                        100.0 * r.limit,
                        100.0 * p,
                        100.0 * m,
                        r.links_over,
                        r.links
                    );
                }
                _ => {
                    let _ = write!(out, "\n  region {:>4}: no links", r.name);
                }
            }
        }
        if self.nearest_assigned_links > 0 {
            let _ = write!(
                out,
                "\n  {} link(s) lie outside every region and were given to the nearest",
                self.nearest_assigned_links
            );
        }
        out
    }
}

/// The one verdict line (issue 27, item 3) and its numbers, the `--json`
/// keys beside the verdict's own:
/// `FEASIBLE at the mean limits (k = 0); probability every region holds
/// 0.55 — D2 fails first with probability 0.36`.
///
/// The verdict compares each region's peak strain with its limit at level
/// k (mean - k SD for a Normal, the Phi(-k) quantile for any law); the
/// probability is [`Feasibility::feasible_probability`], that every region
/// holds at once; the region named is the one most likely to fail first
/// ([`crate::analysis::feasibility`], "Which region fails first"), with
/// that probability (docs/uncertainty.md, "The verdict line").
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct VerdictLine {
    /// The line as printed.
    pub verdict_line: String,
    /// The probability that every region holds.
    pub feasible_probability: f64,
    /// The region most likely to fail first; `null` when none failed in
    /// any tissue draw.
    pub fails_first_region: Option<String>,
    /// Its probability of failing first.
    pub fails_first_probability: Option<f64>,
}

/// A probability to two decimals, or to four (or as a bound) where two
/// would round it to 0 or 1.
fn probability_text(p: f64) -> String {
    if p == 0.0 || p == 1.0 {
        format!("{p}")
    } else if (0.005..0.995).contains(&p) {
        format!("{p:.2}")
    } else if p < 5e-5 {
        "< 0.0001".into()
    } else if p >= 0.99995 {
        "> 0.9999".into()
    } else {
        format!("{p:.4}")
    }
}

impl VerdictLine {
    /// The line of a gait judged `feasible` at level `k` whose probability
    /// of holding is `f`.
    pub fn new(feasible: bool, k: f64, f: &Feasibility) -> VerdictLine {
        let normal = f
            .regions
            .iter()
            .all(|r| r.distribution == Distribution::Normal);
        let limits = match (normal, k == 0.0) {
            (true, true) => "the mean limits".to_string(),
            (true, false) => format!("the mean - {k} SD limits"),
            (false, true) => "the median limits".to_string(),
            (false, false) => {
                let q = 100.0 * failure_probability(-k, 0.0, 1.0);
                if q >= 0.01 {
                    format!("the {q:.2}% quantile limits")
                } else {
                    format!("the {q:.2e}% quantile limits")
                }
            }
        };
        let first = f
            .regions
            .iter()
            .filter(|r| r.fails_first_probability > 0.0)
            .max_by(|a, b| {
                a.fails_first_probability
                    .total_cmp(&b.fails_first_probability)
            });
        let tail = match first {
            Some(r) => format!(
                "{} fails first with probability {}",
                r.name,
                probability_text(r.fails_first_probability)
            ),
            None => "no region failed in any tissue draw".to_string(),
        };
        VerdictLine {
            verdict_line: format!(
                "{} at {limits} (k = {k}); probability every region holds {} \u{2014} {tail}",
                if feasible { "FEASIBLE" } else { "NOT FEASIBLE" },
                probability_text(f.feasible_probability)
            ),
            feasible_probability: f.feasible_probability,
            fails_first_region: first.map(|r| r.name.clone()),
            fails_first_probability: first.map(|r| r.fails_first_probability),
        }
    }
}
