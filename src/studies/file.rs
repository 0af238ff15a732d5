//! The location of a problem file, against which the paths it names resolve.

use crate::error::{Error, InputError, Result};
use crate::io::skeleton::read_skeleton;
use crate::model::skeleton::{Skeleton, SkeletonOptions};
use std::path::{Path, PathBuf};

/// Where a problem file sits: paths named in it resolve against its folder.
#[derive(Debug, Clone)]
pub struct ProblemFile {
    /// The file.
    pub path: PathBuf,
}

impl ProblemFile {
    /// A path named in the problem, relative to the problem's folder.
    pub fn resolve(&self, p: &Path) -> PathBuf {
        if p.is_absolute() {
            p.to_path_buf()
        } else {
            self.path.parent().unwrap_or(Path::new(".")).join(p)
        }
    }

    /// The output folder: `output_dir` if given, else `out/<stem>`; never
    /// the problem's own folder, nor one that holds it.
    pub fn output_dir(&self, given: &Option<PathBuf>) -> Result<PathBuf> {
        Ok(match given {
            Some(d) => {
                crate::io::outputs::check_problem_output(&self.path, &self.resolve(d))?;
                self.resolve(d)
            }
            None => PathBuf::from("out").join(
                self.path
                    .file_stem()
                    .map_or_else(|| "problem".into(), |s| s.to_string_lossy().into_owned()),
            ),
        })
    }

    /// A file named in the problem under key `item`, which must exist.
    pub(crate) fn existing(&self, item: &str, p: &Path) -> Result<PathBuf> {
        let full = self.resolve(p);
        if !full.is_file() {
            return Err(Error::input(
                &self.path,
                None,
                InputError::missing_file(item, &full),
            ));
        }
        Ok(full)
    }

    /// Reads a skeleton named in the problem (`item` names the key in
    /// errors); its warnings come back as report lines, `warning: ...`, which
    /// the command line prints on stderr.
    pub fn skeleton(
        &self,
        item: &str,
        p: &Path,
        max_rest_z: Option<f64>,
    ) -> Result<(Skeleton, Vec<String>)> {
        let full = self.resolve(p);
        if !full.is_file() {
            return Err(Error::input(
                &self.path,
                None,
                InputError::missing_file(item, &full),
            ));
        }
        let opts = SkeletonOptions {
            max_rest_z,
            ..SkeletonOptions::default()
        };
        let (skel, warnings) = read_skeleton(&full, opts)?;
        let lines = warnings.iter().map(|w| format!("warning: {w}")).collect();
        Ok((skel, lines))
    }
}
