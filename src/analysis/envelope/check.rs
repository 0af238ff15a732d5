//! The meaning of a saved cell: what [`Study::cell`] can produce, checked
//! when a cell is read back from an envelope file or a checkpoint, so that
//! a cell that parses (and passes a checksum) but cannot be right is
//! refused before any query or new work uses it.

use super::{Cell, CellLimit, EnvelopeConfig, Study};
use crate::analysis::maxamp::Status;
use crate::error::CellFault;
use crate::model::limits::MAX_AMPLITUDE_MM;
use crate::model::regions::Limits;
use crate::model::skeleton::Skeleton;

fn limit_name(limit: Option<CellLimit>) -> String {
    match limit {
        Some(CellLimit::Strain) => "strain",
        Some(CellLimit::Bound) => "bound",
        Some(CellLimit::Infeasible) => "infeasible",
        None => "none",
    }
    .to_string()
}

impl Cell {
    /// Checks the cell against its envelope's `config` (its k < cells):
    /// x, y on the grid at k; the values given exactly when solved, finite
    /// and non-negative; theta_max within the bounds, the theta_max of the
    /// largest amplitude (and of the best value) within [lower bound,
    /// theta_max]; the limit matching the status; a binding link exactly
    /// for a strain or infeasible limit, and a binding region with a name a
    /// region may have; a best value only in a solved
    /// cell of a hydro envelope.
    pub fn check(&self, config: &EnvelopeConfig) -> Result<(), CellFault> {
        let c = config;
        let (i, j) = c.ij(self.k);
        if self.x != c.x.value(i).user() || self.y != c.y.value(j).user() {
            return Err(CellFault::OffGrid {
                x: self.x,
                y: self.y,
            });
        }
        let status = || self.status.name().to_string();
        let solved = self.status == Status::Solved;
        let values = [
            ("theta_max_deg", self.theta_max_deg),
            ("amplitude_mm", self.amplitude_mm),
            ("max_amplitude_mm", self.max_amplitude_mm),
            (
                "theta_at_max_amplitude_deg",
                self.theta_at_max_amplitude_deg,
            ),
        ];
        if values.iter().any(|(_, v)| v.is_some() != solved) {
            return Err(CellFault::ValuesVsStatus { status: status() });
        }
        let best = [
            ("best_value", self.best_value),
            ("theta_at_best_deg", self.theta_at_best_deg),
        ];
        for (key, v) in values.iter().chain(&best) {
            let Some(value) = *v else { continue };
            let negative = *key != "best_value" && value < 0.0;
            if !value.is_finite() || negative {
                let key = key.to_string();
                return Err(CellFault::BadValue { key, value });
            }
        }
        self.check_thetas(c)?;
        self.check_amplitudes()?;
        let limit_fits = match self.status {
            Status::Solved => matches!(self.limit, Some(CellLimit::Strain | CellLimit::Bound)),
            Status::Infeasible => self.limit == Some(CellLimit::Infeasible),
            Status::MaxIterations | Status::NumericalError => self.limit.is_none(),
        };
        if !limit_fits {
            let limit = limit_name(self.limit);
            return Err(CellFault::LimitVsStatus {
                limit,
                status: status(),
            });
        }
        let bound_by_link = matches!(self.limit, Some(CellLimit::Strain | CellLimit::Infeasible));
        if let Some(name) = self.binding_region.as_deref() {
            if !crate::model::regions::is_region_name(name) {
                let name = crate::error::clip(name);
                return Err(CellFault::RegionName { name });
            }
        }
        if self.binding_link.is_some() != bound_by_link
            || self.binding_region.is_some() != bound_by_link
        {
            let limit = limit_name(self.limit);
            return Err(CellFault::LinkVsLimit { limit });
        }
        self.check_best(c)
    }

    /// theta_max within the bounds; the theta_max of the largest
    /// amplitude and of the best value within [lower bound, theta_max].
    fn check_thetas(&self, c: &EnvelopeConfig) -> Result<(), CellFault> {
        let [lo, hi] = c.theta_max_bounds_deg;
        // Bounds go to radians and back: allow for the round trip.
        let slack = 1e-9 * (1.0 + lo.abs().max(hi.abs()));
        let within = |key: &str, v: Option<f64>, lo: f64, hi: f64| match v {
            Some(value) if value < lo - slack || value > hi + slack => {
                Err(CellFault::OutOfBounds {
                    key: key.to_string(),
                    value,
                    lo,
                    hi,
                })
            }
            _ => Ok(()),
        };
        within("theta_max_deg", self.theta_max_deg, lo, hi)?;
        let top = self.theta_max_deg.unwrap_or(hi);
        within(
            "theta_at_max_amplitude_deg",
            self.theta_at_max_amplitude_deg,
            lo,
            top,
        )?;
        within("theta_at_best_deg", self.theta_at_best_deg, lo, top)
    }

    /// Each amplitude within what a skeleton can make, and the one at
    /// theta_max at most the largest over [lower bound, theta_max] (to the
    /// rounding of one evaluation).
    fn check_amplitudes(&self) -> Result<(), CellFault> {
        let at = |key: &str, value: Option<f64>, most: f64| match value {
            Some(value) if value > most => Err(CellFault::Amplitude {
                key: key.to_string(),
                value,
                most,
            }),
            _ => Ok(()),
        };
        at("max_amplitude_mm", self.max_amplitude_mm, MAX_AMPLITUDE_MM)?;
        let largest = self.max_amplitude_mm.unwrap_or(MAX_AMPLITUDE_MM);
        at("amplitude_mm", self.amplitude_mm, largest * (1.0 + 1e-9))
    }

    /// A best value of a hydro objective: only in an envelope of one, only
    /// for a solved cell, with its theta_max.
    fn check_best(&self, c: &EnvelopeConfig) -> Result<(), CellFault> {
        let bad = |why: &str| {
            Err(CellFault::Best {
                why: why.to_string(),
            })
        };
        let given = self.best_value.is_some();
        if !c.objective.is_hydro() && (given || self.theta_at_best_deg.is_some()) {
            return bad("`best_value` belongs to envelopes of a hydro objective; this one's is the amplitude");
        }
        if given != self.theta_at_best_deg.is_some() {
            return bad("`best_value` and `theta_at_best_deg` come together");
        }
        if given && self.status != Status::Solved {
            return bad("a best value is given only when the status is solved");
        }
        Ok(())
    }
}

impl Cell {
    /// Checks that the binding link (if any) is a link of `skel` and the
    /// binding region that link's region under `limits`.
    pub fn check_binding(&self, skel: &Skeleton, limits: &Limits) -> Result<(), CellFault> {
        let Some(link) = self.binding_link else {
            return Ok(());
        };
        let index = skel
            .links()
            .iter()
            .position(|l| l.radial == link.radial && l.joint == link.joint)
            .ok_or(CellFault::NoSuchLink {
                radial: link.radial,
                joint: link.joint,
            })?;
        let set = limits.regions();
        let expected = &set.regions[limits.region_of[index]].name;
        match &self.binding_region {
            Some(found) if found != expected => Err(CellFault::WrongRegion {
                found: crate::error::clip(found),
                expected: expected.clone(),
            }),
            _ => Ok(()),
        }
    }
}

impl Study {
    /// Checks a cell read back for this study ([`Cell::check`] and
    /// [`Cell::check_binding`] on its skeleton and limits).
    pub fn check_cell(&self, cell: &Cell) -> Result<(), CellFault> {
        cell.check(&self.config)?;
        cell.check_binding(&self.skel, &self.limits)
    }
}
