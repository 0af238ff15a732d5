//! The documented maximum of every count an input can set, and the one
//! check of each (issue 12, section 3).
//!
//! A count from the command line or a file (samples per cycle, frames,
//! Sobol samples, envelope cells, threads, regions, joints, bytes of an
//! input file) is checked against its maximum before anything is sized by
//! it, and a job's memory is estimated and checked before it is allocated.
//! The maxima are listed in `docs/reference-exit-codes.md` ("Limits of the
//! inputs"); each is far above what the model needs, so an input above one
//! is a typo or an attack, not a study.

use crate::error::{Error, Result};
use std::io::Read;
use std::path::Path;

/// Samples per cycle (`--steps`, `steps =`): the peak-to-peak ripple at 100
/// is already about 0.05% per extreme.
pub const MAX_STEPS: usize = 1_000_000;
/// Frames of a synthetic track (`track synth --frames`): each frame is one
/// sample of the model, so this is [`MAX_STEPS`].
pub(crate) const MAX_FRAMES: usize = MAX_STEPS;
/// Base samples of a Sobol design and Morris trajectories (`samples =`,
/// `trajectories =`); each costs one model evaluation per factor or more.
pub const MAX_SAMPLES: usize = 1 << 20;
/// Cells of an envelope grid (the product of its axes' N).
pub(crate) const MAX_GRID_CELLS: usize = 1_000_000;
/// Span-wise strips of the hydro estimate (`hydro --strips`): each is one
/// chord-wise section; the default is 20.
pub(crate) const MAX_STRIPS: usize = 100_000;
/// Worker threads (`--threads`).
pub(crate) const MAX_THREADS: usize = 1024;
/// Regions in a region file.
pub const MAX_REGIONS: usize = 1000;
/// Joints of a skeleton, read or generated (all radials together).
pub const MAX_JOINTS: usize = 100_000;
/// Bytes of any one input file: the shipped inputs are all under 1 MB.
pub const MAX_INPUT_BYTES: u64 = 256 << 20;
/// Largest |coordinate| (mm) of a skeleton joint: 1 km, a thousand times
/// any fin; far below where squared lengths overflow (about 1e154).
pub const MAX_COORDINATE_MM: f64 = 1e6;
/// Memory one job may allocate for its arrays, before the machine's own
/// available memory (whichever is smaller).
pub const MAX_JOB_BYTES: u64 = 16 << 30;

// Issue 29 (items 3, 4, 8, 10): bootstrap replicates, polygon vertices,
// flow values, tensile gauge lengths and the track generator's values.

/// Bootstrap replicates of a fit (`fit --boot`, coverage `boot =`): the
/// documented 1,048,576 ([`MAX_SAMPLES`]). Each is a refit, so the cap
/// bounds a run, not a typical one.
pub const MAX_BOOT: usize = MAX_SAMPLES;
/// Vertices of one region polygon: a region is a patch of a planform
/// described by a few (the shipped files use 4). Refusing more keeps the
/// simple-polygon check (quadratic in the vertices) cheap.
pub const MAX_POLYGON_VERTICES: usize = 1000;
/// Vertices of all the polygons of a region file: the overlap check is
/// quadratic in the vertices of each pair of polygons whose boxes overlap,
/// so this keeps a file's validation well under a second (the worst case,
/// pie slices all sharing the centre, is timed by a test).
pub const MAX_REGION_VERTICES: usize = 2_000;
/// Swimming speed U (m/s), `[min, max]`: 1 mm/s to 100 m/s, ten times the
/// fastest fish.
pub const FLOW_SPEED_M_S: [f64; 2] = [1e-3, 100.0];
/// Fin-beat frequency f (Hz), `[min, max]`: one beat in about 17 minutes
/// to 1 kHz, beyond any insect wing.
pub const FLOW_FREQUENCY_HZ: [f64; 2] = [1e-3, 1000.0];
/// Fluid density (kg/m^3), `[min, max]`: thin air (0.01) to twice
/// mercury's.
pub const FLOW_DENSITY_KG_M3: [f64; 2] = [0.01, 30_000.0];
/// Gauge length of a tensile record (mm), `[min, max]`: the cross-bracing
/// between adjacent radials is millimetres to centimetres long (the
/// shipped records: 18 to 44 mm), so a value outside is a unit typed
/// wrong (µm or m given as mm).
pub const GAUGE_LENGTH_MM: [f64; 2] = [1.0, 500.0];
/// Period of a gait (s), `[min, max]`: given to a fit (`--period`, or the
/// bounds of a fitted one) or to a synthetic track. A millisecond beat is
/// beyond any fin and video; ten thousand seconds is no swimming.
pub const GAIT_PERIOD_S: [f64; 2] = [1e-3, 1e4];
/// Period of a synthetic track (s), `[min, max]`.
pub const TRACK_PERIOD_S: [f64; 2] = GAIT_PERIOD_S;
/// Frame rate of a DeepLabCut track (frames per second), `[min, max]`:
/// a frame a quarter hour to a million frames a second.
pub const TRACK_FPS: [f64; 2] = [1e-3, 1e6];
/// Cycles a synthetic track spans, `[min, max]`.
pub const TRACK_CYCLES: [f64; 2] = [1e-2, 1e4];
/// Noise SD of a synthetic track, as a fraction of the clean
/// peak-to-peak displacement, `[min, max]`: ten times the signal is
/// already pure noise.
pub const TRACK_NOISE: [f64; 2] = [0.0, MAX_NOISE_FRACTION];
/// Image scale of a synthetic DeepLabCut track (px per mm), `[min, max]`.
pub const TRACK_PX_PER_MM: [f64; 2] = [1e-2, 1e4];
/// |image y| of the rest plane of a synthetic DeepLabCut track (px).
pub const TRACK_MAX_ZERO_PX: f64 = 1e6;

/// Refuses float `v` of `item` (named as the user gave it, with its
/// `unit`) outside `[lo, hi]`, NaN and infinities included.
pub(crate) fn check_range(item: &str, v: f64, [lo, hi]: [f64; 2], unit: &str) -> Result<()> {
    if !(v >= lo && v <= hi) {
        return Err(Error::setting(item, range_reason(v, [lo, hi], unit)));
    }
    Ok(())
}

/// Why `v` is refused by [`check_range`] (for errors of another kind).
pub(crate) fn range_reason(v: f64, [lo, hi]: [f64; 2], unit: &str) -> String {
    let unit = if unit.is_empty() {
        String::new()
    } else {
        format!(" {unit}")
    };
    let (v, lo, hi) = (short(v), short(lo), short(hi));
    format!("{v} is outside {lo}{unit} to {hi}{unit} (see docs/reference-exit-codes.md#limits-of-the-inputs)")
}

/// `v` as a message shows it: in exponent form when it is tiny or huge
/// (`5e-324`, not 324 digits).
pub(crate) fn short(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-4..1e7).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

// End of the issue 29 block.

// Issue 29, items 5-7, 9, 12, 13 (branch `hostile`): the bounds of
// problem-file and gait-file values. Kept as one block for easy merges.

/// Fewest bootstrap replicates of a bootstrap fit (`fit --boot`, coverage
/// `boot =`): fewer cannot place the 2.5% and 97.5% percentiles.
pub(crate) const MIN_BOOT: usize = 20;
/// Largest noise SD of a coverage study's tracks (`noise = [lo, hi]`), as
/// a fraction of the clean peak-to-peak displacement: at 10 the track is
/// noise alone, and far above it the noise overflows.
pub(crate) const MAX_NOISE_FRACTION: f64 = 10.0;
/// Largest peak-to-peak amplitude (mm) of any point of a skeleton the
/// reader accepts: twice the longest chain of [`MAX_JOINTS`] segments,
/// each at most the diagonal 2*sqrt(3)*[`MAX_COORDINATE_MM`] of the
/// coordinate box (about 6.9e11 mm). A saved envelope cell above it was
/// not computed, whatever its skeleton.
pub const MAX_AMPLITUDE_MM: f64 =
    2.0 * MAX_JOINTS as f64 * 3.464_101_615_137_754_6 * MAX_COORDINATE_MM;

/// A fin smaller than this across (mm, the larger of span and chord) is
/// read with a warning: the table is likely in metres or centimetres.
/// The smallest batoid fin is centimetres across; a robot fin too.
pub const SMALL_FIN_MM: f64 = 5.0;

// End of the issue 29 (hostile) block.

/// Refuses count `n` of `item` (named as the user gave it, e.g. `--steps`)
/// above `max`.
pub(crate) fn check_count(item: &str, n: usize, max: usize) -> Result<()> {
    if n > max {
        return Err(Error::setting(
            item,
            format!("{n} is above the limit of {max} (see docs/reference-exit-codes.md#limits-of-the-counts)"),
        ));
    }
    Ok(())
}

/// Refuses job `item` whose arrays need `bytes` (an estimate; u128 so that
/// the product of huge counts cannot wrap) when that is more than
/// [`MAX_JOB_BYTES`] or than the memory the machine has available.
pub fn check_memory(item: &str, bytes: u128) -> Result<()> {
    let budget = memory_budget();
    if bytes > budget as u128 {
        return Err(Error::setting(
            item,
            format!(
                "needs about {} of memory, more than the {} this job may use: use fewer samples, cells or joints",
                human_bytes(bytes),
                human_bytes(budget as u128)
            ),
        ));
    }
    Ok(())
}

/// The smaller of [`MAX_JOB_BYTES`] and the machine's available memory,
/// read once per process, at its first check: the budget refuses counts no
/// machine could hold (a typo, an attack), so the first reading stands for
/// the process's jobs, and workspaces rebuilt or resized in a fit's inner
/// loop never reread `/proc/meminfo`.
fn memory_budget() -> u64 {
    static BUDGET: std::sync::OnceLock<u64> = std::sync::OnceLock::new();
    *BUDGET.get_or_init(|| available_memory().map_or(MAX_JOB_BYTES, |a| a.min(MAX_JOB_BYTES)))
}

/// The machine's available memory (Linux `MemAvailable`), if known.
fn available_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    kb.checked_mul(1024)
}

fn human_bytes(b: u128) -> String {
    const GB: f64 = (1u64 << 30) as f64;
    if b as f64 >= 0.1 * GB {
        format!("{:.1} GB", b as f64 / GB)
    } else {
        format!("{:.1} MB", b as f64 / (1u64 << 20) as f64)
    }
}

/// Reads file `path` whole, refusing one over [`MAX_INPUT_BYTES`] before
/// reading it (by its size) or while reading it (a FIFO or device that
/// never ends). The one bounded read under `io::read`.
pub(crate) fn read_file(path: &Path) -> Result<Vec<u8>> {
    use crate::error::InputError;
    let too_big = || {
        let max_mb = MAX_INPUT_BYTES >> 20;
        Error::input(path, None, InputError::TooLarge { max_mb })
    };
    let meta = std::fs::metadata(path).map_err(|e| Error::io(path, e))?;
    if meta.is_dir() {
        return Err(Error::input(path, None, InputError::NotAFile));
    }
    if meta.is_file() && meta.len() > MAX_INPUT_BYTES {
        return Err(too_big());
    }
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let mut bytes = Vec::with_capacity(if meta.is_file() {
        meta.len() as usize
    } else {
        0
    });
    file.take(MAX_INPUT_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| Error::io(path, e))?;
    if bytes.len() as u64 > MAX_INPUT_BYTES {
        return Err(too_big());
    }
    Ok(bytes)
}

/// Largest accepted mean failure strain of a region (1000%): an artificial
/// fin's elastomer may stretch that far before it fails; connective tissue
/// fails near 10%.
pub const MAX_MEAN_STRAIN: f64 = 10.0;
/// The coefficients of variation (SD / mean) a Weibull region may have:
/// shapes from about 0.1 to 1300, where the moment equations stay well
/// conditioned (tissue has about 0.25).
pub const WEIBULL_CV: (f64, f64) = (1e-3, 10.0);
