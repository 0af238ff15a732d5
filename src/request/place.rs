//! Where a request's paths resolve, and where its report folder goes.

use super::{Fin, LimitsSpec};
use crate::error::{Error, InputError, Result};
use crate::io::gait::GaitFile;
use crate::model::regions::RegionSet;
use crate::model::skeleton::Skeleton;
use crate::model::track::Track;
use std::path::{Path, PathBuf};

/// Where a request runs: the working folder (the command line, Python) or
/// a problem file's folder, against which the paths it names resolve.
#[derive(Debug, Clone, Default)]
pub struct Place {
    /// The problem file, when the request came from one.
    file: Option<PathBuf>,
    /// Inputs already in memory (Python's objects), used instead of the
    /// files a request names.
    skeleton: Option<Skeleton>,
    regions: Option<RegionSet>,
    track: Option<Track>,
    gait: Option<GaitFile>,
    /// The FNV-1a 64 of the skeleton's and the region file's bytes, for
    /// the skeleton and regions in memory (an envelope records them).
    checksums: Option<[u64; 2]>,
}

impl Place {
    /// The working folder: paths are used as given.
    pub fn cwd() -> Place {
        Place::default()
    }

    /// A problem file: paths resolve against its folder, and the report
    /// folder defaults to `out/<stem>`.
    pub fn problem(file: &Path) -> Place {
        Place {
            file: Some(file.to_path_buf()),
            ..Place::default()
        }
    }

    /// This place with a skeleton in memory, used instead of the request's
    /// skeleton file.
    pub fn with_skeleton(mut self, skel: Skeleton) -> Place {
        self.skeleton = Some(skel);
        self
    }

    /// This place with a region set in memory, used instead of the
    /// request's region file.
    pub fn with_regions(mut self, set: RegionSet) -> Place {
        self.regions = Some(set);
        self
    }

    /// This place with a track in memory, used instead of the request's
    /// track file.
    pub fn with_track(mut self, track: Track) -> Place {
        self.track = Some(track);
        self
    }

    /// This place's inputs in memory, without its problem file: a request
    /// run inside another there writes no report folder of its own.
    pub(crate) fn in_memory(&self) -> Place {
        Place {
            file: None,
            ..self.clone()
        }
    }

    /// The request's skeleton: the one in memory, or its file read (with
    /// its warnings as `warning: ...` lines).
    pub fn skeleton(&self, fin: &Fin) -> Result<(Skeleton, Vec<String>)> {
        match &self.skeleton {
            Some(s) => Ok((s.clone(), Vec::new())),
            None => fin.load(self),
        }
    }

    /// Whether a skeleton is in memory (it stands in for any skeleton the
    /// request names).
    pub(crate) fn holds_skeleton(&self) -> bool {
        self.skeleton.is_some()
    }

    /// The request's region set: the one in memory, or its file read, or
    /// none when neither is given.
    pub fn regions(&self, limits: &LimitsSpec) -> Result<Option<RegionSet>> {
        match &self.regions {
            Some(r) => Ok(Some(r.clone())),
            None => limits.regions(self),
        }
    }

    /// The request's region set, which the question needs.
    pub(crate) fn required_regions(&self, limits: &LimitsSpec) -> Result<RegionSet> {
        self.regions(limits)?.ok_or_else(|| {
            Error::setting("regions", "name the region file of failure-strain limits")
        })
    }

    /// This place with a gait in memory (a fit's, with its covariance),
    /// used instead of the request's gait file.
    pub fn with_gait(mut self, gait: GaitFile) -> Place {
        self.gait = Some(gait);
        self
    }

    /// This place with the checksums of its skeleton's and region set's
    /// files (FNV-1a 64 of their bytes), for the ones in memory.
    pub fn with_checksums(mut self, skeleton: u64, regions: u64) -> Place {
        self.checksums = Some([skeleton, regions]);
        self
    }

    /// The checksums of the skeleton and regions in memory, if given.
    pub fn checksums(&self) -> Option<[u64; 2]> {
        self.checksums
    }

    /// The gait in memory, if any.
    pub fn gait(&self) -> Option<&GaitFile> {
        self.gait.as_ref()
    }

    /// The track in memory, if any.
    pub fn track(&self) -> Option<&Track> {
        self.track.as_ref()
    }

    /// The problem file, if any.
    pub fn file(&self) -> Option<&Path> {
        self.file.as_deref()
    }

    /// A path named in the request.
    pub fn resolve(&self, p: &Path) -> PathBuf {
        match self.file.as_deref().and_then(Path::parent) {
            Some(dir) if p.is_relative() => dir.join(p),
            _ => p.to_path_buf(),
        }
    }

    /// An input file named by key `item`. In a problem file a missing one
    /// is refused here, naming the problem and the key; on the command line
    /// the reader names the file itself.
    pub fn input(&self, item: &str, p: &Path) -> Result<PathBuf> {
        let full = self.resolve(p);
        match &self.file {
            Some(problem) if !full.is_file() => Err(Error::input(
                problem,
                None,
                InputError::missing_file(item, &full),
            )),
            _ => Ok(full),
        }
    }

    /// An input file or folder named by key `item`, refused as
    /// [`Place::input`] refuses a missing file.
    pub fn entry(&self, item: &str, p: &Path) -> Result<PathBuf> {
        self.named(item, p, Path::exists, "no such file or folder")
    }

    fn named(
        &self,
        item: &str,
        p: &Path,
        found: fn(&Path) -> bool,
        reason: &str,
    ) -> Result<PathBuf> {
        let full = self.resolve(p);
        match &self.file {
            Some(problem) if !found(&full) => Err(Error::input(
                problem,
                None,
                InputError::MissingFile {
                    item: item.into(),
                    target: crate::error::shown_path(&full),
                    reason: reason.into(),
                },
            )),
            _ => Ok(full),
        }
    }

    /// The report folder: `out` if given; else, for a problem file,
    /// `out/<stem>`; else none.
    /// A problem file's folder may not be its own (or one that holds it).
    pub fn output_dir(&self, out: &Option<PathBuf>) -> Result<Option<PathBuf>> {
        Ok(match (out, &self.file) {
            (Some(d), Some(f)) => {
                crate::io::outputs::check_problem_output(f, &self.resolve(d))?;
                Some(self.resolve(d))
            }
            (Some(d), None) => Some(self.resolve(d)),
            (None, Some(f)) => Some(
                PathBuf::from("out").join(
                    f.file_stem()
                        .map_or_else(|| "problem".into(), |s| s.to_string_lossy().into_owned()),
                ),
            ),
            (None, None) => None,
        })
    }
}
