//! The envelope heatmap: largest feasible theta_max and largest amplitude
//! over the grid, with the feasible boundary and the species' Table 1 gait.
//!
//! Two panels share the grid. Each cell is drawn as a block centred on its
//! grid point, coloured by value (viridis); cells with no feasible gait are
//! grey. The feasible boundary is the contour, by marching squares on the
//! grid points, where the largest feasible theta_max equals the contour
//! level (default: the marked species' Table 1 theta_max, Russo et al.
//! 2015, Table 1): inside it that amplitude is within every limit. A dashed
//! contour marks where theta_max reaches its upper bound (no strain limit
//! binds beyond it). Both contours are white with a black edge, in the
//! plot and in the legend alike. A species' Table 1 gait is marked with a
//! cross only when the inputs held fixed (δ or the δ ratio, Nc or Ns,
//! phase) are that gait's, and only for the species the region file names.
//!
//! Axes: the two swept gait parameters (Nc, Ns: waves; δ, θmax: degrees);
//! colour bars: θmax (deg) on the left panel, the peak-to-peak amplitude
//! at the target (mm) on the right, or, for an envelope of a hydro
//! objective, that objective's best value (mean thrust N, Froude
//! efficiency, or thrust per input power N/W) at the flow the title gives.

use crate::analysis::envelope::{table1, Envelope, EnvelopeConfig};
use crate::analysis::maxamp::Objective;
use crate::analysis::maxamp::{Param, Target};
use crate::plot::kit::{
    de, headed, legend, tick_label, viridis, Chart, ColorBar, Figure, FONT, LARGE,
};
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;

/// Figure size in pixels.
pub(crate) const SIZE: (u32, u32) = (1500, 640);

/// The envelope heatmap of one envelope.
pub(crate) struct Heatmap<'a> {
    env: &'a Envelope,
}

impl<'a> Heatmap<'a> {
    /// The heatmap of `env` (a whole envelope).
    pub fn new(env: &'a Envelope) -> Self {
        Heatmap { env }
    }
}

const NO_GAIT: RGBColor = RGBColor(190, 190, 190);

/// Contour segments of `g` (`[j][i]`, missing values as 0) at `level`, in
/// axis coordinates, by marching squares.
pub fn contour(g: &[Vec<Option<f64>>], xs: &[f64], ys: &[f64], level: f64) -> Vec<[(f64, f64); 2]> {
    let v = |i: usize, j: usize| g[j][i].unwrap_or(0.0);
    let mut segs = Vec::new();
    for j in 0..ys.len().saturating_sub(1) {
        for i in 0..xs.len().saturating_sub(1) {
            // Corners counter-clockwise from (i, j).
            let c = [
                (xs[i], ys[j], v(i, j)),
                (xs[i + 1], ys[j], v(i + 1, j)),
                (xs[i + 1], ys[j + 1], v(i + 1, j + 1)),
                (xs[i], ys[j + 1], v(i, j + 1)),
            ];
            let above: Vec<bool> = c.iter().map(|p| p.2 >= level).collect();
            let edge = |e: usize| {
                let (a, b) = (c[e], c[(e + 1) % 4]);
                let t = if b.2 != a.2 {
                    ((level - a.2) / (b.2 - a.2)).clamp(0.0, 1.0)
                } else {
                    0.5
                };
                (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1))
            };
            let crossed: Vec<usize> = (0..4).filter(|&e| above[e] != above[(e + 1) % 4]).collect();
            match crossed.len() {
                2 => segs.push([edge(crossed[0]), edge(crossed[1])]),
                4 => {
                    // A saddle: the centre's average decides which corners join.
                    let centre = c.iter().map(|p| p.2).sum::<f64>() / 4.0;
                    if (centre >= level) == above[0] {
                        segs.push([edge(0), edge(1)]);
                        segs.push([edge(2), edge(3)]);
                    } else {
                        segs.push([edge(3), edge(0)]);
                        segs.push([edge(1), edge(2)]);
                    }
                }
                _ => {}
            }
        }
    }
    segs
}

fn axis_label(p: Param) -> &'static str {
    match p {
        Param::Nc => "Nc (chord-wise waves)",
        Param::Ns => "Ns (span-wise waves)",
        Param::Delta => "δ (deg)",
        Param::ThetaMax => "θmax (deg)",
    }
}

fn table1_coord(p: Param, name: &str) -> Option<f64> {
    let g = table1(name)?;
    Some(match p {
        Param::Nc => g.nc,
        Param::Ns => g.ns,
        Param::Delta => g.delta_deg,
        Param::ThetaMax => g.theta_max_deg,
    })
}

/// Whether the inputs `c` holds fixed (every one that is not an axis:
/// δ or the δ ratio, Nc or Ns, phase) are those of `name`'s Table 1 gait
/// (to 0.1%), so that a marker at its axis values stands for that gait.
pub fn table1_matches(c: &EnvelopeConfig, name: &str) -> bool {
    let Some(g) = table1(name) else {
        return false;
    };
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 + 1e-3 * a.abs().max(b.abs());
    let fixed_match = c.fixed.iter().all(|(k, &v)| match k.as_str() {
        "nc" => close(v, g.nc),
        "ns" => close(v, g.ns),
        "delta" => close(v, g.delta_deg),
        "theta_max" => close(v, g.theta_max_deg),
        "phase" => close(v, g.phase),
        _ => false,
    });
    let ratio_match = c
        .delta_ratio
        .is_none_or(|r| close(r, g.delta_deg / g.theta_max_deg));
    fixed_match && ratio_match
}

/// The species whose Table 1 gait the heatmap of `c` marks: those it
/// names (`c.marks`) whose fixed inputs match ([`table1_matches`]).
pub fn marked(c: &EnvelopeConfig) -> Vec<&str> {
    c.marks
        .iter()
        .map(String::as_str)
        .filter(|m| table1_matches(c, m))
        .collect()
}

/// The contour pens, drawn in this order: a black edge under a white line,
/// so a contour reads on dark and light cells alike.
const PENS: [(RGBColor, u32); 2] = [(BLACK, 5), (WHITE, 3)];

impl Heatmap<'_> {
    /// One panel: `grid` (`[j][i]`) as coloured blocks under `title`, the
    /// contours and marks over it, and a colour bar labelled `unit` from 0
    /// (or the smallest value, when negative) to the largest; `fine` tick
    /// labels ([`tick_label`]) for values that are not mm or degrees.
    fn panel<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        (title, unit, fine): (&str, &str, bool),
        grid: &[Vec<Option<f64>>],
    ) -> std::result::Result<(), String> {
        let c = &self.env.config;
        let xs: Vec<f64> = (0..c.x.n).map(|i| c.x.value(i).user()).collect();
        let ys: Vec<f64> = (0..c.y.n).map(|j| c.y.value(j).user()).collect();
        let half = |v: &[f64]| {
            if v.len() > 1 {
                0.5 * (v[1] - v[0])
            } else {
                0.5
            }
        };
        let (hx, hy) = (half(&xs), half(&ys));
        let (x0, x1) = (xs[0] - hx, xs[xs.len() - 1] + hx);
        let (y0, y1) = (ys[0] - hy, ys[ys.len() - 1] + hy);
        let vals: Vec<f64> = grid.iter().flatten().flatten().copied().collect();
        let vmax = vals.iter().copied().fold(0.0f64, f64::max).max(1e-9);
        let vmin = vals.iter().copied().fold(0.0f64, f64::min);
        let shade = |v: f64| viridis((v - vmin) / (vmax - vmin));
        let (plot, bar) = area.split_horizontally(area.dim_in_pixel().0 as i32 - 120);
        let mut chart = ChartBuilder::on(&plot)
            .caption(title, (FONT, LARGE.caption))
            .margin(12)
            .x_label_area_size(48)
            .y_label_area_size(62)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(de)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(axis_label(c.x.param))
            .y_desc(axis_label(c.y.param))
            .label_style((FONT, LARGE.tick))
            .axis_desc_style((FONT, LARGE.axis))
            .draw()
            .map_err(de)?;
        let mut blocks = Vec::new();
        for (j, &yv) in ys.iter().enumerate() {
            for (i, &xv) in xs.iter().enumerate() {
                let colour = grid[j][i].map_or(NO_GAIT, shade);
                blocks.push(Rectangle::new(
                    [(xv - hx, yv - hy), (xv + hx, yv + hy)],
                    colour.filled(),
                ));
            }
        }
        chart.draw_series(blocks).map_err(de)?;
        if vals.len() < grid.iter().flatten().count() {
            chart
                .draw_series(std::iter::empty::<Rectangle<(f64, f64)>>())
                .map_err(de)?
                .label("no feasible gait")
                .legend(|(x, y)| Rectangle::new([(x, y - 6), (x + 18, y + 6)], NO_GAIT.filled()));
        }
        self.contours(&mut chart, &xs, &ys)?;
        self.marks(&mut chart, (x0, x1), (y0, y1))?;
        legend(&mut chart, SeriesLabelPosition::UpperRight, LARGE)?;
        let digits = if vmax >= 20.0 { 0 } else { 1 };
        let range = (vmin, vmax);
        let format = |v: f64| {
            if fine {
                tick_label(range, v)
            } else {
                format!("{v:.digits$}")
            }
        };
        ColorBar {
            range,
            label: unit,
            color: &shade,
            format: &format,
            margins: (46, 60),
            pad_right: 0,
            mark: None,
            sizes: LARGE,
        }
        .draw(&bar)
    }

    /// The feasible boundary at the contour level, and the dashed line
    /// where theta_max reaches its upper bound.
    fn contours<'a, DB: DrawingBackend + 'a>(
        &self,
        chart: &mut Chart<'a, DB>,
        xs: &[f64],
        ys: &[f64],
    ) -> std::result::Result<(), String> {
        let c = &self.env.config;
        let theta = self.env.theta_grid();
        let level = c.contour_theta_max_deg;
        let segs = contour(&theta, xs, ys, level);
        for (i, (pen, w)) in PENS.into_iter().enumerate() {
            let drawn = chart
                .draw_series(
                    segs.iter()
                        .map(|s| PathElement::new(vec![s[0], s[1]], pen.stroke_width(w))),
                )
                .map_err(de)?;
            if i == 0 {
                drawn
                    .label(format!("feasible boundary for θmax = {level}°"))
                    .legend(|(x, y)| {
                        let line = || vec![(0, 0), (18, 0)];
                        EmptyElement::at((x, y))
                            + PathElement::new(line(), PENS[0].0.stroke_width(PENS[0].1))
                            + PathElement::new(line(), PENS[1].0.stroke_width(PENS[1].1))
                    });
            }
        }
        let top = c.theta_max_bounds_deg[1];
        let at_top: Vec<Vec<Option<f64>>> = theta
            .iter()
            .map(|r| {
                r.iter()
                    .map(|v| v.map(|t| if t >= top { 1.0 } else { 0.0 }))
                    .collect()
            })
            .collect();
        let top_segs = contour(&at_top, xs, ys, 0.5);
        if top_segs.is_empty() {
            return Ok(());
        }
        for (i, (pen, w)) in PENS.into_iter().enumerate() {
            let drawn = chart
                .draw_series(top_segs.iter().map(|s| {
                    DashedPathElement::new(vec![s[0], s[1]], 6, 4, pen.stroke_width(w - 1))
                }))
                .map_err(de)?;
            if i == 0 {
                drawn
                    .label(format!("θmax reaches its bound {top}°"))
                    .legend(|(x, y)| {
                        let line = || vec![(0, 0), (18, 0)];
                        let dash = |(pen, w): (RGBColor, u32)| {
                            DashedPathElement::new(line(), 5, 3, pen.stroke_width(w - 1))
                        };
                        EmptyElement::at((x, y)) + dash(PENS[0]) + dash(PENS[1])
                    });
            }
        }
        Ok(())
    }

    /// The marked species' Table 1 gaits within the axes' ranges.
    fn marks<'a, DB: DrawingBackend + 'a>(
        &self,
        chart: &mut Chart<'a, DB>,
        (x0, x1): (f64, f64),
        (y0, y1): (f64, f64),
    ) -> std::result::Result<(), String> {
        let c = &self.env.config;
        for name in marked(c) {
            let (Some(mx), Some(my)) =
                (table1_coord(c.x.param, name), table1_coord(c.y.param, name))
            else {
                continue;
            };
            if !(x0..=x1).contains(&mx) || !(y0..=y1).contains(&my) {
                continue;
            }
            let g = table1(name).map_or(0.0, |g| g.theta_max_deg);
            let colour = if name == "cownose" { RED } else { MAGENTA };
            chart
                .draw_series(std::iter::once(Cross::new(
                    (mx, my),
                    9,
                    colour.stroke_width(4),
                )))
                .map_err(de)?
                .label(format!("{name} Table 1 gait (θmax {g}°)"))
                .legend(move |(x, y)| Cross::new((x + 9, y), 6, colour.stroke_width(3)));
        }
        Ok(())
    }
}

impl Figure for Heatmap<'_> {
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), String> {
        root.fill(&WHITE).map_err(de)?;
        let c = &self.env.config;
        let delta = match (c.delta_ratio, c.fixed.get("delta")) {
            (Some(r), _) => format!("δ = {r}·θmax"),
            (None, Some(d)) => format!("δ = {d}°"),
            (None, None) => "δ swept".into(),
        };
        let fixed: Vec<String> = c
            .fixed
            .iter()
            .filter(|(k, _)| *k != "delta" && *k != "phase")
            .map(|(k, v)| format!("{} = {v}", if k == "nc" { "Nc" } else { "Ns" }))
            .collect();
        let species = if c.species.is_empty() {
            String::new()
        } else {
            format!("{} — ", c.species)
        };
        let flow = c.flow.map_or(String::new(), |f| {
            format!(", U = {} m/s, f = {} Hz", f.speed, f.frequency)
        });
        let title = format!(
            "{species}level k = {}, target {}, {}{}{flow}",
            c.level,
            c.target,
            delta,
            if fixed.is_empty() {
                String::new()
            } else {
                format!(", {}", fixed.join(", "))
            }
        );
        let caption = "each cell: the best gait at that (x, y) within every region's strain limit; grey: no feasible gait; outlined line: where the largest feasible θmax crosses the contour level";
        let root = headed(root, &title, caption)?;
        let panels = root.split_evenly((1, 2));
        self.panel(
            &panels[0],
            ("Largest feasible θmax", "θmax (deg)", false),
            &self.env.theta_grid(),
        )?;
        let (title, unit, fine) = objective_panel(c);
        self.panel(
            &panels[1],
            (&title, &unit, fine),
            &self.env.objective_grid(),
        )?;
        Ok(())
    }
}

/// The right panel's title, colour-bar label and tick style: the largest
/// amplitude at the envelope's target (where it is measured said in both),
/// or the best value of a hydro objective.
fn objective_panel(c: &EnvelopeConfig) -> (String, String, bool) {
    let at = match c.target {
        Target::Tip => "at the fin tip".to_string(),
        Target::Station(s) => format!("at chord station {s}"),
    };
    match c.objective {
        Objective::Amplitude => (
            format!("Largest peak-to-peak amplitude {at}"),
            format!("peak-to-peak {at} (mm)"),
            false,
        ),
        Objective::Thrust => ("Largest mean thrust".into(), "mean thrust (N)".into(), true),
        Objective::Efficiency => (
            "Best Froude efficiency".into(),
            "Froude efficiency".into(),
            true,
        ),
        Objective::ThrustPerPower => (
            "Best thrust per input power".into(),
            "thrust per input power (N/W)".into(),
            true,
        ),
    }
}
