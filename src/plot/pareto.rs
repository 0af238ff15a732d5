//! The Pareto front of mean thrust against Froude efficiency
//! (`raygait hydro pareto`, [`crate::analysis::maxamp::pareto_front`]).
//!
//! x: mean thrust (N); y: Froude efficiency. The front's points, joined in
//! order of thrust, each the most efficient feasible gait found at its
//! thrust floor; the species' Table 1 gait (Russo et al. 2015, Table 1) as
//! a cross, when the skeleton is that species' shipped one, labelled
//! feasible or not under the limits. The heading names the flow and says
//! what is drawn.

use crate::analysis::maxamp::ParetoFront;
use crate::plot::kit::{de, headed, legend, xy_chart, Figure, NORMAL};
use plotters::coord::Shift;
use plotters::prelude::*;

/// Figure size in pixels.
pub(crate) const SIZE: (u32, u32) = (1000, 720);

/// A gait marked on the front: its label, thrust (N) and efficiency.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Mark {
    /// Legend text.
    pub label: String,
    /// Mean thrust (N).
    pub thrust_n: f64,
    /// Froude efficiency.
    pub efficiency: f64,
}

/// The front figure.
pub(crate) struct ParetoFigure<'a> {
    /// The front.
    pub front: &'a ParetoFront,
    /// What the gaits are of (the skeleton), for the heading.
    pub subject: &'a str,
    /// The species' Table 1 gait, when marked.
    pub mark: Option<Mark>,
}

impl Figure for ParetoFigure<'_> {
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), String> {
        root.fill(&WHITE).map_err(de)?;
        let f = &self.front.flow;
        let body = headed(
            root,
            &format!(
                "Thrust against efficiency: {} at U = {} m/s, f = {} Hz",
                self.subject, f.speed, f.frequency
            ),
            "Each point: the most efficient gait found with at least that thrust, every link within its strain limit (first-order strip theory)",
        )?;
        let pts: Vec<(f64, f64)> = self
            .front
            .points
            .iter()
            .map(|p| (p.thrust_n, p.efficiency))
            .collect();
        let all: Vec<(f64, f64)> = pts
            .iter()
            .copied()
            .chain(self.mark.iter().map(|m| (m.thrust_n, m.efficiency)))
            .collect();
        // Thrust from 0; efficiency over its own range, padded, so the
        // front's slope reads.
        let span = |v: Vec<f64>, from_zero: bool| {
            let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let lo = if from_zero { lo.min(0.0) } else { lo };
            let pad = 0.08 * (hi - lo).max(1e-3);
            (if from_zero { lo } else { lo - pad }, hi + pad)
        };
        let xr = span(all.iter().map(|p| p.0).collect(), true);
        let yr = span(all.iter().map(|p| p.1).collect(), false);
        let mut chart = xy_chart(
            &body,
            "",
            (xr, yr),
            ("mean thrust (N)", "Froude efficiency"),
            NORMAL,
        )?;
        let blue = RGBColor(31, 90, 170);
        chart
            .draw_series(LineSeries::new(pts.clone(), blue.stroke_width(2)))
            .map_err(de)?;
        chart
            .draw_series(pts.iter().map(|&p| Circle::new(p, 5, blue.filled())))
            .map_err(de)?
            .label("Pareto front (feasible gaits)")
            .legend(move |(x, y)| Circle::new((x + 9, y), 5, blue.filled()));
        if let Some(m) = &self.mark {
            chart
                .draw_series(std::iter::once(Cross::new(
                    (m.thrust_n, m.efficiency),
                    9,
                    RED.stroke_width(4),
                )))
                .map_err(de)?
                .label(m.label.clone())
                .legend(|(x, y)| Cross::new((x + 9, y), 6, RED.stroke_width(3)));
        }
        legend(&mut chart, SeriesLabelPosition::UpperRight, NORMAL)?;
        Ok(())
    }
}
