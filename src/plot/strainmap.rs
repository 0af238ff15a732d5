//! The planform strain map of one gait.
//!
//! It follows Russo et al. (2015, figure 10(b), (d)): the flat
//! planform seen from above, each cross-brace link drawn as the quadrilateral
//! it stands for (rest joints (r,s-1), (r,s), (r+1,s), (r+1,s-1); see
//! `skeleton.rs`) and filled by its peak strain over the cycle (eq. 7), by
//! that strain as a share of its regional limit, or by the probability that
//! it exceeds its region's failure strain T (figure 9; the region's law),
//! P(T <= peak) for the gait taken as exact. Region polygons are mapped
//! back from (u, v) to millimetres (x = u*span, y = y_min + v*chord) and
//! outlined; links over their limit get a red outline. Both axes share one
//! scale, so the planform keeps its shape: x span-wise from the body
//! midline (mm), y chord-wise (mm) with the leading edge up. A colour bar
//! beside it gives the scale: peak strain (%), strain / limit (1 = at the
//! limit, marked red) or the probability (0 to 1).

use crate::error::{Error, Result};
use crate::model::kinematics::Workspace;
use crate::model::regions::{laws, link_uv, Limits, RegionSet};
use crate::model::skeleton::Skeleton;
use crate::plot::kit::{
    de, draw_lines, fill_quads, flip, headed, link_quads, planform, radial_lines, region_outline,
    ring, save, viridis, ColorBar, Figure, PlanformLayout, FONT, HEADING_H, LARGE,
};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// What colours the links of a strain map.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum ColorBy {
    /// Peak strain over the cycle (percent).
    #[default]
    Strain,
    /// Peak strain divided by the link's regional limit (needs regions).
    Share,
    /// The probability that the link's peak strain exceeds its region's
    /// failure strain T under the region's law, the gait taken as exact:
    /// P(T <= peak), Phi((peak - mean) / SD) for a Normal (needs regions).
    #[serde(rename = "failure-probability")]
    FailureProbability,
}

impl std::str::FromStr for ColorBy {
    type Err = Error;
    fn from_str(s: &str) -> Result<ColorBy> {
        match s {
            "strain" => Ok(ColorBy::Strain),
            "share" => Ok(ColorBy::Share),
            "failure-probability" => Ok(ColorBy::FailureProbability),
            _ => Err(Error::setting(
                "color-by",
                format!("`{s}`: use `strain`, `share` or `failure-probability`"),
            )),
        }
    }
}

/// Marks links over their limit.
const OVER: RGBColor = RGBColor(230, 30, 30);
/// Region outlines and labels.
const OUTLINE: RGBColor = RGBColor(20, 20, 20);

/// Pixels of the tallest side of a map's plot area.
const MAP_PLOT_H: u32 = 720;
const BAR_W: u32 = 170;
const MARGIN: u32 = 18;
const X_LABEL_H: u32 = 62;
const Y_LABEL_W: u32 = 82;
const MIN_WIDTH: u32 = 820;
/// In share mode, the colour scale stops here; larger shares take its top colour.
const SHARE_SCALE_CAP: f64 = 2.0;

/// A region's outline in mm and where its label goes.
#[derive(Debug, Clone)]
struct RegionDrawing {
    name: String,
    outline: Vec<(f64, f64)>,
    label_at: Option<(f64, f64)>,
}

/// The planform strain map of one evaluated gait (see the module doc).
#[derive(Debug, Clone)]
pub struct StrainMap {
    title: String,
    subtitle: String,
    quads: Vec<[(f64, f64); 4]>,
    radials: Vec<Vec<(f64, f64)>>,
    /// Per link: percent strain, share or failure probability, as
    /// `color_by` says.
    values: Vec<f64>,
    over: Vec<bool>,
    regions: Vec<RegionDrawing>,
    color_by: ColorBy,
    scale: (f64, f64),
    x_range: (f64, f64),
    y_range: (f64, f64),
}

impl StrainMap {
    /// The map of the gait evaluated in `ws` on `skel`. With `regions`
    /// (the set and its limits for `skel`), regions are outlined and links
    /// over their limit marked; `ColorBy::Share` needs them. `title` is the
    /// first line; a second line states what is shown.
    pub fn new(
        skel: &Skeleton,
        ws: &Workspace,
        regions: Option<(&RegionSet, &Limits)>,
        color_by: ColorBy,
        title: &str,
    ) -> Result<StrainMap> {
        let links = skel.links();
        if let Some((_, lim)) = regions {
            if lim.link.len() != links.len() {
                return Err(Error::setting(
                    "strain map",
                    "the limits were built for another skeleton",
                ));
            }
        }
        let peak: Vec<f64> = (0..links.len()).map(|l| ws.peak_strain(l)).collect();
        let values: Vec<f64> =
            match (color_by, regions) {
                (ColorBy::Strain, _) => peak.iter().map(|e| 100.0 * e).collect(),
                (ColorBy::Share, Some((_, lim))) => {
                    peak.iter().zip(&lim.link).map(|(e, m)| e / m).collect()
                }
                (ColorBy::FailureProbability, Some((set, lim))) => {
                    let laws = laws(set);
                    peak.iter()
                        .zip(&lim.region_of)
                        .map(|(&e, &r)| laws[r].failure_probability(e))
                        .collect()
                }
                (ColorBy::Share, None) => return Err(Error::setting(
                    "color-by",
                    "`share` colours by strain / regional limit: give a region file (--regions)",
                )),
                (ColorBy::FailureProbability, None) => return Err(Error::setting(
                    "color-by",
                    "`failure-probability` needs each region's failure strain: give a region file (--regions)",
                )),
            };
        let over: Vec<bool> = match regions {
            Some((_, lim)) => peak.iter().zip(&lim.link).map(|(e, m)| e > m).collect(),
            None => vec![false; links.len()],
        };
        let quads = link_quads(skel);
        let radials = radial_lines(skel);
        let drawings = match regions {
            Some((set, lim)) => region_drawings(skel, set, lim),
            None => Vec::new(),
        };
        let finite = values.iter().copied().filter(|v| v.is_finite());
        let (lo, hi) = finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
        let scale = match color_by {
            ColorBy::Strain => {
                let lo = lo.min(0.0);
                (lo, if hi > lo { hi } else { lo + 1.0 })
            }
            ColorBy::Share => (lo.min(0.0), hi.clamp(1.0, SHARE_SCALE_CAP)),
            ColorBy::FailureProbability => (0.0, 1.0),
        };
        let (mut x_lo, mut x_hi, mut y_lo, mut y_hi) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for &(x, y) in radials.iter().flatten() {
            x_lo = x_lo.min(x);
            x_hi = x_hi.max(x);
            y_lo = y_lo.min(y);
            y_hi = y_hi.max(y);
        }
        let pad = 0.02 * (x_hi - x_lo).max(y_hi - y_lo);
        let area: f64 = links.iter().map(|l| l.area).sum();
        let over_area = links
            .iter()
            .zip(&over)
            .filter(|(_, &o)| o)
            .fold(0.0, |a, (l, _)| a + l.area);
        let what = match color_by {
            ColorBy::Strain => "peak strain over the cycle",
            ColorBy::Share => "peak strain / regional limit",
            ColorBy::FailureProbability => {
                "probability each link fails, Phi((peak strain - mean) / SD) of its region, the gait exact"
            }
        };
        let subtitle = match regions {
            Some((_, lim)) => format!(
                "{what}; red outline: over its limit at k = {} ({} links, {:.1}% of the area)",
                lim.level,
                over.iter().filter(|&&o| o).count(),
                100.0 * over_area / area
            ),
            None => format!("{what}; largest {:.2}%", 100.0 * ws.max_peak_strain()),
        };
        Ok(StrainMap {
            title: title.to_string(),
            subtitle,
            quads,
            radials,
            values,
            over,
            regions: drawings,
            color_by,
            scale,
            x_range: (x_lo.min(0.0) - pad, x_hi + pad),
            y_range: (y_lo - pad, y_hi + pad),
        })
    }

    /// The colour scale (low, high): percent strain or share of the
    /// limit, as the map's [`ColorBy`] says.
    pub fn scale(&self) -> (f64, f64) {
        self.scale
    }

    /// What colours the links.
    pub fn color_by(&self) -> ColorBy {
        self.color_by
    }

    /// The colour value of each link (order of `Skeleton::links`): percent
    /// strain, share of the limit or failure probability.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// The map with the colour scale `scale` (low < high, both finite), as
    /// when the maps of one study share one scale (its caption line then
    /// says so); refused otherwise.
    pub(crate) fn with_scale(mut self, scale: (f64, f64)) -> Result<StrainMap> {
        if !(scale.0.is_finite() && scale.1.is_finite() && scale.0 < scale.1) {
            return Err(Error::setting(
                "strain map scale",
                format!("({}, {}) is not a range", scale.0, scale.1),
            ));
        }
        self.scale = scale;
        self.subtitle.push_str("; scale shared by the study's maps");
        Ok(self)
    }

    /// The smallest scale that holds the scales of all `maps` (None when
    /// `maps` is empty).
    pub(crate) fn shared_scale<'m>(
        maps: impl IntoIterator<Item = &'m StrainMap>,
    ) -> Option<(f64, f64)> {
        maps.into_iter()
            .map(StrainMap::scale)
            .reduce(|a, b| (a.0.min(b.0), a.1.max(b.1)))
    }

    /// Pixel size (width, height) that draws both axes at one scale.
    pub fn size(&self) -> (u32, u32) {
        let (w, h) = (
            self.x_range.1 - self.x_range.0,
            self.y_range.1 - self.y_range.0,
        );
        let plot_w = (MAP_PLOT_H as f64 * w / h).round() as u32;
        let map_w = plot_w + Y_LABEL_W + 2 * MARGIN;
        (
            (map_w + BAR_W).max(MIN_WIDTH),
            MAP_PLOT_H + X_LABEL_H + 2 * MARGIN + HEADING_H,
        )
    }

    /// Writes `<base>.svg` and `<base>.png`.
    pub fn save(&self, base: &Path) -> Result<[PathBuf; 2]> {
        save(self, base, self.size())
    }

    fn unit(&self) -> &'static str {
        match self.color_by {
            ColorBy::Strain => "peak strain (%)",
            ColorBy::Share => "peak strain / limit (1 = at the limit)",
            ColorBy::FailureProbability => "P(link fails), 0 to 1",
        }
    }

    fn color_of(&self, v: f64) -> RGBColor {
        let (lo, hi) = self.scale;
        viridis((v - lo) / (hi - lo))
    }
}

fn region_drawings(skel: &Skeleton, set: &RegionSet, lim: &Limits) -> Vec<RegionDrawing> {
    let uv = link_uv(skel);
    let to_mm = |[u, v]: [f64; 2]| (u * skel.span(), skel.y_min() + v * skel.chord());
    set.regions
        .iter()
        .enumerate()
        .map(|(i, r)| {
            // The label sits at the area-weighted centre of the region's own
            // links, which is on the fin even where the polygon reaches past it.
            let (mut a, mut cu, mut cv) = (0.0, 0.0, 0.0);
            for (l, link) in skel.links().iter().enumerate() {
                if lim.region_of[l] == i {
                    a += link.area;
                    cu += link.area * uv[l][0];
                    cv += link.area * uv[l][1];
                }
            }
            RegionDrawing {
                name: r.name.clone(),
                outline: region_outline(skel, &r.polygon),
                label_at: (a > 0.0).then(|| to_mm([cu / a, cv / a])),
            }
        })
        .collect()
}

impl Figure for StrainMap {
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), String> {
        root.fill(&WHITE).map_err(de)?;
        let (width, _) = root.dim_in_pixel();
        let body = headed(root, &self.title, &self.subtitle)?;
        let (w, h) = (
            self.x_range.1 - self.x_range.0,
            self.y_range.1 - self.y_range.0,
        );
        let plot_w = (MAP_PLOT_H as f64 * w / h).round() as u32;
        // A narrow planform leaves spare width: centre map and bar together.
        let spare = (width - BAR_W).saturating_sub(plot_w + Y_LABEL_W + 2 * MARGIN);
        let (map_area, bar_area) = body.split_horizontally(width - BAR_W - spare / 2);
        let layout = PlanformLayout {
            margin: MARGIN,
            extra_left: spare - spare / 2,
            label_areas: (X_LABEL_H, Y_LABEL_W),
            sizes: LARGE,
        };
        let mut chart = planform(&map_area, (self.x_range, self.y_range), None, layout)?;
        let colors = self.values.iter().map(|&v| self.color_of(v));
        fill_quads(&mut chart, &self.quads, colors)?;
        draw_lines(&mut chart, &self.radials, BLACK.mix(0.35).stroke_width(1))?;
        let over: Vec<Vec<(f64, f64)>> = self
            .quads
            .iter()
            .zip(&self.over)
            .filter(|(_, &o)| o)
            .map(|(q, _)| ring(q))
            .collect();
        draw_lines(&mut chart, &over, OVER.stroke_width(2))?;
        draw_lines(
            &mut chart,
            self.regions.iter().map(|r| &r.outline),
            OUTLINE.stroke_width(2),
        )?;
        let label = (FONT, LARGE.axis)
            .into_font()
            .color(&OUTLINE)
            .pos(Pos::new(HPos::Center, VPos::Center));
        for r in &self.regions {
            if let Some(p) = r.label_at {
                let half_w = 6 + 5 * r.name.chars().count() as i32;
                let tag = EmptyElement::at(flip(&p))
                    + Rectangle::new([(-half_w, -11), (half_w, 11)], WHITE.mix(0.85).filled())
                    + Text::new(r.name.clone(), (0, 0), label.clone());
                chart.draw_series(std::iter::once(tag)).map_err(de)?;
            }
        }
        let (lo, hi) = self.scale;
        let format = |v: f64| match self.color_by {
            ColorBy::Strain if hi - lo >= 20.0 => format!("{v:.0}"),
            ColorBy::Strain => format!("{v:.1}"),
            ColorBy::Share if v >= SHARE_SCALE_CAP - 1e-9 && hi >= SHARE_SCALE_CAP => {
                format!(">={v:.1}")
            }
            ColorBy::Share | ColorBy::FailureProbability => format!("{v:.2}"),
        };
        ColorBar {
            range: self.scale,
            label: self.unit(),
            color: &|v| self.color_of(v),
            format: &format,
            margins: (MARGIN, MARGIN + X_LABEL_H),
            pad_right: spare / 2,
            mark: (self.color_by == ColorBy::Share).then_some((1.0, OVER)),
            sizes: LARGE,
        }
        .draw(&bar_area)
    }
}
