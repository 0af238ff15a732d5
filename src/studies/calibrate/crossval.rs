//! The calibration's cross-validation over seeds (issue 27, item 4).
//!
//! One run's choice says little about the rule that made it: the box is
//! sampled again at each seed of `cv_seeds` (`samples` new points, the
//! same box and findings), and at each seed
//! - the **rule** (the problem's `calibrate` findings, ties by worst
//!   margin, then lowest index: [`choose`](super::choose)) chooses a
//!   sample, and every finding is judged there: the rate across seeds at
//!   which the rule's choice reproduces each finding;
//! - **leave one finding out**: for each finding, the sample is chosen by
//!   every other finding of the file (calibrate and validate alike, by the
//!   same ordering), and the left-out finding is judged there: how often
//!   a finding holds on a sample chosen without it, the out-of-sample test
//!   that one held-out split seen in advance cannot give.

use super::{bad, choose, choose_by, CalibrateProblem, Sample};
use crate::error::Result;
use crate::studies::file::ProblemFile;
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write as _;

/// The fewest seeds a cross-validation may run.
pub const MIN_CV_SEEDS: usize = 8;

/// What the choices at one seed were.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SeedChoice {
    /// The seed.
    pub seed: u64,
    /// The rule's choice (sample index), `None` when every sample was
    /// refused.
    pub rule: Option<usize>,
    /// Each finding to whether it holds at the rule's choice.
    pub rule_holds: BTreeMap<String, bool>,
    /// Each finding to the sample chosen without it and whether it holds
    /// there.
    pub left_out: BTreeMap<String, (usize, bool)>,
}

/// One finding across the seeds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FindingRate {
    /// The finding.
    pub id: String,
    /// `calibrate` or `validate`.
    pub role: String,
    /// Seeds at which it holds at the rule's choice.
    pub rule_holds: usize,
    /// Seeds at which it holds at the sample chosen without it.
    pub left_out_holds: usize,
    /// Seeds with a choice.
    pub seeds: usize,
}

/// The cross-validation (`cross_validation` of `calibrate.json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CrossValidation {
    /// Per seed, in the problem's order.
    pub per_seed: Vec<SeedChoice>,
    /// Per finding, in the order of `calibrate` then `validate`.
    pub findings: Vec<FindingRate>,
}

/// Refuses a cross-validation of fewer than [`MIN_CV_SEEDS`] seeds or one
/// that repeats a seed.
pub(super) fn check_seeds(file: &ProblemFile, p: &CalibrateProblem) -> Result<()> {
    let n = p.cv_seeds.len();
    if n > 0 && n < MIN_CV_SEEDS {
        return Err(bad(
            file,
            format!("`cv_seeds` names {n} seeds: give none, or at least {MIN_CV_SEEDS}"),
        ));
    }
    for (i, s) in p.cv_seeds.iter().enumerate() {
        if p.cv_seeds[..i].contains(s) {
            return Err(bad(file, format!("`cv_seeds` names seed {s} twice")));
        }
    }
    Ok(())
}

/// The choices at one seed's samples.
pub fn choices(p: &CalibrateProblem, seed: u64, samples: &[Sample]) -> SeedChoice {
    let every: Vec<String> = p.calibrate.iter().chain(&p.validate).cloned().collect();
    let holds = |s: &Sample, id: &str| s.holds.get(id) == Some(&true);
    let rule = choose(samples);
    let left_out = every
        .iter()
        .filter_map(|id| {
            let others: Vec<String> = every.iter().filter(|o| *o != id).cloned().collect();
            choose_by(samples, |s| s.tally(&others)).map(|s| (id.clone(), (s.index, holds(s, id))))
        })
        .collect();
    SeedChoice {
        seed,
        rule: rule.map(|s| s.index),
        rule_holds: rule.map_or_else(BTreeMap::new, |s| {
            every.iter().map(|id| (id.clone(), holds(s, id))).collect()
        }),
        left_out,
    }
}

/// Draws and judges the box at every seed of `p.cv_seeds` (`draw`), and
/// tallies the choices.
pub(super) fn cross_validate(
    p: &CalibrateProblem,
    draw: impl Fn(u64) -> Vec<Sample>,
) -> CrossValidation {
    let per_seed: Vec<SeedChoice> = p
        .cv_seeds
        .iter()
        .map(|&seed| choices(p, seed, &draw(seed)))
        .collect();
    let roles = p
        .calibrate
        .iter()
        .map(|id| (id, "calibrate"))
        .chain(p.validate.iter().map(|id| (id, "validate")));
    let findings = roles
        .map(|(id, role)| {
            let chosen: Vec<&SeedChoice> = per_seed.iter().filter(|c| c.rule.is_some()).collect();
            FindingRate {
                id: id.clone(),
                role: role.into(),
                rule_holds: chosen.iter().filter(|c| c.rule_holds[id]).count(),
                left_out_holds: chosen.iter().filter(|c| c.left_out[id].1).count(),
                seeds: chosen.len(),
            }
        })
        .collect();
    CrossValidation { per_seed, findings }
}

impl CrossValidation {
    /// The table a person reads: per finding, how often the rule's choice
    /// and the choice without it make it hold.
    pub fn markdown(&self) -> String {
        let seeds: Vec<String> = self.per_seed.iter().map(|c| c.seed.to_string()).collect();
        let mut out = format!(
            "cross-validation over {} seeds ({})\n\n| finding | role | holds at the rule's choice | holds at the sample chosen without it |\n|---|---|---|---|\n",
            seeds.len(),
            seeds.join(", ")
        );
        for f in &self.findings {
            let _ = writeln!(
                out,
                "| {} | {} | {} of {} | {} of {} |",
                f.id, f.role, f.rule_holds, f.seeds, f.left_out_holds, f.seeds
            );
        }
        out
    }
}
