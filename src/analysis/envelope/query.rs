//! Queries of a finished envelope, without simulating: [`Envelope::forward`]
//! (bilinear interpolation of the largest theta_max and amplitude at a
//! gait, and whether a demanded gait is feasible) and
//! [`Envelope::inverse`] (where on the grid a demand is reachable).
//! An envelope of a hydro objective answers in that objective too: its
//! best value, interpolated the same way, and demands of it
//! ([`Demand::Value`]).

use super::{Axis, Envelope};
use crate::analysis::maxamp::Objective;
use crate::error::{Error, InputError, Result};
use serde::Serialize;
use std::fmt::Write as _;
use std::path::Path;

/// Bilinear interpolation of a grid at fractional indices; `None` when a
/// corner has no value.
fn bilinear(g: &[Vec<Option<f64>>], fi: f64, fj: f64) -> Option<f64> {
    let (nx, ny) = (g[0].len(), g.len());
    let i0 = (fi.floor() as usize).min(nx.saturating_sub(2));
    let j0 = (fj.floor() as usize).min(ny.saturating_sub(2));
    let (i1, j1) = ((i0 + 1).min(nx - 1), (j0 + 1).min(ny - 1));
    let (u, v) = (
        if i1 > i0 { fi - i0 as f64 } else { 0.0 },
        if j1 > j0 { fj - j0 as f64 } else { 0.0 },
    );
    let (a, b, c, d) = (g[j0][i0]?, g[j0][i1]?, g[j1][i0]?, g[j1][i1]?);
    Some((1.0 - v) * ((1.0 - u) * a + u * b) + v * ((1.0 - u) * c + u * d))
}

/// A gait to check in a forward query.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Demand {
    /// theta_max (deg).
    ThetaMax(f64),
    /// Amplitude at the target (mm).
    Amplitude(f64),
    /// A value of the envelope's objective, in its unit (the amplitude in
    /// mm for an amplitude envelope).
    Value(f64),
}

impl Demand {
    /// Refuses a demand that is not a finite number (`--amplitude NaN`).
    pub fn check(self) -> Result<Demand> {
        let (item, v) = match self {
            Demand::ThetaMax(t) => ("theta_max", t),
            Demand::Amplitude(a) => ("amplitude", a),
            Demand::Value(v) => ("value", v),
        };
        if !v.is_finite() {
            return Err(Error::setting(
                item,
                format!("{v}: the demand must be a finite number"),
            ));
        }
        Ok(self)
    }
}

/// The answer of a forward query: the `envelope query --json` object.
/// `theta_max_deg`, `amplitude_mm`, `feasible`, `margin` are a contract.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ForwardAnswer {
    /// The x input's name and value.
    pub x: (String, f64),
    /// The y input's name and value.
    pub y: (String, f64),
    /// Largest feasible theta_max there (deg), interpolated; `null` when a
    /// neighbouring cell has no feasible gait.
    pub theta_max_deg: Option<f64>,
    /// Largest amplitude there (mm), interpolated.
    pub amplitude_mm: Option<f64>,
    /// Amplitude over chord.
    pub amplitude_per_chord: Option<f64>,
    /// Whether the given gait is within the envelope (only with a gait).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub feasible: Option<bool>,
    /// Largest value minus the given one (deg or mm; negative when not
    /// feasible; `null` when no feasible gait is near).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub margin: Option<Option<f64>>,
    /// `deg` or `mm`, or the objective's unit.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub margin_unit: Option<String>,
    /// The objective of a hydro envelope (absent for the amplitude).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub objective: Option<Objective>,
    /// Its best value there, interpolated (`null` when a neighbouring cell
    /// has none), in `best_unit`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub best_value: Option<Option<f64>>,
    /// The objective's unit (`N`, `N/W`; empty for the efficiency).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub best_unit: Option<String>,
}

impl ForwardAnswer {
    /// The `envelope query --json` object: the fields, with `x` and `y`
    /// written as the axes' names (`"nc": 0.6`).
    pub fn to_json_value(&self) -> serde_json::Value {
        let mut v = serde_json::to_value(self).unwrap_or_default();
        if let Some(o) = v.as_object_mut() {
            o.remove("x");
            o.remove("y");
            o.insert(self.x.0.clone(), self.x.1.into());
            o.insert(self.y.0.clone(), self.y.1.into());
        }
        v
    }
}

impl Envelope {
    /// Refuses a shard's file (`file` labels the error): a shard holds
    /// every N-th cell, so neither the four cells around a point nor a
    /// column of the grid are in it, and its missing cells would read as
    /// infeasible. Queries ([`Envelope::forward`], [`Envelope::inverse`])
    /// answer only for a whole envelope.
    pub fn check_whole(&self, file: &Path) -> Result<()> {
        match self.shard {
            Some(s) => Err(Error::input(
                file,
                None,
                InputError::ShardQuery {
                    index: s.index,
                    count: s.count,
                },
            )),
            None => Ok(()),
        }
    }

    /// Fractional grid index of value `v` on `axis`, refusing values off
    /// the grid.
    fn frac(axis: &Axis, v: f64) -> Result<f64> {
        let (a, b) = (axis.lo().user(), axis.hi().user());
        if !v.is_finite() || v < a || v > b {
            return Err(Error::setting(
                axis.param.name(),
                format!("{v} is outside the envelope's grid [{a}, {b}]"),
            ));
        }
        Ok(if axis.n == 1 {
            0.0
        } else {
            (v - a) / (b - a) * (axis.n - 1) as f64
        })
    }

    /// The largest theta_max and amplitude at (x, y) by bilinear
    /// interpolation between the four surrounding cells (no simulation),
    /// and, for a demanded gait, whether it is feasible and by what margin.
    /// Refuses a shard ([`Envelope::check_whole`]).
    ///
    /// ```
    /// use raygait::analysis::envelope::{Axis, EnvelopeSetup, Study};
    /// use raygait::prelude::*;
    /// let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    /// let (skel, _) = read_skeleton(&root.join("data/skeletons/cownose.csv"), SkeletonOptions::default())?;
    /// let (skel_file, regions_file) = (root.join("data/skeletons/cownose.csv"), root.join("data/regions/cownose.toml"));
    /// let mut setup = EnvelopeSetup::new(skel_file.clone(), regions_file.clone());
    /// setup.x = Axis::new(Param::Nc, 0.0, 1.0, 3)?;
    /// setup.y = Axis::new(Param::Ns, 0.0, 1.0, 2)?;
    /// setup.fix.insert("delta".into(), 0.5);
    /// let regions = RegionSet::read(&regions_file)?;
    /// let sums = [raygait::io::fnv1a64(&raygait::io::read(&skel_file)?), raygait::io::fnv1a64(&raygait::io::read(&regions_file)?)];
    /// let study = Study::from_loaded(&setup, skel.clone(), Vec::new(), regions.clone(), sums)?;
    /// let todo: Vec<usize> = (0..study.config.cells()).collect();
    /// let cells = study.compute(&todo, 1, &|_| Ok(()))?;
    /// use raygait::analysis::envelope::{Demand, Envelope};
    /// let env = Envelope::new(study.config.clone(), None, cells);
    /// // At a grid node the answer is that cell's; a gait just under it is
    /// // inside, one just over it is not.
    /// let at = env.cells[1].theta_max_deg.unwrap();
    /// let a = env.forward(0.5, 0.0, Some(Demand::ThetaMax(at - 0.01)))?;
    /// assert!((a.theta_max_deg.unwrap() - at).abs() < 1e-12);
    /// assert_eq!(a.feasible, Some(true));
    /// let b = env.forward(0.5, 0.0, Some(Demand::ThetaMax(at + 0.01)))?;
    /// assert_eq!(b.feasible, Some(false));
    /// # Ok::<(), raygait::Error>(())
    /// ```
    pub fn forward(&self, x: f64, y: f64, demand: Option<Demand>) -> Result<ForwardAnswer> {
        self.check_whole(Path::new("the envelope"))?;
        let demand = demand.map(Demand::check).transpose()?;
        let c = &self.config;
        let (fi, fj) = (Envelope::frac(&c.x, x)?, Envelope::frac(&c.y, y)?);
        let theta = bilinear(&self.theta_grid(), fi, fj);
        let amp = bilinear(&self.amplitude_grid(), fi, fj);
        let hydro = c.objective.is_hydro();
        let best = hydro.then(|| bilinear(&self.objective_grid(), fi, fj));
        let (feasible, margin, unit) = match demand {
            None => (None, None, None),
            Some(Demand::ThetaMax(t)) => {
                let m = theta.map(|v| v - t);
                (
                    Some(m.is_some_and(|m| m >= 0.0)),
                    Some(m),
                    Some("deg".to_string()),
                )
            }
            Some(Demand::Amplitude(a)) => {
                let m = amp.map(|v| v - a);
                (
                    Some(m.is_some_and(|m| m >= 0.0)),
                    Some(m),
                    Some("mm".to_string()),
                )
            }
            Some(Demand::Value(d)) => {
                let m = best.unwrap_or(amp).map(|v| v - d);
                (
                    Some(m.is_some_and(|m| m >= 0.0)),
                    Some(m),
                    Some(c.objective.unit().to_string()),
                )
            }
        };
        Ok(ForwardAnswer {
            x: (c.x.param.name().into(), x),
            y: (c.y.param.name().into(), y),
            theta_max_deg: theta,
            amplitude_mm: amp,
            amplitude_per_chord: amp.map(|a| a / c.chord_mm),
            feasible,
            margin,
            margin_unit: unit,
            objective: hydro.then_some(c.objective),
            best_value: best,
            best_unit: hydro.then(|| c.objective.unit().to_string()),
        })
    }
}

/// One stretch along y, at one x, where a demand is met.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Stretch {
    /// The x value (a grid value).
    pub x: f64,
    /// First y (linearly interpolated where the demand is crossed).
    pub y_from: f64,
    /// Last y.
    pub y_to: f64,
}

/// The answer of an inverse query.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct InverseAnswer {
    /// The x and y input names.
    pub axes: (String, String),
    /// What is demanded: `amplitude_mm`, `theta_max_deg`, or the key of a
    /// hydro envelope's objective (`thrust_n`, `efficiency`,
    /// `thrust_per_power_n_per_w`).
    pub demand: String,
    /// The demanded value.
    pub required: f64,
    /// Cells that meet it.
    pub cells_reaching: usize,
    /// All cells.
    pub total_cells: usize,
    /// The region, as stretches along y at each x.
    pub stretches: Vec<Stretch>,
    /// The cells that meet it: (x, y, largest value).
    pub cells: Vec<(f64, f64, f64)>,
}

impl Envelope {
    /// The region of the grid where the largest amplitude (or theta_max,
    /// or the best value of the objective) reaches `demand`: per x column,
    /// the stretches of y, with ends interpolated linearly between cells.
    /// Refuses a demand that is not finite ([`Demand::check`]) and a
    /// shard ([`Envelope::check_whole`]).
    ///
    /// ```
    /// use raygait::analysis::envelope::{Axis, Demand, EnvelopeSetup, Envelope, Study};
    /// use raygait::prelude::*;
    /// let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    /// let mut setup = EnvelopeSetup::new(
    ///     root.join("data/skeletons/cownose.csv"),
    ///     root.join("data/regions/cownose.toml"),
    /// );
    /// setup.x = Axis::new(Param::Nc, 0.0, 1.0, 3)?;
    /// setup.y = Axis::new(Param::Ns, 0.0, 1.0, 3)?;
    /// setup.fix.insert("delta".into(), 0.5);
    /// let study = Study::new(&setup, root)?;
    /// let todo: Vec<usize> = (0..study.config.cells()).collect();
    /// let cells = study.compute(&todo, 1, &|_| Ok(()))?;
    /// let env = Envelope::new(study.config.clone(), None, cells);
    /// // Demanding the median of the cells' largest amplitudes: exactly
    /// // the cells at or above it answer, and no cell under it.
    /// let mut amps: Vec<f64> = env.cells.iter().filter_map(|c| c.max_amplitude_mm).collect();
    /// amps.sort_by(f64::total_cmp);
    /// let median = amps[amps.len() / 2];
    /// let ans = env.inverse(Demand::Amplitude(median))?;
    /// assert_eq!(ans.cells_reaching, amps.iter().filter(|&&a| a >= median).count());
    /// assert!(ans.cells.iter().all(|&(_, _, a)| a >= median));
    /// assert!(env.inverse(Demand::Amplitude(f64::NAN)).is_err());
    /// # Ok::<(), raygait::Error>(())
    /// ```
    pub fn inverse(&self, demand: Demand) -> Result<InverseAnswer> {
        self.check_whole(Path::new("the envelope"))?;
        let demand = demand.check()?;
        let c = &self.config;
        let (grid, name, req) = match demand {
            Demand::Amplitude(a) => (self.amplitude_grid(), "amplitude_mm", a),
            Demand::ThetaMax(t) => (self.theta_grid(), "theta_max_deg", t),
            Demand::Value(v) => (self.objective_grid(), c.objective.key(), v),
        };
        let mut stretches = Vec::new();
        let mut cells = Vec::new();
        for i in 0..c.x.n {
            let xv = c.x.value(i).user();
            let col: Vec<Option<f64>> = grid.iter().map(|row| row[i]).collect();
            let ok = |j: usize| col[j].is_some_and(|v| v >= req);
            let cross = |j0: usize, j1: usize| -> f64 {
                // Where the interpolated value crosses the demand between
                // two neighbouring cells (one meeting it, one not).
                match (col[j0], col[j1]) {
                    (Some(a), Some(b)) if a != b => {
                        let t = ((req - a) / (b - a)).clamp(0.0, 1.0);
                        c.y.value(j0).user() + t * (c.y.value(j1).user() - c.y.value(j0).user())
                    }
                    _ => c.y.value(if ok(j0) { j0 } else { j1 }).user(),
                }
            };
            let mut j = 0;
            while j < c.y.n {
                if !ok(j) {
                    j += 1;
                    continue;
                }
                let start = j;
                while j + 1 < c.y.n && ok(j + 1) {
                    j += 1;
                }
                let y_from = if start > 0 {
                    cross(start - 1, start)
                } else {
                    c.y.value(0).user()
                };
                let y_to = if j + 1 < c.y.n {
                    cross(j, j + 1)
                } else {
                    c.y.value(j).user()
                };
                stretches.push(Stretch {
                    x: xv,
                    y_from,
                    y_to,
                });
                for (jj, v) in col.iter().enumerate().take(j + 1).skip(start) {
                    cells.push((xv, c.y.value(jj).user(), v.unwrap_or(f64::NAN)));
                }
                j += 1;
            }
        }
        Ok(InverseAnswer {
            axes: (c.x.param.name().into(), c.y.param.name().into()),
            demand: name.into(),
            required: req,
            cells_reaching: cells.len(),
            total_cells: c.cells(),
            stretches,
            cells,
        })
    }
}

impl ForwardAnswer {
    /// A short human-readable answer.
    pub fn human(&self) -> String {
        let f = |v: Option<f64>, unit: &str| {
            v.map_or("none feasible".into(), |v| format!("{v:.4} {unit}"))
        };
        let mut out = format!(
            "at {} = {}, {} = {}:\n  largest theta_max: {}\n  largest amplitude: {}",
            self.x.0,
            self.x.1,
            self.y.0,
            self.y.1,
            f(self.theta_max_deg, "deg"),
            f(self.amplitude_mm, "mm")
        );
        if let (Some(o), Some(v)) = (self.objective, self.best_value) {
            let _ = write!(out, "\n  best {}: {}", o.name(), f(v, o.unit()).trim_end());
        }
        if let (Some(ok), Some(m)) = (self.feasible, self.margin) {
            let unit = self.margin_unit.as_deref().unwrap_or("");
            let _ = write!(
                out,
                "\n  the given gait is {}{}",
                if ok { "FEASIBLE" } else { "NOT FEASIBLE" },
                m.map_or(String::new(), |m| format!(" (margin {m:+.4} {unit})"))
            );
        }
        out
    }
}

impl InverseAnswer {
    /// A short human-readable answer.
    pub fn human(&self) -> String {
        let mut out = format!(
            "{} of {} cells reach {} >= {}",
            self.cells_reaching, self.total_cells, self.demand, self.required
        );
        for s in &self.stretches {
            let _ = write!(
                out,
                "\n  {} = {}: {} from {:.4} to {:.4}",
                self.axes.0, s.x, self.axes.1, s.y_from, s.y_to
            );
        }
        out
    }
}
