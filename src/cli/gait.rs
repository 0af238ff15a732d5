//! The gait files of the commands that are not requests yet (`envelope
//! --gait`, the sensitivity commands): read by the one
//! reader, `raygait::io::gait`.

use raygait::model::gait::GaitDeg;
use std::path::Path;

/// The gait of a gait file (degrees, cycles).
pub fn read_gait(path: &Path) -> anyhow::Result<GaitDeg> {
    Ok(raygait::io::gait::read_gait(path)?.gait)
}
