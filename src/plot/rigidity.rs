//! The rigidity figure, after Russo et al. (2015) figure 8(d): one checked
//! radial seen from the side, height above its root joint (mm) against
//! horizontal distance from the root (mm), for the flat scan, the deformed
//! scan (CT) and the fitted rigid-segment, hinge-joint model, each joint a
//! dot. The fit hides the CT it matches, so a second panel below plots the
//! residual: the distance (mm) from each fitted joint to its CT joint,
//! against the CT joint's horizontal distance from the root (mm).

use crate::analysis::rigidity::RadialReport;
use crate::plot::kit::{de, headed, legend, xy_chart, Figure, NORMAL};
use nalgebra::Point3;
use plotters::coord::Shift;
use plotters::prelude::*;

/// Side view of one checked radial, as in Russo et al. (2015), figure 8(d):
/// height against horizontal distance from the root for the flat scan, the
/// deformed scan and the fitted rigid-segment model.
pub(crate) struct RadialFigure {
    title: String,
    flat: Vec<(f64, f64)>,
    ct: Vec<(f64, f64)>,
    model: Vec<(f64, f64)>,
    /// (horizontal distance of the CT joint from the root, |model - CT|), mm.
    residual: Vec<(f64, f64)>,
}

impl RadialFigure {
    /// The figure of `report`, with the flat scan's joints `flat` (mm).
    pub fn new(report: &RadialReport, flat: &[Point3<f64>]) -> RadialFigure {
        let side = |pts: &mut dyn Iterator<Item = [f64; 3]>| -> Vec<(f64, f64)> {
            let pts: Vec<[f64; 3]> = pts.collect();
            let o = pts.first().copied().unwrap_or([0.0; 3]);
            pts.iter()
                .map(|p| ((p[0] - o[0]).hypot(p[1] - o[1]), p[2] - o[2]))
                .collect()
        };
        let ct = side(&mut report.joints.iter().map(|j| j.ct_mm));
        let residual = ct
            .iter()
            .zip(&report.joints)
            .map(|(&(x, _), j)| {
                let d: f64 = (0..3).map(|k| (j.model_mm[k] - j.ct_mm[k]).powi(2)).sum();
                (x, d.sqrt())
            })
            .collect();
        RadialFigure {
            title: format!(
                "radial {}: model vs CT {:.2}% of the radial length",
                report.radial, report.difference_percent
            ),
            flat: side(&mut flat.iter().map(|p| [p.x, p.y, p.z])),
            ct,
            model: side(&mut report.joints.iter().map(|j| j.model_mm)),
            residual,
        }
    }
}

impl Figure for RadialFigure {
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), String> {
        root.fill(&WHITE).map_err(de)?;
        let body = headed(
            root,
            &self.title,
            "the radial from the side (top); distance of each fitted joint from its CT joint (bottom)",
        )?;
        let (upper, lower) = body.split_vertically(body.dim_in_pixel().1 * 64 / 100);
        let all = self.flat.iter().chain(&self.ct).chain(&self.model);
        let (mut x_hi, mut z_lo, mut z_hi) = (1e-9f64, 0.0f64, 1e-9f64);
        for &(x, z) in all {
            x_hi = x_hi.max(x);
            z_lo = z_lo.min(z);
            z_hi = z_hi.max(z);
        }
        let pad = 0.05 * x_hi.max(z_hi - z_lo);
        let mut chart = xy_chart(
            &upper,
            "side view: flat scan, CT and fitted model",
            ((-pad, x_hi + pad), (z_lo - pad, z_hi + pad)),
            (
                "horizontal distance from the root (mm)",
                "height above the root (mm)",
            ),
            NORMAL,
        )?;
        // Line width and dot radius (pixels): the CT underneath, the fit on top.
        let series = [
            (&self.flat, RGBColor(40, 90, 200), "flat scan", 2, 3),
            (&self.ct, RGBColor(128, 0, 32), "deformed scan (CT)", 5, 5),
            (&self.model, BLACK, "rigid segments + hinges (fit)", 1, 2),
        ];
        for (pts, color, label, width, dot) in series {
            chart
                .draw_series(LineSeries::new(
                    pts.iter().copied(),
                    color.stroke_width(width),
                ))
                .map_err(de)?
                .label(label)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                });
            chart
                .draw_series(pts.iter().map(|&p| Circle::new(p, dot, color.filled())))
                .map_err(de)?;
        }
        legend(&mut chart, SeriesLabelPosition::UpperLeft, NORMAL)?;
        let r_hi = self.residual.iter().map(|p| p.1).fold(1e-9f64, f64::max);
        let mut res = xy_chart(
            &lower,
            "residual: fitted joint to CT joint",
            ((-pad, x_hi + pad), (0.0, 1.15 * r_hi)),
            ("horizontal distance from the root (mm)", "|fit - CT| (mm)"),
            NORMAL,
        )?;
        let color = RGBColor(128, 0, 32);
        res.draw_series(LineSeries::new(
            self.residual.iter().copied(),
            color.stroke_width(2),
        ))
        .map_err(de)?;
        res.draw_series(
            self.residual
                .iter()
                .map(|&p| Circle::new(p, 4, color.filled())),
        )
        .map_err(de)?;
        Ok(())
    }
}
