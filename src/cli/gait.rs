//! The gait files of the commands that are not requests yet (`envelope
//! --gait`, the sensitivity commands): read by the one
//! reader, `raygait::io::gait`.

use raygait::model::gait::GaitDeg;
use std::path::Path;

/// The gait of a gait file (degrees, cycles).
pub fn read_gait(path: &Path) -> anyhow::Result<GaitDeg> {
    Ok(raygait::io::gait::read_gait(path)?.gait)
}

/// The four gait inputs and the phase offset, all required but the phase,
/// as `track synth` takes them.
#[derive(clap::Args)]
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
    pub fn gait(&self) -> raygait::Gait {
        raygait::Gait::from_degrees(self.theta_max, self.nc, self.ns, self.delta, self.phase)
    }
}
