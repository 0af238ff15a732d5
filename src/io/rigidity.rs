//! The rigidity scans: a flat and a deformed joint table (the skeleton CSV
//! format), read from disk and checked by [`crate::analysis::rigidity`];
//! and the synthetic example pair written as such tables.

use crate::analysis::rigidity::{check_tables, RigidityOptions, RigidityReport};
use crate::error::Result;
use crate::io::skeleton::read_joint_table;
use crate::io::table::{Cell, Table};
use crate::model::skeleton::JOINT_HEADER;
use crate::synth::rigidity::synth_pair;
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

/// The synthetic example pair ([`synth_pair`]) as (file name, joint-table
/// text): coordinates to the micrometre.
pub fn synth_pair_csv() -> Result<Vec<(String, String)>> {
    Ok(synth_pair()?
        .into_iter()
        .map(|scan| {
            let mut table = Table::new(&scan.comments, JOINT_HEADER.split(','));
            for (r, j, q) in scan.joints {
                table.row(&[
                    r.into(),
                    j.into(),
                    Cell::Fixed(q.x, 3),
                    Cell::Fixed(q.y, 3),
                    Cell::Fixed(q.z, 3),
                ]);
            }
            (scan.name, table.finish())
        })
        .collect())
}
