//! The gait files of the commands that are not requests yet (`maxamp
//! --gait`, `envelope --gait`, the sensitivity commands): read by the one
//! reader, `raygait::io::gait`.

use raygait::model::gait::GaitDeg;
use std::path::Path;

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

/// The gait of a gait file (degrees, cycles).
pub fn read_gait(path: &Path) -> anyhow::Result<GaitDeg> {
    Ok(raygait::io::gait::read_gait(path)?.gait)
}

/// The covariance a gait file carries (radians inside), `None` when it
/// has none (the gait is then exact).
pub fn read_gait_covariance(path: &Path) -> anyhow::Result<Option<Vec<Vec<f64>>>> {
    Ok(raygait::io::gait::read_gait(path)?.covariance)
}
