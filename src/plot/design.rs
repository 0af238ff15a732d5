//! The objective of a design over its two most influential variables
//! (`raygait design`, [`crate::analysis::design`]).
//!
//! Each inner solve of the search is a point at its two variables'
//! values, coloured by its objective (viridis, the colour bar beside);
//! candidates with no feasible gait are small grey dots; the design is a red
//! cross. With one variable the objective is the y axis.

use crate::plot::kit::{de, headed, legend, xy_chart, ColorBar, Figure, NORMAL};
use plotters::coord::Shift;
use plotters::prelude::*;

/// Figure size in pixels.
pub(crate) const SIZE: (u32, u32) = (1000, 720);

/// The figure: the solves (variable values and objective) and the design.
pub(crate) struct DesignFigure<'a> {
    /// Axis names: the variables shown (one or two) and the objective.
    pub names: (&'a str, Option<&'a str>, &'a str),
    /// Each solve: its x (and y) variable value and objective.
    pub points: &'a [(f64, f64, Option<f64>)],
    /// The design: its variable values and objective.
    pub design: (f64, f64, f64),
    /// The heading's title.
    pub title: &'a str,
}

fn range(v: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = v.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
        (a.min(x), b.max(x))
    });
    let pad = 0.05 * (hi - lo).max(1e-9 * hi.abs().max(1.0));
    (lo - pad, hi + pad)
}

impl Figure for DesignFigure<'_> {
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), String> {
        root.fill(&WHITE).map_err(de)?;
        let caption = match self.names.1 {
            Some(_) => "Each inner solve of the search, coloured by its objective at the best feasible gait; grey: no feasible gait",
            None => "Each inner solve of the search: the objective at the best feasible gait",
        };
        let body = headed(root, self.title, caption)?;
        let values: Vec<f64> = self.points.iter().filter_map(|p| p.2).collect();
        let vr = range(values.iter().copied().chain([self.design.2]));
        let design = self.design;
        let Some(yname) = self.names.1 else {
            let xr = range(self.points.iter().map(|p| p.0));
            let mut chart = xy_chart(&body, "", (xr, vr), (self.names.0, self.names.2), NORMAL)?;
            let blue = RGBColor(31, 90, 170);
            chart
                .draw_series(
                    self.points
                        .iter()
                        .filter_map(|p| p.2.map(|v| Circle::new((p.0, v), 4, blue.filled()))),
                )
                .map_err(de)?
                .label("inner solves")
                .legend(move |(x, y)| Circle::new((x + 9, y), 4, blue.filled()));
            chart
                .draw_series(std::iter::once(Cross::new(
                    (design.0, design.2),
                    9,
                    RED.stroke_width(4),
                )))
                .map_err(de)?
                .label("design")
                .legend(|(x, y)| Cross::new((x + 9, y), 6, RED.stroke_width(3)));
            return legend(&mut chart, SeriesLabelPosition::LowerRight, NORMAL);
        };
        let (w, _) = body.dim_in_pixel();
        let (left, right) = body.split_horizontally(w - 130);
        let xr = range(self.points.iter().map(|p| p.0));
        let yr = range(self.points.iter().map(|p| p.1));
        let mut chart = xy_chart(&left, "", (xr, yr), (self.names.0, yname), NORMAL)?;
        let colour = |v: f64| crate::plot::kit::viridis((v - vr.0) / (vr.1 - vr.0));
        chart
            .draw_series(self.points.iter().map(|p| match p.2 {
                Some(v) => {
                    EmptyElement::at((p.0, p.1)) + Circle::new((0, 0), 6, colour(v).filled())
                }
                None => {
                    EmptyElement::at((p.0, p.1))
                        + Circle::new((0, 0), 2, RGBColor(150, 150, 150).filled())
                }
            }))
            .map_err(de)?;
        chart
            .draw_series(std::iter::once(Cross::new(
                (design.0, design.1),
                10,
                RED.stroke_width(4),
            )))
            .map_err(de)?
            .label("design")
            .legend(|(x, y)| Cross::new((x + 9, y), 6, RED.stroke_width(3)));
        legend(&mut chart, SeriesLabelPosition::UpperRight, NORMAL)?;
        ColorBar {
            range: vr,
            label: self.names.2,
            color: &colour,
            format: &|v| crate::plot::kit::tick_label(vr, v),
            margins: (14, 58),
            pad_right: 0,
            mark: Some((design.2, RED)),
            sizes: NORMAL,
        }
        .draw(&right)
    }
}
