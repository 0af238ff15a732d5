//! Figures of the tensile analysis: the load-strain curves (load in N
//! against strain in %, one panel per test region) with their failure points, and the regional failure
//! strains (%, one bar per test region) with SD error bars in the manner of
//! Russo et al. (2015), figure 9.

use crate::analysis::tensile::{Failure, Sample, SpeciesReport};
use crate::plot::kit::{de, headed, viridis, xy_chart, Figure, FONT, HEADING_H, NORMAL};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

struct Curve {
    points: Vec<(f64, f64)>,
    failure: (f64, f64),
    region: usize,
}

/// Load (N) against strain (%) of every sample of one species, as small
/// multiples: one panel per test region, all on the same axes, each sample
/// of a region in its own viridis shade and its failure point (40% of the
/// peak load) marked with a cross.
pub struct Curves {
    title: String,
    regions: Vec<String>,
    curves: Vec<Curve>,
    x_max: f64,
    y: (f64, f64),
}

/// Pixels of one panel (width, height).
const PANEL: (u32, u32) = (300, 330);

impl Curves {
    /// The curves of `species`' samples among `samples` (`failures` aligned
    /// with `samples`).
    pub fn new(species: &SpeciesReport, samples: &[Sample], failures: &[Failure]) -> Curves {
        let regions: Vec<String> = species.regions.iter().map(|r| r.name.clone()).collect();
        let mut curves = Vec::new();
        let (mut x_max, mut y_lo, mut y_hi) = (0.0f64, 0.0f64, 0.0f64);
        for (s, f) in samples.iter().zip(failures) {
            if s.species != species.species {
                continue;
            }
            let Some(region) = regions.iter().position(|r| *r == s.site) else {
                continue;
            };
            let strain = s.strain();
            let points: Vec<(f64, f64)> = strain
                .iter()
                .zip(&s.load_n)
                .map(|(&e, &p)| (100.0 * e, p))
                .collect();
            for &(x, y) in &points {
                x_max = x_max.max(x);
                y_lo = y_lo.min(y);
                y_hi = y_hi.max(y);
            }
            curves.push(Curve {
                points,
                failure: (100.0 * f.failure_strain, f.threshold_n),
                region,
            });
        }
        curves.sort_by_key(|c| c.region);
        let pad = 0.05 * (y_hi - y_lo).max(1e-9);
        Curves {
            title: format!("{}: load-strain curves by test region", species.species),
            regions,
            curves,
            x_max: 1.03 * x_max.max(1e-9),
            y: (y_lo - pad, y_hi + 2.0 * pad),
        }
    }

    /// The panel captions, one per test region in the species' order.
    pub fn panels(&self) -> Vec<String> {
        self.regions
            .iter()
            .enumerate()
            .map(|(i, r)| {
                let n = self.curves.iter().filter(|c| c.region == i).count();
                format!("region {r} (n = {n})")
            })
            .collect()
    }

    /// Panel grid (rows, columns): one row up to 3 regions, two rows up to
    /// 10, else rows of 5.
    fn grid(&self) -> (usize, usize) {
        let n = self.regions.len().max(1);
        let rows = match n {
            1..=3 => 1,
            4..=10 => 2,
            _ => n.div_ceil(5),
        };
        (rows, n.div_ceil(rows))
    }

    /// Pixel size (width, height) that gives each panel legible room.
    pub fn size(&self) -> (u32, u32) {
        let (rows, cols) = self.grid();
        // At least wide enough for the heading's lines.
        (
            (PANEL.0 * cols as u32).max(900),
            PANEL.1 * rows as u32 + HEADING_H,
        )
    }
}

impl Figure for Curves {
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), String> {
        root.fill(&WHITE).map_err(de)?;
        let body = headed(
            root,
            &self.title,
            "one panel per region, one shade per sample; ×: failure (load down to 40% of peak)",
        )?;
        let (rows, cols) = self.grid();
        let areas = body.split_evenly((rows, cols));
        for ((i, caption), area) in self.panels().into_iter().enumerate().zip(&areas) {
            let mut chart = xy_chart(
                area,
                &caption,
                ((0f64, self.x_max), (self.y.0, self.y.1)),
                ("strain (%)", "load (N)"),
                NORMAL,
            )?;
            let mine: Vec<&Curve> = self.curves.iter().filter(|c| c.region == i).collect();
            let shade = |k: usize| viridis(0.85 * k as f64 / (mine.len().max(2) - 1) as f64);
            for (k, c) in mine.iter().enumerate() {
                chart
                    .draw_series(LineSeries::new(
                        c.points.iter().copied(),
                        shade(k).stroke_width(2),
                    ))
                    .map_err(de)?;
            }
            chart
                .draw_series(
                    mine.iter()
                        .map(|c| Cross::new(c.failure, 5, RGBColor(220, 0, 0).stroke_width(2))),
                )
                .map_err(de)?;
        }
        Ok(())
    }
}

/// Mean failure strain (%) of each region of one species with SD error bars
/// and the sample count above each bar.
pub(crate) struct Bars {
    title: String,
    bars: Vec<(String, f64, f64, usize)>,
    y_max: f64,
}

impl Bars {
    /// The bars of one species' report.
    pub fn new(species: &SpeciesReport) -> Bars {
        let bars: Vec<(String, f64, f64, usize)> = species
            .regions
            .iter()
            .map(|r| (r.name.clone(), 100.0 * r.mean, 100.0 * r.sd, r.n))
            .collect();
        let top = bars.iter().map(|b| b.1 + b.2).fold(0.0f64, f64::max);
        Bars {
            title: format!(
                "{}: failure strain by region (mean, SD), all samples {:.2}% (SD {:.2}%)",
                species.species,
                100.0 * species.mean,
                100.0 * species.sd
            ),
            bars,
            y_max: 1.18 * top.max(1e-9),
        }
    }
}

impl Figure for Bars {
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), String> {
        root.fill(&WHITE).map_err(de)?;
        let k = self.bars.len().max(1) as i32;
        let caption =
            "bar: mean failure strain of the region's samples; whisker: ± 1 SD; n above each bar";
        let body = headed(root, &self.title, caption)?;
        let mut chart = ChartBuilder::on(&body)
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(60)
            .build_cartesian_2d((0..k - 1).into_segmented(), 0f64..self.y_max)
            .map_err(de)?;
        let names = |v: &SegmentValue<i32>| match v {
            SegmentValue::CenterOf(i) => usize::try_from(*i)
                .ok()
                .and_then(|i| self.bars.get(i))
                .map_or_else(String::new, |b| b.0.clone()),
            _ => String::new(),
        };
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(self.bars.len().max(1))
            .x_label_formatter(&names)
            .x_desc("region")
            .y_desc("failure strain (%)")
            .label_style((FONT, NORMAL.tick))
            .axis_desc_style((FONT, NORMAL.axis))
            .draw()
            .map_err(de)?;
        let fill = RGBColor(120, 150, 200).filled();
        chart
            .draw_series(self.bars.iter().zip(0..).map(|(b, i)| {
                let mut bar = Rectangle::new(
                    [
                        (SegmentValue::Exact(i), 0.0),
                        (SegmentValue::Exact(i + 1), b.1),
                    ],
                    fill,
                );
                bar.set_margin(0, 0, 10, 10);
                bar
            }))
            .map_err(de)?;
        let line = BLACK.stroke_width(2);
        let style =
            TextStyle::from((FONT, 13).into_font()).pos(Pos::new(HPos::Center, VPos::Bottom));
        for (b, i) in self.bars.iter().zip(0..) {
            let x = || SegmentValue::CenterOf(i);
            let (lo, hi) = ((b.1 - b.2).max(0.0), b.1 + b.2);
            chart
                .draw_series([PathElement::new(vec![(x(), lo), (x(), hi)], line)])
                .map_err(de)?;
            for y in [lo, hi] {
                chart
                    .draw_series([
                        EmptyElement::at((x(), y)) + PathElement::new(vec![(-8, 0), (8, 0)], line)
                    ])
                    .map_err(de)?;
            }
            chart
                .draw_series([EmptyElement::at((x(), hi))
                    + Text::new(format!("n = {}", b.3), (0, -4), style.clone())])
                .map_err(de)?;
        }
        Ok(())
    }
}
