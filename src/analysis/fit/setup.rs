//! The unknowns as one fit sets them up: which are free, their start
//! template (fixed values and the period estimate), their bounds, the
//! conversion between file units (degrees) and internal units (radians),
//! and the checks of the settings before any work starts.

use super::{screen, CiMethod, Constraint, FitSettings, MIN_CYCLES, NX, UNKNOWN_NAMES};
use crate::error::{Error, Result};
use crate::model::limits::{check_range, GAIT_PERIOD_S, MIN_BOOT};
use crate::model::skeleton::Skeleton;
use crate::model::track::Track;

/// The gait inputs' bounds are those of every study
/// ([`crate::analysis::space::DEFAULT_BOUNDS`]); the phase is free.
const DEFAULT_BOUNDS: [[f64; 2]; 5] = {
    let g = crate::analysis::space::DEFAULT_BOUNDS;
    [g[0], g[1], g[2], g[3], [f64::NEG_INFINITY, f64::INFINITY]]
};

/// Internal units of unknown `j` from file units.
pub(super) fn to_internal(j: usize, v: f64) -> f64 {
    if j == 0 || j == 3 {
        v.to_radians()
    } else {
        v
    }
}

/// File units of unknown `j` from internal units.
pub(super) fn to_file(j: usize, v: f64) -> f64 {
    if j == 0 || j == 3 {
        v.to_degrees()
    } else {
        v
    }
}

/// Refuses settings no fit can start from: zero starts, iterations or
/// strain samples, likelihood weights without a likelihood column, a loss
/// scale that is not a positive number, limits of another skeleton, a
/// track that does not move.
pub(super) fn check(
    skel: &Skeleton,
    track: &Track,
    constraint: Option<Constraint<'_>>,
    settings: &FitSettings,
) -> Result<()> {
    if settings.starts == 0 || settings.max_iters == 0 || settings.strain_samples == 0 {
        return Err(Error::setting(
            "starts/max_iters/strain_samples",
            "each must be at least 1",
        ));
    }
    if track.peak_to_peak() <= 0.0 {
        return Err(Error::input(
            &track.source,
            None,
            crate::error::InputError::other(
                None,
                "every sample has the same z: the edge does not move, so there is no gait to fit (and no error relative to its peak-to-peak)",
            ),
        ));
    }
    if settings.likelihood_weights && !track.has_likelihood {
        return Err(Error::setting(
            "likelihood_weights",
            format!(
                "{} has no likelihood column to weight by",
                track.source.display()
            ),
        ));
    }
    if let Some(c) = settings
        .loss_scale_mm
        .filter(|c| !(c.is_finite() && *c > 0.0))
    {
        return Err(Error::setting(
            "loss_scale_mm",
            format!("{c} must be a positive number of mm"),
        ));
    }
    crate::model::limits::check_count("boot", settings.boot, crate::model::limits::MAX_BOOT)?;
    if settings.ci == CiMethod::Bootstrap && settings.boot < MIN_BOOT {
        return Err(Error::setting(
            "boot",
            format!(
                "{} bootstrap replicates are too few for 95% percentiles: give at least {MIN_BOOT}",
                settings.boot
            ),
        ));
    }
    if let Some(c) = constraint {
        if c.limits.link.len() != skel.links().len() {
            return Err(Error::setting("limits", "were built for another skeleton"));
        }
    }
    Ok(())
}

/// The unknowns as set up for one fit: start template, which are free, and
/// their bounds (internal units).
pub(super) struct Setup {
    pub(super) x: [f64; NX],
    pub(super) free: [bool; NX],
    pub(super) lower: [f64; NX],
    pub(super) upper: [f64; NX],
}

impl Setup {
    /// Fixed values, the period (given or from the periodogram) and bounds.
    pub(super) fn new(track: &Track, settings: &FitSettings) -> Result<Setup> {
        let mut x = [0.0; NX];
        let mut free = [true; NX];
        let mut lower = [0.0; NX];
        let mut upper = [0.0; NX];
        for j in 0..NX {
            if let (Some(_), Some(_)) = (settings.fix.get(j), settings.bounds.get(j)) {
                return Err(Error::setting(
                    UNKNOWN_NAMES[j],
                    "is both fixed and bounded: give one",
                ));
            }
            if let Some(v) = settings.fix.get(j) {
                if j == 5 {
                    check_range("period", v, GAIT_PERIOD_S, "s")?;
                }
                if !v.is_finite() {
                    return Err(Error::setting(
                        UNKNOWN_NAMES[j],
                        format!("fixed value {v} is not valid"),
                    ));
                }
                x[j] = to_internal(j, v);
                free[j] = false;
                lower[j] = x[j];
                upper[j] = x[j];
            }
        }
        if free[5] {
            let (t0, cycles) = screen::estimate_period(track).ok_or_else(|| {
                Error::setting(
                    "period",
                    "the track is too short to estimate the period: give it (--period S)",
                )
            })?;
            if cycles < MIN_CYCLES {
                return Err(Error::setting(
                    "period",
                    format!(
                        "the track spans about {cycles:.2} cycles at the estimated period {t0:.4} s; fitting the period needs at least {MIN_CYCLES}: give it (--period S)"
                    ),
                ));
            }
            x[5] = t0;
        }
        for j in (0..NX).filter(|&j| free[j]) {
            let [lo, hi] = match settings.bounds.get(j) {
                Some([lo, hi]) => [to_internal(j, lo), to_internal(j, hi)],
                None if j == 5 => [0.5 * x[5], 2.0 * x[5]],
                None => [
                    to_internal(j, DEFAULT_BOUNDS[j][0]),
                    to_internal(j, DEFAULT_BOUNDS[j][1]),
                ],
            };
            if lo.is_nan() || hi.is_nan() || lo >= hi || (j == 5 && lo <= 0.0) {
                return Err(Error::setting(
                    UNKNOWN_NAMES[j],
                    format!(
                        "bounds [{}, {}] must satisfy lo < hi (period > 0)",
                        to_file(j, lo),
                        to_file(j, hi)
                    ),
                ));
            }
            let right = std::f64::consts::FRAC_PI_2;
            if (j == 0 || j == 3) && (lo < -right || hi > right) {
                return Err(Error::setting(
                    UNKNOWN_NAMES[j],
                    "bounds beyond +/-90 degrees are outside the model",
                ));
            }
            if j == 5 {
                check_range("period", lo, GAIT_PERIOD_S, "s")?;
                check_range("period", hi, GAIT_PERIOD_S, "s")?;
            }
            lower[j] = lo;
            upper[j] = hi;
        }
        Ok(Setup {
            x,
            free,
            lower,
            upper,
        })
    }

    pub(super) fn free(&self) -> Vec<usize> {
        (0..NX).filter(|&j| self.free[j]).collect()
    }

    /// Names of the fixed unknowns, in [`UNKNOWN_NAMES`] order.
    pub(super) fn fixed_names(&self) -> Vec<String> {
        (0..NX)
            .filter(|&j| !self.free[j])
            .map(|j| UNKNOWN_NAMES[j].to_string())
            .collect()
    }

    /// Refuses a track with no more usable samples than free unknowns.
    pub(super) fn check_samples(&self, samples: usize) -> Result<()> {
        let free = self.free().len();
        if samples <= free {
            return Err(Error::setting(
                "track",
                format!(
                    "{samples} usable samples cannot determine {free} unknowns: track more samples or fix unknowns"
                ),
            ));
        }
        Ok(())
    }

    /// `x` with the phase wrapped into [0, 1) when it is free and unbounded.
    pub(super) fn wrap(&self, mut x: [f64; NX]) -> [f64; NX] {
        if self.free[4] && self.lower[4] == f64::NEG_INFINITY && self.upper[4] == f64::INFINITY {
            x[4] = x[4].rem_euclid(1.0);
        }
        x
    }
}
