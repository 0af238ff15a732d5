//! The region file format: TOML, one `[[region]]` table per region with its
//! name, its polygon in the normalized (u, v) planform and its failure
//! strain statistics (the law's `distribution`, normal when absent; mean,
//! SD, n). The parser keeps each value's line and
//! hands the set to the model's one validation (`RegionSet::check`).

use crate::error::{clip, toml_error, Error, InputError, Result};
use crate::model::regions::{Distribution, Region, RegionLines, RegionSet};
use serde::Deserialize;
use std::path::Path;
use toml::Spanned;

/// The file as read, with the position of every value for error lines.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSet {
    #[serde(default)]
    species: String,
    #[serde(default)]
    region: Vec<RawRegion>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRegion {
    name: Spanned<String>,
    polygon: Spanned<Vec<Vec<f64>>>,
    #[serde(default)]
    distribution: Option<Spanned<Distribution>>,
    mean: Spanned<f64>,
    sd: Spanned<f64>,
    n: Spanned<u32>,
}

/// The 1-based line of byte offset `at` in `text`.
fn line_of(text: &str, at: usize) -> usize {
    text[..at.min(text.len())].matches('\n').count() + 1
}

impl RegionSet {
    /// Parses and validates region TOML text; `file` labels errors.
    pub fn parse(text: &str, file: &Path) -> Result<RegionSet> {
        let raw: RawSet = toml::from_str(text).map_err(|e| toml_error(text, file, &e))?;
        if raw.region.len() > crate::model::limits::MAX_REGIONS {
            let (item, max) = ("regions".into(), crate::model::limits::MAX_REGIONS);
            return Err(Error::input(file, None, InputError::TooMany { item, max }));
        }
        let at = |s: std::ops::Range<usize>| Some(line_of(text, s.start));
        let lines: Vec<RegionLines> = raw
            .region
            .iter()
            .map(|r| RegionLines {
                name: at(r.name.span()),
                polygon: at(r.polygon.span()),
                distribution: r.distribution.as_ref().and_then(|d| at(d.span())),
                mean: at(r.mean.span()),
                sd: at(r.sd.span()),
                n: at(r.n.span()),
            })
            .collect();
        for (r, l) in raw.region.iter().zip(&lines) {
            if let Some((k, v)) = r
                .polygon
                .get_ref()
                .iter()
                .enumerate()
                .find(|(_, v)| v.len() != 2)
            {
                let reason = format!(
                    "vertex {} has {} numbers: a vertex is [u, v], the planform is flat",
                    k + 1,
                    v.len()
                );
                let item = Some(format!("region `{}` polygon", clip(r.name.get_ref())));
                return Err(Error::input(
                    file,
                    l.polygon,
                    InputError::other(item, reason),
                ));
            }
        }
        let set = RegionSet {
            species: raw.species,
            regions: raw
                .region
                .into_iter()
                .map(|r| Region {
                    name: r.name.into_inner(),
                    polygon: r
                        .polygon
                        .into_inner()
                        .iter()
                        .map(|v| [v[0], v[1]])
                        .collect(),
                    distribution: r.distribution.map(Spanned::into_inner).unwrap_or_default(),
                    mean: r.mean.into_inner(),
                    sd: r.sd.into_inner(),
                    n: r.n.into_inner(),
                })
                .collect(),
            source: file.to_path_buf(),
        };
        set.check(&lines)?;
        Ok(set)
    }

    /// Reads a region file.
    pub fn read(path: &Path) -> Result<RegionSet> {
        RegionSet::parse(&crate::io::read_text(path)?, path)
    }

    /// The set as TOML text, with `comments` as leading `#` lines.
    pub(crate) fn to_toml(&self, comments: &[String]) -> Result<String> {
        let body = toml::to_string(self).map_err(|e| Error::setting("regions", e.to_string()))?;
        let mut out: String = comments.iter().map(|c| format!("# {c}\n")).collect();
        out.push_str(&body);
        Ok(out)
    }
}
