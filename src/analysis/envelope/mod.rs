//! Envelopes: the largest feasible flap over a grid of two gait inputs.
//!
//! Each cell of the grid (two of Nc, Ns, delta; the others fixed, delta
//! optionally tied as delta = rho*theta_max) is solved by
//! [`largest_theta`]: the largest feasible theta_max (the end of the
//! feasible interval that contains its lower bound), the amplitude it gives
//! at the target point, the largest amplitude over that interval, and the
//! binding region. A cell is the same computation as `maxamp` with only
//! theta_max free at the cell's inputs.
//!
//! Objectives (issue 17 section 3). With a hydro objective (mean thrust,
//! Froude efficiency or thrust per input power at a given flow; see
//! [`crate::analysis::maxamp::Objective`]) a cell also holds the best value
//! of that objective over its feasible theta_max interval, found as
//! `maxamp --objective` finds it with only theta_max free
//! ([`best_on_interval`]: a scan and a golden-section refinement, every
//! candidate within every strain limit). The amplitude objective is the
//! default, and its files are those written before objectives existed.
//!
//! Cells are deterministic and their values are stored exactly (shortest
//! round-trip decimals), so a resumed or sharded run writes the same bytes
//! as a whole one. This module is the computation over a loaded skeleton
//! and region set, and the queries of a finished envelope (`query.rs`); the
//! envelope file, its checkpoint and shard files are `crate::io::envelope`,
//! and the run with checkpoint, resume and shards is
//! `crate::request::envelope::sweep`.

mod check;
mod grid;
mod query;

pub use grid::{Axis, Shard, DEFAULT_X, DEFAULT_Y, MAX_AXIS};
pub use query::{Demand, ForwardAnswer, InverseAnswer, Stretch};

use crate::analysis::hydro::FlowConditions;
use crate::analysis::maxamp::{
    best_on_interval, largest_theta, GaitSpace, Goal, LinkRef, MaxAmpSettings, Model, Objective,
    Param, SpaceSpec, Status, Target, ThetaLimit,
};
use crate::error::{Error, Result};
use crate::model::gait::{GaitDeg, ATLANTIC_TABLE1, COWNOSE_TABLE1};
use crate::model::kinematics::{EvalOptions, Workspace};
use crate::model::regions::{Limits, RegionSet};
use crate::model::skeleton::Skeleton;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::PathBuf;

/// How an envelope is set up: the inputs of `raygait::request::envelope`
/// once read and checked there. Paths are as given (relative to the
/// working folder or problem file) and only recorded.
#[derive(Debug, Clone, PartialEq)]
pub struct EnvelopeSetup {
    /// Skeleton joint table.
    pub skeleton: PathBuf,
    /// Flatness tolerance (mm); default 1% of the chord.
    pub max_rest_z: Option<f64>,
    /// Region file.
    pub regions: PathBuf,
    /// Level k.
    pub level: f64,
    /// Target point.
    pub target: Target,
    /// X axis.
    pub x: Axis,
    /// Y axis.
    pub y: Axis,
    /// Fixed values of the inputs that are not axes (edge units), and `phase`.
    pub fix: BTreeMap<String, f64>,
    /// Bounds; only `theta_max` (deg) applies.
    pub bounds: BTreeMap<String, [f64; 2]>,
    /// delta = ratio * theta_max in every cell.
    pub delta_ratio: Option<f64>,
    /// Whose Table 1 gait to mark: `cownose`, `atlantic` or `both`; default
    /// from the region file's `species`, both when it names neither.
    pub species: Option<String>,
    /// theta_max (deg) of the feasible-boundary contour; default the marked
    /// species' Table 1 theta_max.
    pub contour_theta_max_deg: Option<f64>,
    /// Samples per cycle.
    pub steps: usize,
    /// Scan step in theta_max (deg).
    pub scan_step_deg: f64,
    /// Tolerance on theta_max (deg).
    pub theta_tol_deg: f64,
    /// What each cell maximizes (default the amplitude).
    pub objective: Objective,
    /// The flow of a hydro objective (`speed` m/s, `frequency` Hz,
    /// `density` kg/m^3).
    pub flow: Option<FlowConditions>,
}

impl EnvelopeSetup {
    /// A setup with the defaults for the two files.
    pub fn new(skeleton: PathBuf, regions: PathBuf) -> Self {
        let settings = MaxAmpSettings::default();
        EnvelopeSetup {
            skeleton,
            max_rest_z: None,
            regions,
            level: 0.0,
            target: Target::Tip,
            x: DEFAULT_X,
            y: DEFAULT_Y,
            fix: BTreeMap::new(),
            bounds: BTreeMap::new(),
            delta_ratio: None,
            species: None,
            contour_theta_max_deg: None,
            steps: settings.steps,
            scan_step_deg: settings.scan_step_deg,
            theta_tol_deg: settings.theta_tol_deg,
            objective: Objective::Amplitude,
            flow: None,
        }
    }
}

/// Everything that determines an envelope's cells and figure, as stored in
/// its file. The fingerprint covers all of it except the paths.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnvelopeConfig {
    /// Skeleton path, as given.
    pub skeleton: String,
    /// FNV-1a 64 of the skeleton file's bytes (hex).
    pub skeleton_checksum: String,
    /// Region file path, as given.
    pub regions: String,
    /// FNV-1a 64 of the region file's bytes (hex).
    pub regions_checksum: String,
    /// The region file's `species` text.
    pub species: String,
    /// Level k.
    pub level: f64,
    /// Target point.
    pub target: Target,
    /// X axis.
    pub x: Axis,
    /// Y axis.
    pub y: Axis,
    /// Values of the inputs that are not axes (edge units; `delta` absent
    /// when tied by `delta_ratio`), and `phase`.
    pub fixed: BTreeMap<String, f64>,
    /// delta = ratio * theta_max.
    pub delta_ratio: Option<f64>,
    /// Bounds of theta_max (deg).
    pub theta_max_bounds_deg: [f64; 2],
    /// Samples per cycle.
    pub steps: usize,
    /// Scan step (deg).
    pub scan_step_deg: f64,
    /// Tolerance on theta_max (deg).
    pub theta_tol_deg: f64,
    /// Chord of the skeleton (mm).
    pub chord_mm: f64,
    /// Table 1 gaits marked on the figure (`cownose`, `atlantic`).
    pub marks: Vec<String>,
    /// theta_max (deg) of the feasible-boundary contour.
    pub contour_theta_max_deg: f64,
    /// What each cell maximizes; absent (the amplitude) in files written
    /// before objectives existed, and for the amplitude still.
    #[serde(default, skip_serializing_if = "Objective::is_amplitude")]
    pub objective: Objective,
    /// The flow of a hydro objective; absent for the amplitude.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub flow: Option<FlowConditions>,
}

impl EnvelopeConfig {
    /// Number of cells.
    pub fn cells(&self) -> usize {
        self.x.n * self.y.n
    }

    /// Cell `k`'s grid indices (i along x, j along y): k = j*nx + i.
    pub(crate) fn ij(&self, k: usize) -> (usize, usize) {
        (k % self.x.n, k / self.x.n)
    }
}

/// A Table 1 gait by species name.
///
/// The cownose row of the paper's Table 1 (theta_max 1.45 deg, Nc 0.2,
/// Ns 0.2, delta 0.5 deg):
///
/// ```
/// use raygait::analysis::envelope::table1;
/// let g = table1("cownose").unwrap();
/// assert_eq!((g.theta_max_deg, g.nc, g.ns, g.delta_deg), (1.45, 0.2, 0.2, 0.5));
/// assert!(table1("manta").is_none());
/// ```
pub fn table1(name: &str) -> Option<GaitDeg> {
    match name {
        "cownose" => Some(COWNOSE_TABLE1),
        "atlantic" => Some(ATLANTIC_TABLE1),
        _ => None,
    }
}

/// What limits a cell's theta_max.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CellLimit {
    /// A link reaches its strain limit.
    Strain,
    /// theta_max reaches its upper bound within every limit.
    Bound,
    /// Even theta_max's lower bound is over a limit.
    Infeasible,
}

/// One solved cell.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Cell {
    /// Cell number k = j*nx + i.
    pub k: usize,
    /// The x input's value (edge units).
    pub x: f64,
    /// The y input's value (edge units).
    pub y: f64,
    /// Largest feasible theta_max (deg); `null` when infeasible.
    pub theta_max_deg: Option<f64>,
    /// Amplitude at the target there (mm).
    pub amplitude_mm: Option<f64>,
    /// Largest amplitude for theta_max up to `theta_max_deg` (mm).
    pub max_amplitude_mm: Option<f64>,
    /// theta_max giving it (deg).
    pub theta_at_max_amplitude_deg: Option<f64>,
    /// The best value of a hydro objective for theta_max up to
    /// `theta_max_deg` (its unit: [`Objective::unit`]); absent for the
    /// amplitude (whose best is `max_amplitude_mm`), and where no feasible
    /// gait has a defined value.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub best_value: Option<f64>,
    /// theta_max giving `best_value` (deg).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub theta_at_best_deg: Option<f64>,
    /// What limits theta_max; `null` when the search failed (see `status`).
    pub limit: Option<CellLimit>,
    /// Region of the binding (or, when infeasible, the worst) link.
    pub binding_region: Option<String>,
    /// That link.
    pub binding_link: Option<LinkRef>,
    /// How the search ended.
    pub status: Status,
    /// Model evaluations.
    pub evaluations: usize,
}

/// A loaded study: the skeleton, its limits and the envelope's config.
#[derive(Debug)]
pub struct Study {
    /// The config (stored in the envelope file).
    pub config: EnvelopeConfig,
    /// The skeleton.
    pub skel: Skeleton,
    /// The regions.
    pub set: RegionSet,
    /// Limits at the level.
    pub limits: Limits,
    /// Warnings from reading the skeleton.
    pub warnings: Vec<String>,
    space: GaitSpace,
    settings: MaxAmpSettings,
}

fn marks_for(species: Option<&str>, text: &str) -> Result<Vec<String>> {
    let both = || vec!["cownose".to_string(), "atlantic".to_string()];
    match species.map(|s| s.trim().to_lowercase()) {
        Some(s) if s == "cownose" => Ok(vec![s]),
        Some(s) if s == "atlantic" => Ok(vec![s]),
        Some(s) if s == "both" => Ok(both()),
        Some(s) => Err(Error::setting(
            "species",
            format!("`{s}`: use cownose, atlantic or both"),
        )),
        None => {
            let t = text.to_lowercase();
            let (c, a) = (
                t.contains("cownose") || t.contains("rhinoptera"),
                t.contains("atlantic") || t.contains("dasyatis"),
            );
            // A region file that names neither species (a user's own)
            // marks neither: their Table 1 gaits are not its gaits.
            Ok(match (c, a) {
                (true, false) => vec!["cownose".into()],
                (false, true) => vec!["atlantic".into()],
                (true, true) => both(),
                (false, false) => Vec::new(),
            })
        }
    }
}

/// The two swept axes of `setup`, checked: a grid of a size the limits
/// allow, over two different inputs.
fn grid_axes(setup: &EnvelopeSetup) -> Result<(Axis, Axis)> {
    let x = setup.x.checked("x")?;
    let y = setup.y.checked("y")?;
    crate::model::limits::check_count(
        "grid cells (x N times y N)",
        x.n * y.n,
        crate::model::limits::MAX_GRID_CELLS,
    )?;
    if x.param == y.param {
        return Err(Error::setting(
            "y",
            format!(
                "both axes are {}: sweep two different inputs",
                x.param.name()
            ),
        ));
    }
    Ok((x, y))
}

/// The gait space every cell searches (theta_max only, between its
/// bounds) and the inputs held fixed, in report units by name. Refuses a
/// fixed or bounded input that the axes or theta_max's search already set.
fn theta_space(
    setup: &EnvelopeSetup,
    x: &Axis,
    y: &Axis,
) -> Result<(GaitSpace, BTreeMap<String, f64>)> {
    for name in setup.bounds.keys() {
        if name != "theta_max" {
            return Err(Error::setting(
                "bounds",
                format!(
                    "`{name}`: only theta_max has bounds in an envelope (the axes set the rest)"
                ),
            ));
        }
    }
    for axis in [x, y] {
        if setup.fix.contains_key(axis.param.name()) {
            return Err(Error::setting(
                "fix",
                format!("`{}` is an axis: do not also fix it", axis.param.name()),
            ));
        }
        if axis.param == Param::Delta && setup.delta_ratio.is_some() {
            return Err(Error::setting(
                "delta_ratio",
                "delta is an axis: do not also tie it to theta_max",
            ));
        }
    }
    if setup.fix.contains_key("theta_max") {
        return Err(Error::setting(
            "fix",
            "theta_max is what each cell solves for: it cannot be fixed",
        ));
    }
    let spec = SpaceSpec {
        fix: setup.fix.clone(),
        bounds: setup.bounds.clone(),
        free: Vec::new(),
        delta_ratio: setup.delta_ratio,
    };
    let mut space = spec.space()?;
    let t = Param::ThetaMax.index();
    // Only theta_max is searched; an input neither an axis nor fixed
    // is at its value (0), as `fixed` records it, not at a bound.
    space.free = std::array::from_fn(|i| i == t);
    let mut fixed = BTreeMap::new();
    for p in [Param::Nc, Param::Ns, Param::Delta] {
        let axis = p == x.param || p == y.param;
        let tied = p == Param::Delta && setup.delta_ratio.is_some();
        if !(axis || tied) {
            fixed.insert(p.name().to_string(), p.to_user(space.value[p.index()]));
        }
    }
    fixed.insert("phase".into(), space.phase);
    Ok((space, fixed))
}

/// The theta_max (degrees) of the amplitude contour the figure draws: the
/// setup's, checked, or the Table 1 theta_max of the first marked species.
fn contour_theta_max_deg(setup: &EnvelopeSetup, marks: &[String]) -> Result<f64> {
    match setup.contour_theta_max_deg {
        Some(c) if c.is_finite() && c > 0.0 => Ok(c),
        Some(c) => Err(Error::setting(
            "contour_theta_max_deg",
            format!("{c} must be a positive number of degrees"),
        )),
        // With no species marked, the contour stays at the cownose
        // Table 1 theta_max, as it was for such files before.
        None => Ok(table1(marks.first().map_or("cownose", String::as_str))
            .map_or(1.0, |g| g.theta_max_deg)),
    }
}

impl Study {
    /// The study of `setup` on a skeleton and regions already loaded (the
    /// setup's paths are only recorded); `checksums` are the FNV-1a 64 of
    /// the skeleton's and the region file's bytes. Checks every setting.
    pub fn from_loaded(
        setup: &EnvelopeSetup,
        skel: Skeleton,
        warnings: Vec<String>,
        set: RegionSet,
        checksums: [u64; 2],
    ) -> Result<Study> {
        let limits = Limits::new(&skel, &set, setup.level)?;
        let (x, y) = grid_axes(setup)?;
        let (space, fixed) = theta_space(setup, &x, &y)?;
        let t = Param::ThetaMax.index();
        let settings = MaxAmpSettings {
            steps: setup.steps,
            scan_step_deg: setup.scan_step_deg,
            theta_tol_deg: setup.theta_tol_deg,
            ..MaxAmpSettings::default()
        };
        settings.validate()?;
        let marks = marks_for(setup.species.as_deref(), &set.species)?;
        let contour = contour_theta_max_deg(setup, &marks)?;
        let config = EnvelopeConfig {
            skeleton: setup.skeleton.display().to_string(),
            skeleton_checksum: format!("{:016x}", checksums[0]),
            regions: setup.regions.display().to_string(),
            regions_checksum: format!("{:016x}", checksums[1]),
            species: set.species.clone(),
            level: setup.level,
            target: setup.target,
            x,
            y,
            fixed,
            delta_ratio: setup.delta_ratio,
            theta_max_bounds_deg: [space.lo[t].to_degrees(), space.hi[t].to_degrees()],
            steps: settings.steps,
            scan_step_deg: settings.scan_step_deg,
            theta_tol_deg: settings.theta_tol_deg,
            chord_mm: skel.chord(),
            marks,
            contour_theta_max_deg: contour,
            objective: setup.objective,
            flow: setup.flow.filter(|_| setup.objective.is_hydro()),
        };
        // Resolves the target and the objective's flow now, so a bad
        // station or flow is refused before work.
        let model = Model::new(&skel, &limits, setup.target)?;
        Goal::new(&model, config.objective, config.flow, settings.steps)?;
        Ok(Study {
            config,
            skel,
            set,
            limits,
            warnings,
            space,
            settings,
        })
    }

    /// The model every cell uses.
    pub fn model(&self) -> Result<Model<'_>> {
        Model::new(&self.skel, &self.limits, self.config.target)
    }

    /// Refuses a sweep on `threads` workers that could not start (too
    /// many threads; a model, workspace or objective that cannot be
    /// built, such as a flow out of range) before anything is written.
    pub fn ready(&self, threads: usize) -> Result<()> {
        crate::model::limits::check_count("threads", threads, crate::model::limits::MAX_THREADS)?;
        let model = self.model()?;
        self.workspace()?;
        self.goal(&model)?;
        Ok(())
    }

    /// A workspace for [`Study::cell`].
    pub fn workspace(&self) -> Result<Workspace> {
        Workspace::uniform(&self.skel, self.settings.steps, EvalOptions::default())
    }

    /// The objective of every cell, on `model` (from [`Study::model`]).
    pub fn goal<'m>(&self, model: &'m Model<'m>) -> Result<Goal<'m>> {
        let c = &self.config;
        Goal::new(model, c.objective, c.flow, self.settings.steps)
    }

    /// The space of one cell: theta_max free within its bounds, the axes'
    /// inputs at cell `k`'s values and the rest fixed (library units).
    pub fn cell_space(&self, k: usize) -> GaitSpace {
        let c = &self.config;
        let (i, j) = c.ij(k);
        let mut space = self.space;
        for (axis, v) in [(&c.x, c.x.value(i)), (&c.y, c.y.value(j))] {
            space.value[axis.param.index()] = v.internal();
        }
        space
    }

    /// Solves cell `k` (< cells) for `goal` (from [`Study::goal`]).
    pub fn cell(&self, goal: &mut Goal, ws: &mut Workspace, k: usize) -> Result<Cell> {
        let model = goal.model();
        let c = &self.config;
        let (i, j) = c.ij(k);
        let (xv, yv) = (c.x.value(i), c.y.value(j));
        let mut x = self.space.base();
        x[c.x.param.index()] = xv.internal();
        x[c.y.param.index()] = yv.internal();
        let t = Param::ThetaMax.index();
        let (lo, hi) = (self.space.lo[t], self.space.hi[t]);
        let ts = largest_theta(model, ws, &self.space, &x, lo, hi, &self.settings)?;
        let ok = ts.status == Status::Solved;
        let (limit, link) = match (ts.status, ts.limit) {
            (Status::Infeasible, _) => (Some(CellLimit::Infeasible), Some(ts.worst.0)),
            (Status::Solved, ThetaLimit::Strain(l)) => (Some(CellLimit::Strain), Some(l)),
            (Status::Solved, ThetaLimit::UpperBound) => (Some(CellLimit::Bound), None),
            _ => (None, None),
        };
        let deg = |v: f64| ok.then(|| v.to_degrees());
        let mm = |v: f64| ok.then_some(v);
        let mut evaluations = ts.evaluations;
        let mut best = None;
        if ok && goal.objective().is_hydro() {
            let within = (lo, ts.theta_max);
            let (bt, v, n) = best_on_interval(goal, ws, &self.space, &x, within, &self.settings)?;
            evaluations += n;
            best = v.is_finite().then_some((v, bt.to_degrees()));
        }
        Ok(Cell {
            k,
            x: xv.user(),
            y: yv.user(),
            theta_max_deg: deg(ts.theta_max),
            amplitude_mm: mm(ts.amplitude),
            max_amplitude_mm: mm(ts.best_amplitude),
            theta_at_max_amplitude_deg: deg(ts.best_theta),
            best_value: best.map(|b| b.0),
            theta_at_best_deg: best.map(|b| b.1),
            limit,
            binding_region: link.map(|l| model.region_name(l).to_string()),
            binding_link: link.map(|l| model.link_ref(l)),
            status: ts.status,
            evaluations,
        })
    }

    /// Solves cells `todo` on `threads` threads (0: all cores), calling
    /// `done(cell)` as each finishes (from any thread). Returns them in the
    /// order of `todo`.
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
    /// assert_eq!(cells.len(), 6);
    /// // Each cell's theta_max is feasible there (level 0).
    /// let limits = Limits::new(&skel, &regions, 0.0)?;
    /// let mut ws = Workspace::uniform(&skel, 100, EvalOptions::default())?;
    /// for c in &cells {
    ///     let theta = c.theta_max_deg.expect("every cell of this grid is feasible");
    ///     evaluate(&skel, &mut ws, &Gait::from_degrees(theta, c.x, c.y, 0.5, 0.0))?;
    ///     assert!(Verdict::new(&skel, &ws, &limits).feasible, "cell {}", c.k);
    /// }
    /// # Ok::<(), raygait::Error>(())
    /// ```
    pub fn compute(
        &self,
        todo: &[usize],
        threads: usize,
        done: &(dyn Fn(&Cell) -> Result<()> + Sync),
    ) -> Result<Vec<Cell>> {
        use rayon::prelude::*;
        self.ready(threads)?;
        let model = self.model()?;
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| Error::setting("threads", e.to_string()))?;
        pool.install(|| {
            todo.par_iter()
                .map_init(
                    || self.workspace().ok().zip(self.goal(&model).ok()),
                    |scratch, &k| {
                        let (ws, goal) = scratch
                            .as_mut()
                            .ok_or_else(|| Error::setting("workspace", "could not be built"))?;
                        let cell = self.cell(goal, ws, k)?;
                        done(&cell)?;
                        Ok(cell)
                    },
                )
                .collect()
        })
    }
}

/// An envelope file: the config and the solved cells (all of them, or one
/// shard's).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Envelope {
    /// Always [`crate::io::envelope::FORMAT`].
    pub format: String,
    /// [`crate::io::envelope::VERSION`].
    pub version: u32,
    /// [`EnvelopeConfig::fingerprint`].
    pub fingerprint: String,
    /// What was computed.
    pub config: EnvelopeConfig,
    /// The slice, for a shard's file; `null` for a whole envelope.
    pub shard: Option<Shard>,
    /// Cells in increasing k.
    pub cells: Vec<Cell>,
}

impl Envelope {
    /// The grid of one cell value (None where unsolved), indexed [j][i].
    fn grid(&self, f: impl Fn(&Cell) -> Option<f64>) -> Vec<Vec<Option<f64>>> {
        let c = &self.config;
        let mut g = vec![vec![None; c.x.n]; c.y.n];
        for cell in &self.cells {
            let (i, j) = c.ij(cell.k);
            g[j][i] = f(cell);
        }
        g
    }

    /// Largest feasible theta_max (deg) per cell, `[j][i]`.
    pub fn theta_grid(&self) -> Vec<Vec<Option<f64>>> {
        self.grid(|c| c.theta_max_deg)
    }

    /// Largest amplitude (mm) per cell, `[j][i]`.
    pub fn amplitude_grid(&self) -> Vec<Vec<Option<f64>>> {
        self.grid(|c| c.max_amplitude_mm)
    }

    /// Best value of the envelope's objective per cell, `[j][i]`: the
    /// amplitude grid for the amplitude.
    pub(crate) fn objective_grid(&self) -> Vec<Vec<Option<f64>>> {
        if self.config.objective.is_hydro() {
            self.grid(|c| c.best_value)
        } else {
            self.amplitude_grid()
        }
    }

    /// How many solved cells' best gaits ([`Envelope::best_gaits`]) curl
    /// the margin of a radial of `s` segments past 90 deg, outside the
    /// model's domain ([`crate::model::gait::Gait::margin_curl`]).
    pub(crate) fn curled_cells(&self, s: usize) -> usize {
        self.best_gaits()
            .into_iter()
            .filter(|g| {
                crate::model::gait::Gait::from(*g)
                    .domain_warning(s)
                    .is_some()
            })
            .count()
    }

    /// The gait of `cell` at theta_max `theta` (deg): its axes' values,
    /// the fixed inputs, delta tied by the ratio when it is, degrees at the
    /// edge as [`crate::model::gait::GaitDeg`].
    pub fn cell_gait(&self, cell: &Cell, theta: f64) -> GaitDeg {
        let c = &self.config;
        let value = |p: Param| {
            if p == c.x.param {
                cell.x
            } else if p == c.y.param {
                cell.y
            } else if p == Param::Delta && c.delta_ratio.is_some() {
                c.delta_ratio.unwrap_or(0.0) * theta
            } else {
                c.fixed.get(p.name()).copied().unwrap_or(0.0)
            }
        };
        GaitDeg {
            theta_max_deg: theta,
            nc: value(Param::Nc),
            ns: value(Param::Ns),
            delta_deg: value(Param::Delta),
            phase: c.fixed.get("phase").copied().unwrap_or(0.0),
        }
    }

    /// The gaits of the solved cells at their best value (the objective's,
    /// or the largest amplitude's).
    pub fn best_gaits(&self) -> Vec<GaitDeg> {
        let hydro = self.config.objective.is_hydro();
        self.cells
            .iter()
            .filter_map(|cell| {
                let theta = if hydro {
                    cell.theta_at_best_deg
                } else {
                    cell.theta_at_max_amplitude_deg
                }?;
                Some(self.cell_gait(cell, theta))
            })
            .collect()
    }
}
