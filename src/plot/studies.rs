//! Figures of the IRJP studies: joint-gradient and strain maps on the
//! planform, trailing-edge motion, the alpha sweep, Sobol bars with
//! intervals and the Morris plane. Each is a [`Figure`] for `plot::save`.
//!
//! Planforms (x span-wise, y chord-wise, mm, leading edge up, one scale;
//! see `kit`) carry the joint-gradient map (outward slides, strain per mm,
//! on a diverging blue-white-red bar) and the link peak strains (%, on the
//! viridis bar). The line plots have the axes their caller names (the
//! trailing-edge motion: z (mm) against phase (cycles); the alpha sweep:
//! amplitude (mm) against alpha (deg)); the Sobol bars show index against
//! factor with their interval, the Morris plane sigma against mu*.

use crate::analysis::sensitivity::sobol::{MorrisResult, SobolResult};
use crate::analysis::sensitivity::JointGradient;
use crate::model::skeleton::Skeleton;
use crate::plot::kit::{
    de, draw_lines, fill_quads, flip, headed, legend, link_quads, margin_line, one_scale, planform,
    radial_lines, tick_label, viridis, xy_chart, Chart, ColorBar, Figure, PlanformLayout, FONT,
    HEADING_H, NORMAL,
};
use plotters::coord::Shift;
use plotters::prelude::*;

/// A figure size (px) for `panels` planforms of `skel` side by side plus
/// `extra` px (a colour bar): 600 px of planform height, tall enough that
/// the text beside the fin is legible at 100% zoom, under a heading.
pub(crate) fn planform_size(skel: &Skeleton, panels: u32, extra: u32) -> (u32, u32) {
    let plot_h = 600.0;
    let w = plot_h * (skel.span() * 1.04) / (skel.chord() * 1.06) + 75.0;
    (
        (w.max(360.0) as u32) * panels + extra,
        plot_h as u32 + 85 + HEADING_H,
    )
}

/// A colour on a diverging blue-white-red scale, t in [-1, 1].
fn diverging(t: f64) -> RGBColor {
    let t = t.clamp(-1.0, 1.0);
    let mix = |a: (f64, f64, f64), b: (f64, f64, f64), s: f64| {
        RGBColor(
            (a.0 + (b.0 - a.0) * s) as u8,
            (a.1 + (b.1 - a.1) * s) as u8,
            (a.2 + (b.2 - a.2) * s) as u8,
        )
    };
    let white = (247.0, 247.0, 247.0);
    if t < 0.0 {
        mix(white, (33.0, 102.0, 172.0), -t)
    } else {
        mix(white, (178.0, 24.0, 43.0), t)
    }
}

/// A planform chart fitting every skeleton of `skels` at one scale into
/// `area`, below `title` (none when empty).
fn planform_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    skels: &[&Skeleton],
    title: &str,
) -> std::result::Result<Chart<'a, DB>, String> {
    let (mut x1, mut y0, mut y1) = (0.0f64, f64::INFINITY, f64::NEG_INFINITY);
    for s in skels {
        x1 = x1.max(s.span());
        y0 = y0.min(s.y_min());
        y1 = y1.max(s.y_min() + s.chord());
    }
    let (w, h) = area.dim_in_pixel();
    let plot = ((w as f64 - 75.0).max(50.0), (h as f64 - 85.0).max(50.0));
    let ranges = one_scale(
        (
            (0.0, x1 * 1.04),
            (y0 - 0.03 * (y1 - y0), y1 + 0.03 * (y1 - y0)),
        ),
        plot,
    );
    let layout = PlanformLayout {
        margin: 8,
        extra_left: 0,
        label_areas: (38, 55),
        sizes: NORMAL,
    };
    planform(area, ranges, (!title.is_empty()).then_some(title), layout)
}

/// Draws the rest radials of `skel` in `radials` and its margin in black.
fn draw_fin<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    skel: &Skeleton,
    radials: ShapeStyle,
) -> std::result::Result<(), String> {
    draw_lines(chart, &radial_lines(skel), radials)?;
    draw_lines(chart, [&margin_line(skel)], BLACK.stroke_width(2))
}

/// The colour bar of a planform figure: `range` in `color`.
fn planform_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    range: (f64, f64),
    label: &str,
    color: &dyn Fn(f64) -> RGBColor,
) -> std::result::Result<(), String> {
    ColorBar {
        range,
        label,
        color,
        format: &|v| tick_label(range, v),
        margins: (40, 46),
        pad_right: 0,
        mark: None,
        sizes: NORMAL,
    }
    .draw(area)
}

/// The per-joint gradient map on the planform.
pub(crate) struct JointMapFigure<'a> {
    /// The skeleton.
    pub skeleton: &'a Skeleton,
    /// The gradients (outward slides are drawn).
    pub map: &'a [JointGradient],
    /// Title.
    pub title: String,
    /// Colour-bar label.
    pub label: String,
}

impl Figure for JointMapFigure<'_> {
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), String> {
        root.fill(&WHITE).map_err(de)?;
        let body = headed(
            root,
            &self.title,
            "each interior joint slid outward along its radial: red raises the strain, blue lowers it",
        )?;
        let (w, _) = body.dim_in_pixel();
        let (left, right) = body.split_horizontally(w.saturating_sub(120));
        let scale = self
            .map
            .iter()
            .map(|g| g.outward_per_mm.abs())
            .fold(0.0f64, f64::max)
            .max(f64::MIN_POSITIVE);
        let mut chart = planform_chart(&left, &[self.skeleton], "")?;
        draw_fin(
            &mut chart,
            self.skeleton,
            RGBColor(190, 190, 190).stroke_width(1),
        )?;
        // Every joint the same size with the same thin rim: sizes that
        // switched with the value made alternate rows of a radial's joints
        // read as two patterns; the largest values go on top.
        let mut order: Vec<&JointGradient> = self.map.iter().collect();
        order.sort_by(|a, b| a.outward_per_mm.abs().total_cmp(&b.outward_per_mm.abs()));
        chart
            .draw_series(order.iter().map(|g| {
                let at = flip(&(g.x_mm, g.y_mm));
                EmptyElement::at(at)
                    + Circle::new((0, 0), 5, diverging(g.outward_per_mm / scale).filled())
                    + Circle::new((0, 0), 5, RGBColor(110, 110, 110).stroke_width(1))
            }))
            .map_err(de)?;
        planform_bar(&right, (-scale, scale), &self.label, &|v| {
            diverging(v / scale)
        })
    }
}

/// One panel of a strain map: a skeleton with its link peak strains.
pub(crate) struct StrainPanel<'a> {
    /// The skeleton.
    pub skeleton: &'a Skeleton,
    /// Peak strain of each link (fraction), in link order.
    pub peak: Vec<f64>,
    /// Panel title.
    pub title: String,
    /// A point to mark (mm), e.g. the mid-span trailing edge.
    pub mark: Option<(f64, f64)>,
    /// Region outlines (mm, closed; see `kit::region_outline`).
    pub regions: Vec<Vec<(f64, f64)>>,
}

/// Side-by-side planforms, each link filled by its peak strain (percent)
/// as the quadrilateral it stands for, one colour scale for all panels,
/// regions outlined, in the manner of the paper's figure 11.
pub(crate) struct StrainMapFigure<'a> {
    /// The panels.
    pub panels: Vec<StrainPanel<'a>>,
    /// Upper end of the colour scale (fraction); links above it saturate.
    pub max: f64,
    /// What the marked point is (its legend entry).
    pub mark_label: String,
}

/// Marks a point of interest on a planform.
const MARK: RGBColor = RGBColor(220, 0, 0);

impl Figure for StrainMapFigure<'_> {
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), String> {
        root.fill(&WHITE).map_err(de)?;
        let top = 100.0 * self.max;
        let body = headed(
            root,
            "Peak strain over the cycle",
            &format!(
                "each link filled by its peak strain (%), one scale for all panels (0 to {}%); black: regions",
                tick_label((0.0, top), top)
            ),
        )?;
        let (w, _) = body.dim_in_pixel();
        let (left, right) = body.split_horizontally(w.saturating_sub(110));
        let areas = left.split_evenly((1, self.panels.len().max(1)));
        let skels: Vec<&Skeleton> = self.panels.iter().map(|p| p.skeleton).collect();
        for (panel, area) in self.panels.iter().zip(&areas) {
            let mut chart = planform_chart(area, &skels, &panel.title)?;
            let colors = panel.peak.iter().map(|&e| viridis(100.0 * e / top));
            fill_quads(&mut chart, &link_quads(panel.skeleton), colors)?;
            draw_fin(&mut chart, panel.skeleton, BLACK.mix(0.35).stroke_width(1))?;
            draw_lines(&mut chart, &panel.regions, BLACK.stroke_width(2))?;
            if let Some((x, y)) = panel.mark {
                chart
                    .draw_series(std::iter::once(Cross::new(
                        flip(&(x, y)),
                        7,
                        MARK.stroke_width(3),
                    )))
                    .map_err(de)?
                    .label(self.mark_label.as_str())
                    .legend(|(x, y)| Cross::new((x + 9, y), 6, MARK.stroke_width(3)));
                legend(&mut chart, SeriesLabelPosition::LowerRight, NORMAL)?;
            }
        }
        planform_bar(&right, (0.0, top), "peak strain (%)", &|v| viridis(v / top))
    }
}

/// One curve of a line plot.
pub(crate) struct Curve {
    /// Legend label.
    pub label: String,
    /// Points (x, y).
    pub points: Vec<(f64, f64)>,
    /// Colour.
    pub color: RGBColor,
    /// Dashed (drawn as points only) instead of a line.
    pub markers_only: bool,
}

/// A plain line plot with a legend.
pub(crate) struct LinePlot {
    /// Title.
    pub title: String,
    /// The line under the title saying what is drawn.
    pub caption: String,
    /// x-axis label.
    pub x_label: String,
    /// y-axis label.
    pub y_label: String,
    /// Curves.
    pub curves: Vec<Curve>,
    /// Horizontal reference lines (label, y, colour).
    pub references: Vec<(String, f64, RGBColor)>,
}

impl Figure for LinePlot {
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), String> {
        root.fill(&WHITE).map_err(de)?;
        let pts = self.curves.iter().flat_map(|c| c.points.iter().copied());
        let (mut x0, mut x1, mut y0, mut y1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for (x, y) in pts {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
        for (_, y, _) in &self.references {
            y0 = y0.min(*y);
            y1 = y1.max(*y);
        }
        if !(x0.is_finite() && y0.is_finite()) {
            (x0, x1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
        }
        if x0 >= x1 {
            x0 -= 1.0;
            x1 += 1.0;
        }
        let pad = 0.08 * (y1 - y0).max(1e-9);
        let (y0, y1) = (y0 - pad, y1 + pad);
        let body = headed(root, &self.title, &self.caption)?;
        let mut chart = xy_chart(
            &body,
            "",
            ((x0, x1), (y0, y1)),
            (&self.x_label, &self.y_label),
            NORMAL,
        )?;
        for (label, y, color) in &self.references {
            let c = *color;
            chart
                .draw_series(LineSeries::new(vec![(x0, *y), (x1, *y)], c.stroke_width(2)))
                .map_err(de)?
                .label(label.as_str())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2))
                });
        }
        for curve in &self.curves {
            let c = curve.color;
            if curve.markers_only {
                chart
                    .draw_series(
                        curve
                            .points
                            .iter()
                            .map(|&p| Cross::new(p, 6, c.stroke_width(2))),
                    )
                    .map_err(de)?
                    .label(curve.label.as_str())
                    .legend(move |(x, y)| Cross::new((x + 9, y), 5, c.stroke_width(2)));
            } else {
                chart
                    .draw_series(LineSeries::new(curve.points.clone(), c.stroke_width(2)))
                    .map_err(de)?
                    .label(curve.label.as_str())
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2))
                    });
                chart
                    .draw_series(curve.points.iter().map(|&p| Circle::new(p, 3, c.filled())))
                    .map_err(de)?;
            }
        }
        legend(&mut chart, SeriesLabelPosition::UpperRight, NORMAL)
    }
}

/// Sobol first-order and total indices as bars with interval whiskers.
pub(crate) struct SobolFigure<'a> {
    /// The result.
    pub result: &'a SobolResult,
    /// Title.
    pub title: String,
}

impl Figure for SobolFigure<'_> {
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), String> {
        root.fill(&WHITE).map_err(de)?;
        let idx = &self.result.indices;
        let k = idx.len() as f64;
        let lo = idx
            .iter()
            .map(|i| i.s1_lo.min(i.st_lo).min(i.s1))
            .fold(0.0f64, f64::min);
        let hi = idx
            .iter()
            .map(|i| i.s1_hi.max(i.st_hi).max(i.st))
            .fold(0.0f64, f64::max)
            .max(0.1);
        let pad = 0.06 * (hi - lo);
        let caption = format!(
            "bars: first-order S1 and total ST index of each factor; whiskers: {:.0}% bootstrap interval ({} resamples); N = {}, {} evaluations",
            100.0 * self.result.confidence,
            self.result.bootstrap,
            self.result.samples,
            self.result.evaluations
        );
        let body = headed(root, &self.title, &caption)?;
        let mut chart = ChartBuilder::on(&body)
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(-0.6..k - 0.4, (lo - pad)..(hi + pad))
            .map_err(de)?;
        let names: Vec<String> = idx.iter().map(|i| i.name.clone()).collect();
        chart
            .configure_mesh()
            .disable_x_mesh()
            .light_line_style(RGBColor(235, 235, 235))
            .x_labels(idx.len() * 4 + 1)
            .x_label_formatter(&|v| {
                let i = v.round();
                if (v - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < names.len() {
                    names[i as usize].clone()
                } else {
                    String::new()
                }
            })
            .y_desc(format!(
                "Sobol index ({:.0}% interval, N = {})",
                100.0 * self.result.confidence,
                self.result.samples
            ))
            .label_style((FONT, NORMAL.axis))
            .axis_desc_style((FONT, NORMAL.axis))
            .draw()
            .map_err(de)?;
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(-0.6, 0.0), (k - 0.4, 0.0)],
                BLACK.stroke_width(1),
            )))
            .map_err(de)?;
        let (c1, ct) = (RGBColor(66, 133, 244), RGBColor(234, 120, 40));
        for (which, color, off) in [(0, c1, -0.18), (1, ct, 0.18)] {
            let bars = idx.iter().enumerate().map(|(i, s)| {
                let v = if which == 0 { s.s1 } else { s.st };
                let x = i as f64 + off;
                Rectangle::new([(x - 0.16, 0.0), (x + 0.16, v)], color.filled())
            });
            let series = chart.draw_series(bars).map_err(de)?;
            series
                .label(if which == 0 {
                    "first order S1"
                } else {
                    "total ST"
                })
                .legend(move |(x, y)| {
                    Rectangle::new([(x, y - 5), (x + 14, y + 5)], color.filled())
                });
            // Whiskers drawn by hand: plotters' ErrorBar needs a feature
            // this project does not enable.
            chart
                .draw_series(idx.iter().enumerate().flat_map(|(i, s)| {
                    let (a, b) = if which == 0 {
                        (s.s1_lo, s.s1_hi)
                    } else {
                        (s.st_lo, s.st_hi)
                    };
                    let x = i as f64 + off;
                    let cap = 0.06;
                    [
                        PathElement::new(vec![(x, a), (x, b)], BLACK.stroke_width(2)),
                        PathElement::new(vec![(x - cap, a), (x + cap, a)], BLACK.stroke_width(2)),
                        PathElement::new(vec![(x - cap, b), (x + cap, b)], BLACK.stroke_width(2)),
                    ]
                }))
                .map_err(de)?;
        }
        legend(&mut chart, SeriesLabelPosition::UpperRight, NORMAL)
    }
}

/// The Morris plane: mu* against sigma, one labelled point per factor.
pub(crate) struct MorrisFigure<'a> {
    /// The result.
    pub result: &'a MorrisResult,
    /// Title.
    pub title: String,
    /// Output unit (axis labels).
    pub unit: String,
}

impl Figure for MorrisFigure<'_> {
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), String> {
        root.fill(&WHITE).map_err(de)?;
        let e = &self.result.effects;
        let xm = e
            .iter()
            .map(|v| v.mu_star)
            .fold(0.0f64, f64::max)
            .max(1e-12)
            * 1.2;
        let ym = e.iter().map(|v| v.sigma).fold(0.0f64, f64::max).max(1e-12) * 1.2;
        let caption = format!(
            "one point per factor: mean |elementary effect| mu* against its SD sigma; {} trajectories on a {}-level grid, {} evaluations",
            self.result.trajectories, self.result.levels, self.result.evaluations
        );
        let body = headed(root, &self.title, &caption)?;
        let mut chart = xy_chart(
            &body,
            "",
            ((0.0, xm), (0.0, ym)),
            (
                &format!("mu* ({} per factor range)", self.unit),
                &format!("sigma ({})", self.unit),
            ),
            NORMAL,
        )?;
        chart
            .draw_series(e.iter().map(|v| {
                EmptyElement::at((v.mu_star, v.sigma))
                    + Circle::new((0, 0), 5, RGBColor(66, 133, 244).filled())
                    + Text::new(v.name.clone(), (8, -8), (FONT, 14).into_font())
            }))
            .map_err(de)?;
        Ok(())
    }
}

/// One bar of a [`FractionsFigure`].
#[derive(Debug, Clone, PartialEq)]
pub struct FractionBar {
    /// Label beside the bar.
    pub label: String,
    /// Fraction in [0, 1].
    pub fraction: f64,
    /// Its standard error (drawn as a whisker of +-1 SE).
    pub se: f64,
    /// Drawn in the held-out colour.
    pub held_out: bool,
}

/// Fractions as horizontal bars, one row per label, with +-1 SE whiskers,
/// in two colours (calibration blue, held out orange); the heading's second
/// line says what is drawn.
pub struct FractionsFigure {
    /// Title.
    pub title: String,
    /// What is drawn.
    pub subtitle: String,
    /// The bars, top to bottom.
    pub bars: Vec<FractionBar>,
}

impl Figure for FractionsFigure {
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), String> {
        root.fill(&WHITE).map_err(de)?;
        let body = headed(root, &self.title, &self.subtitle)?;
        let k = self.bars.len() as f64;
        let labels: Vec<String> = self.bars.iter().map(|b| b.label.clone()).collect();
        let mut chart = ChartBuilder::on(&body)
            .margin(14)
            .x_label_area_size(44)
            .y_label_area_size(230)
            .build_cartesian_2d(0.0..1.0, -0.6..k - 0.4)
            .map_err(de)?;
        // Row i sits at y = k - 1 - i, so the first bar is on top.
        let row = |i: usize| k - 1.0 - i as f64;
        chart
            .configure_mesh()
            .disable_y_mesh()
            .light_line_style(RGBColor(235, 235, 235))
            .y_labels(self.bars.len() * 4 + 1)
            .y_label_formatter(&|v| {
                let i = (k - 1.0 - v).round();
                if (k - 1.0 - v - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < labels.len() {
                    labels[i as usize].clone()
                } else {
                    String::new()
                }
            })
            .x_desc("fraction of samples in which it holds")
            .label_style((FONT, NORMAL.tick))
            .axis_desc_style((FONT, NORMAL.axis))
            .draw()
            .map_err(de)?;
        let (cal, val) = (RGBColor(66, 133, 244), RGBColor(234, 120, 40));
        // No legend box: bars at 1.0 reach every corner; the heading names the colours.
        for (held_out, color) in [(false, cal), (true, val)] {
            let bars = self
                .bars
                .iter()
                .enumerate()
                .filter(|(_, b)| b.held_out == held_out);
            chart
                .draw_series(bars.clone().map(|(i, b)| {
                    Rectangle::new(
                        [(0.0, row(i) - 0.32), (b.fraction, row(i) + 0.32)],
                        color.filled(),
                    )
                }))
                .map_err(de)?;
            // Whiskers drawn by hand: plotters' ErrorBar needs a feature
            // this project does not enable.
            chart
                .draw_series(bars.flat_map(|(i, b)| {
                    let (a, c) = ((b.fraction - b.se).max(0.0), (b.fraction + b.se).min(1.0));
                    let y = row(i);
                    [
                        PathElement::new(vec![(a, y), (c, y)], BLACK.stroke_width(2)),
                        PathElement::new(vec![(a, y - 0.12), (a, y + 0.12)], BLACK.stroke_width(2)),
                        PathElement::new(vec![(c, y - 0.12), (c, y + 0.12)], BLACK.stroke_width(2)),
                    ]
                }))
                .map_err(de)?;
        }
        Ok(())
    }
}
