//! The rigidity scans: a flat and a deformed joint table (the skeleton CSV
//! format), read from disk and checked by [`crate::analysis::rigidity`].

use crate::analysis::rigidity::{check_tables, RigidityOptions, RigidityReport};
use crate::error::Result;
use crate::io::skeleton::read_joint_table;
use std::path::Path;

/// Reads the flat and deformed joint tables and checks the radial
/// `radial`, or every radial in both files
/// ([`check_tables`]).
///
/// ```
/// use raygait::analysis::rigidity::RigidityOptions;
/// use raygait::io::rigidity::check_files;
/// let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
/// let report = check_files(
///     &root.join("data/rigidity/cownose_flat.csv"),
///     &root.join("data/rigidity/cownose_deformed.csv"),
///     None,
///     &RigidityOptions::default(),
/// )?;
/// assert!(report.radials.iter().all(|r| r.rigid));
/// # Ok::<(), raygait::Error>(())
/// ```
pub fn check_files(
    flat: &Path,
    deformed: &Path,
    radial: Option<u32>,
    opts: &RigidityOptions,
) -> Result<RigidityReport> {
    let rows = [read_joint_table(flat)?, read_joint_table(deformed)?];
    check_tables([&rows[0], &rows[1]], [flat, deformed], radial, opts)
}
