//! The fit figure: model against tracked data at each chord station over
//! one gait cycle, after Russo et al. (2015) figures 4b and 5b (vertical
//! displacement normalized by chord against percent of the gait cycle).
//! One panel per station on a shared vertical scale, data as points, the
//! returned fit as a line in a shaded band, the 95% range of the model
//! over the gait's uncertainty (the fit's covariance or its bootstrap
//! refits, [`FitCurves::band`]), and, when limits changed it, the
//! unconstrained fit dashed.

use crate::analysis::fit::FitCurves;
use crate::plot::kit::{de, headed, legend, Figure, FONT, NORMAL};
use plotters::coord::Shift;
use plotters::prelude::*;

/// The figure of one fit.
pub struct FitFigure<'a> {
    /// What to draw.
    pub curves: &'a FitCurves,
    /// Title line.
    pub title: String,
}

const DATA: RGBColor = RGBColor(70, 110, 200);
const MODEL: RGBColor = RGBColor(200, 40, 30);
const FREE: RGBColor = RGBColor(90, 90, 90);

impl Figure for FitFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let c = self.curves;
        root.fill(&WHITE).map_err(de)?;
        let n = c.stations.len();
        let caption = format!(
            "margin z / chord over one gait cycle at {n} chord station{}: tracked points, the returned fit as a line{}{}",
            if n == 1 { "" } else { "s" },
            if c.band.is_some() {
                format!(
                    " in its 95% band over the gait's uncertainty ({}, period held)",
                    c.band_source
                )
            } else {
                String::new()
            },
            if c.unconstrained.is_some() {
                ", the fit without limits dashed"
            } else {
                ""
            }
        );
        let body = headed(root, &self.title, &caption)?;
        let cols = n.clamp(1, 3);
        let rows = n.div_ceil(cols);
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        let mut see = |v: f64| {
            lo = lo.min(v);
            hi = hi.max(v);
        };
        c.data.iter().flatten().for_each(|&(_, z)| see(z));
        c.model.iter().flatten().for_each(|&z| see(z));
        if let Some(u) = &c.unconstrained {
            u.iter().flatten().for_each(|&z| see(z));
        }
        if let Some(b) = &c.band {
            b.iter().flatten().for_each(|&(l, h)| {
                see(l);
                see(h);
            });
        }
        let pad = 0.06 * (hi - lo).max(1e-6);
        let (lo, hi) = (lo - pad, hi + pad);
        let panels = body.split_evenly((rows, cols));
        for (i, area) in panels.iter().enumerate().take(n) {
            let mut chart = ChartBuilder::on(area)
                .caption(
                    format!("station {:.3} of the chord", c.stations[i]),
                    (FONT, 16),
                )
                .margin(10)
                .x_label_area_size(38)
                .y_label_area_size(62)
                .build_cartesian_2d(0.0..100.0, lo..hi)
                .map_err(de)?;
            chart
                .configure_mesh()
                .x_desc("gait cycle (%)")
                .y_desc("z / chord")
                .x_labels(6)
                .y_labels(6)
                .x_label_formatter(&|v| format!("{v:.0}"))
                .y_label_formatter(&|v| format!("{v:.2}"))
                .label_style((FONT, NORMAL.tick))
                .axis_desc_style((FONT, NORMAL.axis))
                .light_line_style(WHITE)
                .bold_line_style(BLACK.mix(0.08))
                .draw()
                .map_err(de)?;
            if let Some(b) = &c.band {
                let upper = c
                    .cycle
                    .iter()
                    .zip(&b[i])
                    .map(|(&t, &(_, h))| (100.0 * t, h));
                let lower = c.cycle.iter().zip(&b[i]).rev();
                let outline: Vec<(f64, f64)> = upper
                    .chain(lower.map(|(&t, &(l, _))| (100.0 * t, l)))
                    .collect();
                chart
                    .draw_series(std::iter::once(Polygon::new(outline, MODEL.mix(0.3))))
                    .map_err(de)?
                    .label("95% band")
                    .legend(|(x, y)| {
                        Rectangle::new([(x, y - 5), (x + 20, y + 5)], MODEL.mix(0.3).filled())
                    });
            }
            chart
                .draw_series(
                    c.data[i]
                        .iter()
                        .map(|&(u, z)| Circle::new((100.0 * u, z), 3, DATA.mix(0.75).filled())),
                )
                .map_err(de)?
                .label("tracked")
                .legend(|(x, y)| Circle::new((x + 10, y), 3, DATA.filled()));
            if let Some(u) = &c.unconstrained {
                chart
                    .draw_series(DashedLineSeries::new(
                        c.cycle.iter().zip(&u[i]).map(|(&t, &z)| (100.0 * t, z)),
                        8,
                        5,
                        FREE.stroke_width(2),
                    ))
                    .map_err(de)?
                    .label("best fit, no limits")
                    .legend(|(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], FREE.stroke_width(2))
                    });
            }
            let name = if c.limited {
                "fit within limits"
            } else {
                "model fit"
            };
            chart
                .draw_series(LineSeries::new(
                    c.cycle
                        .iter()
                        .zip(&c.model[i])
                        .map(|(&t, &z)| (100.0 * t, z)),
                    MODEL.stroke_width(2),
                ))
                .map_err(de)?
                .label(name)
                .legend(|(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], MODEL.stroke_width(2))
                });
            if i == 0 {
                legend(&mut chart, SeriesLabelPosition::UpperRight, NORMAL)?;
            }
        }
        Ok(())
    }
}
