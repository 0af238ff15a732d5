//! The command-line forms of a gait space: `--fix nc=0.2,ns=0.1` and
//! `--bounds theta_max=0:5,nc=0:1.5` (comma lists, degrees for angles), as
//! the commands that are not requests yet (`envelope`, `hydro pareto`)
//! take them, read into the requests' own entries and space
//! (`raygait::request::space_spec`).

use raygait::analysis::space::SpaceSpec;
use raygait::error::Error;
use raygait::request::{Assign, Bound};

/// The entries of a comma list, each parsed by `T`'s `FromStr`.
fn entries<T: std::str::FromStr<Err = String>>(flag: &str, list: &str) -> Result<Vec<T>, Error> {
    list.split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|item| item.parse().map_err(|e| Error::setting(flag, e)))
        .collect()
}

/// The [`SpaceSpec`] of `--fix FIX --bounds BOUNDS`, with `free` inputs
/// freed beyond the defaults and delta tied to theta_max by `delta_ratio`.
pub fn space_spec(
    fix: &str,
    bounds: &str,
    free: &[String],
    delta_ratio: Option<f64>,
) -> Result<SpaceSpec, Error> {
    let fix: Vec<Assign> = entries("--fix", fix)?;
    let bounds: Vec<Bound> = entries("--bounds", bounds)?;
    raygait::request::space_spec(&fix, &bounds, free, delta_ratio)
}
