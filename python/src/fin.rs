//! The fin and one gait on it: `Skeleton`, `Gait`, `Regions`, `simulate`
//! and `verdict` (the library's `model` layer).

use crate::{lib, to_python};
use numpy::ndarray::{Array2, Array3};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3, PyArrayMethods, PyReadonlyArray2};
use pyo3::prelude::*;
use raygait::analysis::report::SimulateSummary;
use raygait::io::skeleton::{read_skeleton, skeleton_csv};
use raygait::io::{fnv1a64, read};
use raygait::model::kinematics::{evaluate, EvalOptions, Workspace};
use raygait::model::regions::{Limits, RegionSet, Verdict as LibVerdict};
use raygait::model::skeleton::{JointRow, SkeletonOptions};
use raygait::synth::skeleton::{generate, SynthParams};
use std::path::PathBuf;
use std::sync::Mutex;

/// A validated fin skeleton (rest pose), built once and never changed.
#[pyclass(module = "raygait", frozen)]
pub struct Skeleton {
    pub(crate) inner: raygait::Skeleton,
    /// The file it was read from, as given (or `<synthetic skeleton>`).
    pub(crate) source: PathBuf,
    /// FNV-1a 64 of the source bytes (the file, or the synthetic CSV text).
    pub(crate) checksum: u64,
    warnings: Vec<String>,
    /// The last workspace `simulate` used, lent to the next call with the
    /// same samples and options: repeated calls allocate nothing.
    spare: Mutex<Option<Workspace>>,
    /// The links (n_links, 2) as int64, made once: every simulation shares it.
    links: Py<PyArray2<i64>>,
}

impl Skeleton {
    /// The skeleton of a library value.
    fn new(
        py: Python<'_>,
        inner: raygait::Skeleton,
        source: PathBuf,
        checksum: u64,
        warnings: Vec<String>,
    ) -> PyResult<Skeleton> {
        let pairs: Vec<i64> = inner
            .links()
            .iter()
            .flat_map(|k| [k.radial as i64, k.joint as i64])
            .collect();
        let rows = pairs.len() / 2;
        let links = Array2::from_shape_vec((rows, 2), pairs)
            .map_err(|e| crate::invalid(format!("array shape: {e}")))?
            .into_pyarray(py);
        links.readwrite().make_nonwriteable();
        Ok(Skeleton {
            inner,
            source,
            checksum,
            warnings,
            spare: Mutex::default(),
            links: links.unbind(),
        })
    }
}

#[pymethods]
impl Skeleton {
    /// Reads a joint table CSV (`radial,joint,x,y,z`, mm). Small rest z is
    /// flattened (see `warnings`); |z| above `max_rest_z` mm (default 1% of
    /// the chord) is refused.
    #[staticmethod]
    #[pyo3(signature = (path, max_rest_z=None))]
    fn from_csv(py: Python<'_>, path: PathBuf, max_rest_z: Option<f64>) -> PyResult<Skeleton> {
        let checksum = fnv1a64(&lib(read(&path))?);
        let (inner, warnings) = lib(read_skeleton(
            &path,
            SkeletonOptions {
                max_rest_z,
                ..SkeletonOptions::default()
            },
        ))?;
        Skeleton::new(py, inner, path, checksum, warnings)
    }

    /// A skeleton of rest joints in memory: an (n, 5) array-like of rows
    /// radial, joint, x, y, z (mm), as `joints` gives them and a joint
    /// table holds (radial and joint whole numbers >= 0). Checked as a file
    /// is (`max_rest_z` as in `from_csv`); rows are counted from 1 in
    /// errors.
    #[staticmethod]
    #[pyo3(signature = (joints, max_rest_z=None))]
    fn from_arrays(
        py: Python<'_>,
        joints: &Bound<'_, PyAny>,
        max_rest_z: Option<f64>,
    ) -> PyResult<Skeleton> {
        let a: PyReadonlyArray2<f64> = crate::float_array(joints)?.extract()?;
        let a = a.as_array();
        if a.ncols() != 5 {
            return Err(crate::invalid(format!(
                "joints: {} columns, expected 5 (radial, joint, x, y, z)",
                a.ncols()
            )));
        }
        let index = |v: f64, what: &str, row: usize| {
            if v.fract() == 0.0 && (0.0..=u32::MAX as f64).contains(&v) {
                Ok(v as u32)
            } else {
                Err(crate::invalid(format!(
                    "joints row {row}: {what} {v} is not a whole number >= 0"
                )))
            }
        };
        let mut rows = Vec::with_capacity(a.nrows());
        for (i, r) in a.rows().into_iter().enumerate() {
            rows.push(JointRow {
                radial: index(r[0], "radial", i + 1)?,
                joint: index(r[1], "joint", i + 1)?,
                position: nalgebra::Point3::new(r[2], r[3], r[4]),
                line: i + 1,
            });
        }
        let source = PathBuf::from("<arrays>");
        let opts = SkeletonOptions {
            max_rest_z,
            ..SkeletonOptions::default()
        };
        let (inner, warnings) = lib(raygait::Skeleton::from_rows(&rows, &source, opts))?;
        let checksum = fnv1a64(skeleton_csv(&inner, &[]).as_bytes());
        Skeleton::new(py, inner, source, checksum, warnings)
    }

    /// The synthetic skeleton of `name`: `cownose` or `atlantic` (the
    /// first-wave skeletons, as `raygait skeleton synth --preset` makes
    /// them), `reconstructed_cownose` or `reconstructed_atlantic` (the
    /// shipped `data/skeletons/*.csv`).
    #[staticmethod]
    fn synth(py: Python<'_>, name: &str) -> PyResult<Skeleton> {
        let name = name.trim().to_lowercase();
        let params = SynthParams::preset(&name).ok_or_else(|| {
            crate::invalid(format!(
                "`{name}`: no synthetic skeleton of that name (use cownose or atlantic for the first-wave skeletons, reconstructed_cownose or reconstructed_atlantic for the shipped ones)"
            ))
        })?;
        let inner = lib(generate(&params))?;
        let checksum = fnv1a64(skeleton_csv(&inner, &[]).as_bytes());
        let source = PathBuf::from("<synthetic skeleton>");
        Skeleton::new(py, inner, source, checksum, Vec::new())
    }

    /// Number of radials R.
    #[getter]
    fn radials(&self) -> usize {
        self.inner.radials()
    }

    /// Segments S of the longest radial.
    #[getter]
    fn max_segments(&self) -> usize {
        self.inner.max_segments()
    }

    /// Chord length (mm).
    #[getter]
    fn chord_mm(&self) -> f64 {
        self.inner.chord()
    }

    /// Span, midline to fin tip (mm).
    #[getter]
    fn span_mm(&self) -> f64 {
        self.inner.span()
    }

    /// Number of cross-brace links.
    #[getter]
    fn n_links(&self) -> usize {
        self.inner.links().len()
    }

    /// The file it was read from, as given (`<synthetic skeleton>` for
    /// `Skeleton.synth`): what a request names as its skeleton.
    #[getter]
    fn source(&self) -> String {
        self.source.to_string_lossy().into_owned()
    }

    /// What reading the file flattened or noted.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.warnings.clone()
    }

    /// Rest joints, (n_joints, 5) float64: radial, joint, x, y, z (mm),
    /// radial-major, joint 0 first.
    #[getter]
    fn joints<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let s = &self.inner;
        let mut rows = Vec::new();
        for r in 1..=s.radials() {
            for (j, p) in s.radial_joints(r).iter().enumerate() {
                rows.extend([r as f64, j as f64, p.x, p.y, p.z]);
            }
        }
        array2(py, rows, 5)
    }

    fn __repr__(&self) -> String {
        let s = &self.inner;
        format!(
            "Skeleton(radials={}, max_segments={}, chord_mm={:.1}, span_mm={:.1})",
            s.radials(),
            s.max_segments(),
            s.chord(),
            s.span()
        )
    }
}

/// A (rows, cols) float64 C-contiguous array of `data` (row-major).
pub(crate) fn array2(
    py: Python<'_>,
    data: Vec<f64>,
    cols: usize,
) -> PyResult<Bound<'_, PyArray2<f64>>> {
    let rows = data.len().checked_div(cols).unwrap_or(0);
    let a = Array2::from_shape_vec((rows, cols), data)
        .map_err(|e| crate::invalid(format!("array shape: {e}")))?;
    Ok(a.into_pyarray(py))
}

/// The four gait inputs and the phase offset (degrees for angles, phase in
/// cycles).
#[pyclass(module = "raygait", frozen)]
#[derive(Clone)]
pub struct Gait {
    /// Amplitude of oscillation theta_max (deg).
    #[pyo3(get)]
    theta_max_deg: f64,
    /// Chord-wise wave number Nc.
    #[pyo3(get)]
    nc: f64,
    /// Span-wise wave number Ns.
    #[pyo3(get)]
    ns: f64,
    /// Asymmetric shift delta (deg).
    #[pyo3(get)]
    delta_deg: f64,
    /// Phase offset (cycles).
    #[pyo3(get)]
    phase: f64,
}

impl Gait {
    /// A gait of the five values in degrees and cycles.
    pub(crate) fn new_deg(
        theta_max_deg: f64,
        nc: f64,
        ns: f64,
        delta_deg: f64,
        phase: f64,
    ) -> Gait {
        Gait {
            theta_max_deg,
            nc,
            ns,
            delta_deg,
            phase,
        }
    }

    /// The library gait (radians inside).
    pub(crate) fn lib(&self) -> raygait::Gait {
        raygait::Gait::from_degrees(
            self.theta_max_deg,
            self.nc,
            self.ns,
            self.delta_deg,
            self.phase,
        )
    }

    /// The gait of a library value (degrees out).
    pub(crate) fn of(g: &raygait::Gait) -> Gait {
        let d = raygait::model::gait::GaitDeg::from(*g);
        Gait::new_deg(d.theta_max_deg, d.nc, d.ns, d.delta_deg, d.phase)
    }
}

#[pymethods]
impl Gait {
    /// A gait, checked here: finite, within the model's domain
    /// (`raygait::Gait::validate`); an `InvalidError` (a ValueError) if not.
    #[new]
    #[pyo3(signature = (theta_max_deg, nc, ns, delta_deg, phase=0.0))]
    fn new(theta_max_deg: f64, nc: f64, ns: f64, delta_deg: f64, phase: f64) -> PyResult<Gait> {
        let g = Gait::new_deg(theta_max_deg, nc, ns, delta_deg, phase);
        lib(g.lib().validate())?;
        Ok(g)
    }

    /// The gait as a dict (keys as the constructor's).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let g = raygait::model::gait::GaitDeg {
            theta_max_deg: self.theta_max_deg,
            nc: self.nc,
            ns: self.ns,
            delta_deg: self.delta_deg,
            phase: self.phase,
        };
        to_python(py, &g)
    }

    fn __eq__(&self, other: &Gait) -> bool {
        self.theta_max_deg == other.theta_max_deg
            && self.nc == other.nc
            && self.ns == other.ns
            && self.delta_deg == other.delta_deg
            && self.phase == other.phase
    }

    fn __repr__(&self) -> String {
        format!(
            "Gait(theta_max_deg={}, nc={}, ns={}, delta_deg={}, phase={})",
            self.theta_max_deg, self.nc, self.ns, self.delta_deg, self.phase
        )
    }
}

/// Regional failure-strain limits (a region file).
#[pyclass(module = "raygait", frozen)]
pub struct Regions {
    pub(crate) inner: RegionSet,
    /// The file it was read from, as given.
    pub(crate) source: PathBuf,
    /// FNV-1a 64 of the file's bytes.
    pub(crate) checksum: u64,
}

#[pymethods]
impl Regions {
    /// Reads a region TOML file.
    #[staticmethod]
    fn from_toml(path: PathBuf) -> PyResult<Regions> {
        let checksum = fnv1a64(&lib(read(&path))?);
        let inner = lib(RegionSet::read(&path))?;
        Ok(Regions {
            inner,
            source: path,
            checksum,
        })
    }

    /// Region names, in file order.
    #[getter]
    fn names(&self) -> Vec<String> {
        self.inner.regions.iter().map(|r| r.name.clone()).collect()
    }

    /// The file's `species` text.
    #[getter]
    fn species(&self) -> String {
        self.inner.species.clone()
    }

    fn __repr__(&self) -> String {
        format!("Regions({:?})", self.names())
    }
}

/// One gait simulated over a cycle.
#[pyclass(module = "raygait", frozen)]
pub struct Simulation {
    /// Joint positions (steps, n_joints, 3), rows as `Skeleton.joints`;
    /// None with `positions=False`.
    #[pyo3(get)]
    positions: Option<Py<PyArray3<f64>>>,
    /// Link strain (steps, n_links), fractions; None with `positions=False`.
    #[pyo3(get)]
    strain: Option<Py<PyArray2<f64>>>,
    /// Peak strain per link (n_links,), fractions.
    #[pyo3(get)]
    peak_strain: Py<PyArray1<f64>>,
    /// Links (n_links, 2), int64: radial r and joint s of link
    /// (r,s)-(r+1,s) (read-only: the skeleton's own array).
    #[pyo3(get)]
    links: Py<PyArray2<i64>>,
    /// The skeleton simulated.
    #[pyo3(get)]
    skeleton: Py<Skeleton>,
    summary: SimulateSummary,
}

#[pymethods]
impl Simulation {
    /// Largest peak-to-peak margin displacement (mm).
    #[getter]
    fn margin_amplitude_mm(&self) -> f64 {
        self.summary.margin_amplitude_mm
    }

    /// Up:down flap ratio at that radial; None when the margin never goes down.
    #[getter]
    fn up_down_ratio(&self) -> Option<f64> {
        self.summary.up_down_ratio
    }

    /// The summary, as `raygait simulate --json` prints it.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &self.summary)
    }

    fn __repr__(slf: &Bound<'_, Self>) -> PyResult<String> {
        crate::shown(slf.as_any(), "text")
    }

    /// A table of the numbers and an inline SVG, for Jupyter.
    fn _repr_html_(slf: &Bound<'_, Self>) -> PyResult<String> {
        crate::shown(slf.as_any(), "html")
    }
}

/// Evaluates `gait` on `skel` at `steps` samples per cycle (call it
/// without the GIL), in the skeleton's spare workspace when it fits.
fn run(skel: &Skeleton, gait: &raygait::Gait, steps: usize, record: bool) -> PyResult<Workspace> {
    let opts = EvalOptions {
        derivatives: false,
        record,
    };
    let spare = skel.spare.lock().ok().and_then(|mut w| w.take());
    let mut ws = match spare {
        Some(ws) if ws.samples() == steps && ws.options() == opts => ws,
        _ => lib(Workspace::uniform(&skel.inner, steps, opts))?,
    };
    lib(evaluate(&skel.inner, &mut ws, gait))?;
    Ok(ws)
}

/// Gives `ws` back to `skel` for the next call.
fn give_back(skel: &Skeleton, ws: Workspace) {
    if let Ok(mut spare) = skel.spare.lock() {
        *spare = Some(ws);
    }
}

/// Simulates one cycle of `gait` on `skel` at `steps` samples (phases
/// k/steps), as `raygait simulate` does. Returns a `Simulation`: joint
/// positions (steps, n_joints, 3) and link strain (steps, n_links) when
/// `positions` is true (None otherwise: the fast path), peak strain per
/// link, the links, the margin amplitude (mm) and the up:down ratio.
#[pyfunction]
#[pyo3(signature = (skel, gait, steps=100, positions=true))]
fn simulate(
    py: Python<'_>,
    skel: PyRef<'_, Skeleton>,
    gait: PyRef<'_, Gait>,
    steps: i64,
    positions: bool,
) -> PyResult<Simulation> {
    let steps = crate::count("steps", steps)?;
    let (sk, gait) = (&*skel, gait.lib());
    let s = &sk.inner;
    let (ws, summary) = py.detach(|| {
        let ws = run(sk, &gait, steps, positions)?;
        let summary = SimulateSummary::new(s, &ws, &gait);
        Ok::<_, PyErr>((ws, summary))
    })?;
    let links = s.links();
    let peak: Vec<f64> = (0..links.len()).map(|l| ws.peak_strain(l)).collect();
    let (pos, strain) = if positions {
        let n = ws.samples();
        let joints: usize = (1..=s.radials()).map(|r| s.segments(r) + 1).sum();
        let mut p = Vec::with_capacity(n * joints * 3);
        for k in 0..n {
            for r in 1..=s.radials() {
                for j in 0..=s.segments(r) {
                    p.extend(ws.position(k, r, j));
                }
            }
        }
        let p = Array3::from_shape_vec((n, joints, 3), p)
            .map_err(|e| crate::invalid(format!("array shape: {e}")))?;
        let e = (0..n)
            .flat_map(|k| (0..links.len()).map(move |l| (k, l)))
            .map(|(k, l)| ws.strain(k, l))
            .collect();
        (
            Some(p.into_pyarray(py).unbind()),
            Some(array2(py, e, links.len())?.unbind()),
        )
    } else {
        (None, None)
    };
    give_back(sk, ws);
    let shared_links = sk.links.clone_ref(py);
    Ok(Simulation {
        positions: pos,
        strain,
        peak_strain: peak.into_pyarray(py).unbind(),
        links: shared_links,
        skeleton: skel.into(),
        summary,
    })
}

/// A feasibility verdict of one gait under regional limits.
#[pyclass(module = "raygait", frozen)]
pub struct Verdict {
    inner: LibVerdict,
    level: f64,
}

#[pymethods]
impl Verdict {
    /// Every link's peak strain is within its limit.
    #[getter]
    fn feasible(&self) -> bool {
        self.inner.feasible
    }

    /// Area-weighted fraction of the fin above its limit.
    #[getter]
    fn exceed_area_fraction(&self) -> f64 {
        self.inner.exceed_area_fraction
    }

    /// Per region: the dicts of the CLI's `regions` list.
    #[getter]
    fn regions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &self.inner.regions)
    }

    /// The verdict keys of `raygait simulate --regions ... --json`.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &self.inner)
    }

    /// The level k the limits were taken at (mean - k SD for a normal law).
    #[getter]
    fn level(&self) -> f64 {
        self.level
    }

    fn __repr__(slf: &Bound<'_, Self>) -> PyResult<String> {
        crate::shown(slf.as_any(), "text")
    }

    /// A table of the numbers and an inline SVG, for Jupyter.
    fn _repr_html_(slf: &Bound<'_, Self>) -> PyResult<String> {
        crate::shown(slf.as_any(), "html")
    }
}

/// Judges `gait` on `skel` against `regions`: each link's limit is its
/// region's level-k limit (mean - level*SD for a normal law, the
/// Phi(-level) quantile for any); peak strains over `steps` samples.
/// Returns a `Verdict` (feasible, exceed_area_fraction, regions).
#[pyfunction]
#[pyo3(signature = (skel, gait, regions, level=0.0, steps=100))]
fn verdict(
    py: Python<'_>,
    skel: PyRef<'_, Skeleton>,
    gait: PyRef<'_, Gait>,
    regions: PyRef<'_, Regions>,
    level: f64,
    steps: i64,
) -> PyResult<Verdict> {
    let steps = crate::count("steps", steps)?;
    let (sk, set, gait) = (&*skel, &regions.inner, gait.lib());
    let s = &sk.inner;
    py.detach(|| {
        let ws = run(sk, &gait, steps, false)?;
        let limits = lib(Limits::new(s, set, level))?;
        let inner = LibVerdict::new(s, &ws, &limits);
        give_back(sk, ws);
        Ok(Verdict { inner, level })
    })
}

/// Adds this file's classes and functions to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Skeleton>()?;
    m.add_class::<Gait>()?;
    m.add_class::<Regions>()?;
    m.add_class::<Simulation>()?;
    m.add_class::<Verdict>()?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(verdict, m)?)?;
    Ok(())
}
