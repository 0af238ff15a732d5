//! The gait a command runs, from the gait flags or from `--gait FILE`: a
//! `raygait fit --json` output, or any JSON or TOML with the gait keys. One
//! implementation for simulate, maxamp, envelope, hydro and sensitivity.

use anyhow::Context;
use clap::Args;
use raygait::model::gait::{Gait, GaitDeg};
use std::path::{Path, PathBuf};

/// The four gait inputs and the phase offset, in the units of the command line.
#[derive(Args)]
pub struct GaitArgs {
    /// Amplitude of oscillation theta_max (degrees).
    #[arg(long, allow_hyphen_values = true)]
    pub theta_max: f64,
    /// Chord-wise travelling wave number Nc.
    #[arg(long, allow_hyphen_values = true)]
    pub nc: f64,
    /// Span-wise travelling wave number Ns.
    #[arg(long, allow_hyphen_values = true)]
    pub ns: f64,
    /// Asymmetric shift delta (degrees).
    #[arg(long, allow_hyphen_values = true)]
    pub delta: f64,
    /// Phase offset (cycles; for a track, at t = 0).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub phase: f64,
}

impl GaitArgs {
    /// The gait, in radians inside.
    pub fn gait(&self) -> Gait {
        Gait::from_degrees(self.theta_max, self.nc, self.ns, self.delta, self.phase)
    }
}

/// The gait of a command: `--gait FILE` or the gait flags.
#[derive(Args)]
pub struct GaitInput {
    /// Gait file: a `raygait fit --json` output, or JSON/TOML with
    /// `theta_max_deg`, `nc`, `ns`, `delta_deg` and optionally `phase`
    /// (`theta_max` and `delta` are equal aliases), at the top level or
    /// under `fit` or `gait`. Instead of the gait flags.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["theta_max", "nc", "ns", "delta", "phase"])]
    pub gait: Option<PathBuf>,
    #[command(flatten)]
    pub flags: Option<GaitArgs>,
}

impl GaitInput {
    /// The gait, in degrees as given.
    pub fn gait_deg(&self) -> anyhow::Result<GaitDeg> {
        match (&self.gait, &self.flags) {
            (Some(path), _) => read_gait(path),
            (None, Some(f)) => Ok(GaitDeg {
                theta_max_deg: f.theta_max,
                nc: f.nc,
                ns: f.ns,
                delta_deg: f.delta,
                phase: f.phase,
            }),
            (None, None) => anyhow::bail!(
                "give the gait: --gait FILE, or --theta-max, --nc, --ns and --delta (degrees)"
            ),
        }
    }
}

/// delta / theta_max of a gait: its up:down flap ratio, as `--delta-ratio`
/// takes it.
pub fn delta_ratio(g: &GaitDeg) -> anyhow::Result<f64> {
    if g.theta_max_deg > 0.0 {
        Ok(g.delta_deg / g.theta_max_deg)
    } else if g.delta_deg == 0.0 {
        Ok(0.0)
    } else {
        anyhow::bail!(
            "the gait has theta_max 0 and delta {} deg: its up:down ratio is undefined",
            g.delta_deg
        )
    }
}

/// The value of the first of `names` in `obj`.
fn key(
    path: &Path,
    obj: &serde_json::Value,
    names: &[&str],
    default: Option<f64>,
) -> anyhow::Result<f64> {
    match (names.iter().find_map(|n| obj.get(*n)), default) {
        (Some(v), _) => v.as_f64().with_context(|| {
            format!(
                "{}: gait key `{}` is `{v}`, not a number",
                path.display(),
                names[0]
            )
        }),
        (None, Some(d)) => Ok(d),
        (None, None) => anyhow::bail!("{}: gait key `{}` is missing", path.display(), names[0]),
    }
}

/// The gait keys of a file's object: at the top level (where `raygait fit
/// --json` prints them), or under `fit` or `gait`.
pub fn read_gait(path: &Path) -> anyhow::Result<GaitDeg> {
    let text = raygait::io::read_text(path)
        .with_context(|| format!("{}: cannot read the gait file", path.display()))?;
    let doc: serde_json::Value = if text.trim_start().starts_with('{') {
        serde_json::from_str(&text)
            .with_context(|| format!("{}: not valid JSON", path.display()))?
    } else {
        toml::from_str(&text).with_context(|| format!("{}: not valid TOML", path.display()))?
    };
    const THETA: [&str; 2] = ["theta_max_deg", "theta_max"];
    const DELTA: [&str; 2] = ["delta_deg", "delta"];
    let obj = [&doc, &doc["fit"], &doc["gait"]]
        .into_iter()
        .find(|v| THETA.iter().any(|n| v.get(*n).is_some()))
        .with_context(|| {
            format!(
                "{}: no `theta_max_deg` at the top level or under `fit` or `gait`",
                path.display()
            )
        })?;
    Ok(GaitDeg {
        theta_max_deg: key(path, obj, &THETA, None)?,
        nc: key(path, obj, &["nc"], None)?,
        ns: key(path, obj, &["ns"], None)?,
        delta_deg: key(path, obj, &DELTA, None)?,
        phase: key(path, obj, &["phase"], Some(0.0))?,
    })
}

/// The covariance of a gait file's inputs (`gait_covariance`, as
/// `raygait fit --json` writes it, in degrees and cycles), in radians
/// inside; `None` when the file has none (the gait is then exact).
pub fn read_gait_covariance(path: &Path) -> anyhow::Result<Option<Vec<Vec<f64>>>> {
    let text = raygait::io::read_text(path)
        .with_context(|| format!("{}: cannot read the gait file", path.display()))?;
    if !text.trim_start().starts_with('{') {
        return Ok(None);
    }
    let doc: serde_json::Value = serde_json::from_str(&text)
        .with_context(|| format!("{}: not valid JSON", path.display()))?;
    let Some(m) = doc.get("gait_covariance").filter(|v| !v.is_null()) else {
        return Ok(None);
    };
    let cov: raygait::analysis::fit::GaitCovariance = serde_json::from_value(m.clone())
        .with_context(|| {
            format!(
                "{}: `gait_covariance` must be {{\"names\": [5 names], \"matrix\": [5 rows of 5 numbers]}}",
                path.display()
            )
        })?;
    if cov.matrix.len() != 5 || cov.matrix.iter().any(|row| row.len() != 5) {
        anyhow::bail!(
            "{}: `gait_covariance.matrix` must be 5 x 5 (theta_max_deg, nc, ns, delta_deg, phase)",
            path.display()
        );
    }
    Ok(Some(cov.internal()))
}
