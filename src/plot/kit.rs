//! The drawing kit every figure uses: the shipped font, the text sizes, the
//! one colour map (viridis), the one colour bar, the one planform chart and
//! [`save`], which renders a [`Figure`] to SVG and PNG and writes both
//! through the one atomic writer (`io::write_atomic`).
//!
//! plotters is built with `ab_glyph` only, so text needs a registered font:
//! the repository ships DejaVu Sans (`assets/DejaVuSans.ttf`, its licence
//! beside it) and compiles it in.
//!
//! Planforms are drawn as in the paper's figures (Russo et al. 2015,
//! figures 7, 10, 11): the fin seen from above, x span-wise to the right,
//! the leading edge at the top (the chart's second axis is -y, labelled
//! with y), millimetres on both axes at one scale.

use crate::error::{Error, Result};
use crate::model::skeleton::Skeleton;
use image::{codecs::png::PngEncoder, ColorType, ImageEncoder};
use plotters::backend::RGBPixel;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// The font family name figures use.
pub(crate) const FONT: &str = "sans-serif";

static FONT_BYTES: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

/// Text sizes (px) of one figure: tick labels, axis names, chart captions.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Sizes {
    /// Tick labels and legend entries.
    pub tick: u32,
    /// Axis names.
    pub axis: u32,
    /// A chart's caption.
    pub caption: u32,
}

/// Text sizes of figures about 500 to 650 px tall.
pub(crate) const NORMAL: Sizes = Sizes {
    tick: 13,
    axis: 14,
    caption: 19,
};

/// Text sizes of the large maps (strain map, envelope heatmap).
pub(crate) const LARGE: Sizes = Sizes {
    tick: 15,
    axis: 17,
    caption: 22,
};

/// Registers the shipped font (once per process); `path` names the figure
/// that needed it.
fn register_font(path: &Path) -> Result<()> {
    static DONE: OnceLock<bool> = OnceLock::new();
    let ok = *DONE.get_or_init(|| {
        [FontStyle::Normal, FontStyle::Bold]
            .into_iter()
            .all(|style| plotters::style::register_font(FONT, style, FONT_BYTES).is_ok())
    });
    if ok {
        Ok(())
    } else {
        Err(Error::plot(path, "the shipped font could not be loaded"))
    }
}

/// Something that draws itself on any plotters backend.
pub trait Figure {
    /// Draws the figure on `root`.
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), String>;
}

/// Maps a plotters error to a string (for `.map_err(de)?` inside [`Figure::draw`]).
pub fn de<E: std::fmt::Debug>(e: E) -> String {
    format!("{e:?}")
}

/// Renders `fig` at `size` pixels to `<base>.svg` and `<base>.png`; returns
/// both paths. Both are drawn in memory first ([`render`]), then each is
/// written whole or not at all by `io::write_atomic`.
pub fn save(fig: &impl Figure, base: &Path, size: (u32, u32)) -> Result<[PathBuf; 2]> {
    let files = render(fig, base, size)?;
    for (path, bytes) in &files {
        crate::io::write_atomic(path, bytes)?;
    }
    Ok(files.map(|(path, _)| path))
}

/// Draws `fig` at `size` pixels in memory as `<base>.svg` and `<base>.png`:
/// each path with its bytes, nothing written.
pub fn render(fig: &impl Figure, base: &Path, size: (u32, u32)) -> Result<[(PathBuf, Vec<u8>); 2]> {
    let svg_path = base.with_extension("svg");
    let png_path = base.with_extension("png");
    let svg = render_svg(fig, &svg_path, size)?;
    let png = render_png(fig, size).map_err(|e| Error::plot(&png_path, e))?;
    Ok([(svg_path, svg.into_bytes()), (png_path, png)])
}

/// Draws `fig` at `size` pixels as SVG text (for a page that inlines it);
/// `name` labels errors.
pub fn render_svg(fig: &impl Figure, name: &Path, size: (u32, u32)) -> Result<String> {
    register_font(name)?;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        fig.draw(&root).map_err(|e| Error::plot(name, e))?;
        root.present().map_err(|e| Error::plot(name, de(e)))?;
    }
    Ok(svg)
}

/// Draws `fig` into an RGB buffer of `size` pixels and encodes it as PNG.
fn render_png(fig: &impl Figure, (w, h): (u32, u32)) -> std::result::Result<Vec<u8>, String> {
    let mut rgb = vec![0u8; 3 * w as usize * h as usize];
    {
        let backend =
            BitMapBackend::<RGBPixel>::with_buffer_and_format(&mut rgb, (w, h)).map_err(de)?;
        let root = backend.into_drawing_area();
        fig.draw(&root)?;
        root.present().map_err(de)?;
    }
    let mut png = Vec::new();
    PngEncoder::new(&mut png)
        .write_image(&rgb, w, h, ColorType::Rgb8)
        .map_err(|e| e.to_string())?;
    Ok(png)
}

/// Anchors of the viridis colour scale (perceptually uniform, legible in
/// grey print and to most colour-blind readers).
const VIRIDIS: [(u8, u8, u8); 9] = [
    (68, 1, 84),
    (71, 44, 122),
    (59, 81, 139),
    (44, 113, 142),
    (33, 144, 141),
    (39, 173, 129),
    (92, 200, 99),
    (170, 220, 50),
    (253, 231, 37),
];

/// The viridis colour at `t` in [0, 1] (clamped; NaN gives the low end).
pub fn viridis(t: f64) -> RGBColor {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let x = t * (VIRIDIS.len() - 1) as f64;
    let i = (x.floor() as usize).min(VIRIDIS.len() - 2);
    let f = x - i as f64;
    let mix = |a: u8, b: u8| (a as f64 + f * (b as f64 - a as f64)).round() as u8;
    let (a, b) = (VIRIDIS[i], VIRIDIS[i + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Pixels of a figure heading (see [`heading`]).
pub const HEADING_H: u32 = 78;

/// Draws a figure's heading in an area [`HEADING_H`] tall: the title
/// centred, a line on what is shown below it. Either line shrinks (down
/// to 11 px) until it fits the width, so no caption runs off the figure.
pub fn heading<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    subtitle: &str,
) -> std::result::Result<(), String> {
    let (w, _) = area.dim_in_pixel();
    let centre = Pos::new(HPos::Center, VPos::Center);
    let x = (w / 2) as i32;
    for (text, size, y) in [(title, 26, 26), (subtitle, 17, 58)] {
        let mut size = size;
        while size > 11 {
            let (tw, _) = area
                .estimate_text_size(text, &(FONT, size).into_text_style(area))
                .map_err(de)?;
            if tw + 16 <= w {
                break;
            }
            size -= 1;
        }
        area.draw_text(
            text,
            &(FONT, size).into_font().color(&BLACK).pos(centre),
            (x, y),
        )
        .map_err(de)?;
    }
    Ok(())
}

/// Draws [`heading`] (`title` and the `caption` line saying what is drawn)
/// across the top of `root` and returns the area below it for the chart.
pub(crate) fn headed<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    caption: &str,
) -> std::result::Result<DrawingArea<DB, Shift>, String> {
    let (top, body) = root.split_vertically(HEADING_H);
    heading(&top, title, caption)?;
    Ok(body)
}

/// Draws the series legend of `chart` at `at` in the one legend style.
pub fn legend<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    at: SeriesLabelPosition,
    sizes: Sizes,
) -> std::result::Result<(), String> {
    chart
        .configure_series_labels()
        .position(at)
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(160, 160, 160))
        .label_font((FONT, sizes.tick))
        .draw()
        .map_err(de)
}

/// A vertical colour bar: values `range.0..range.1` upward, their colours
/// beside the tick labels on the right.
pub(crate) struct ColorBar<'a> {
    /// Bottom and top value.
    pub range: (f64, f64),
    /// Axis name (the unit).
    pub label: &'a str,
    /// The colour of a value.
    pub color: &'a dyn Fn(f64) -> RGBColor,
    /// A tick label of a value.
    pub format: &'a dyn Fn(f64) -> String,
    /// Pixels above and below the bar (to line it up with its chart).
    pub margins: (u32, u32),
    /// Pixels right of the tick labels.
    pub pad_right: u32,
    /// A value marked by a line across the bar, and the line's colour.
    pub mark: Option<(f64, RGBColor)>,
    /// Text sizes.
    pub sizes: Sizes,
}

impl ColorBar<'_> {
    /// Draws the bar on `area`.
    pub fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), String> {
        let (lo, hi) = self.range;
        let mut bar = ChartBuilder::on(area)
            .margin_top(self.margins.0)
            .margin_bottom(self.margins.1)
            .margin_right(8 + self.pad_right)
            .margin_left(24)
            .set_label_area_size(LabelAreaPosition::Right, 62)
            .build_cartesian_2d(0.0..1.0, lo..hi)
            .map_err(de)?;
        bar.configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_labels(8)
            .y_label_formatter(&|v| (self.format)(*v))
            .label_style((FONT, self.sizes.tick))
            .draw()
            .map_err(de)?;
        // The bar's name reads bottom to top beside its ticks, as a
        // vertical axis name does (plotters' own right-hand name reads top
        // to bottom).
        let (w, h) = area.dim_in_pixel();
        let name = (FONT, self.sizes.axis)
            .into_font()
            .transform(FontTransform::Rotate270)
            .color(&BLACK)
            .pos(Pos::new(HPos::Center, VPos::Center));
        let mid = (self.margins.0 as i32 + h as i32 - self.margins.1 as i32) / 2;
        area.draw_text(
            self.label,
            &name,
            (w as i32 - 14 - self.pad_right as i32, mid),
        )
        .map_err(de)?;
        let steps = 256;
        bar.draw_series((0..steps).map(|i| {
            let (a, b) = (
                lo + (hi - lo) * i as f64 / steps as f64,
                lo + (hi - lo) * (i + 1) as f64 / steps as f64,
            );
            Rectangle::new([(0.0, a), (1.0, b)], (self.color)(0.5 * (a + b)).filled())
        }))
        .map_err(de)?;
        if let Some((v, c)) = self.mark.filter(|&(v, _)| lo <= v && v <= hi) {
            bar.draw_series(std::iter::once(PathElement::new(
                vec![(0.0, v), (1.0, v)],
                c.stroke_width(3),
            )))
            .map_err(de)?;
        }
        Ok(())
    }
}

/// The value a tick at `v` on an axis over `range` stands for: `v`, or 0
/// when `v` is zero but for rounding (|v| below 1e-9 of the range's size,
/// as a tick computed as lo + i*step lands at the centre of (-a, a)).
pub fn snap_tick(range: (f64, f64), v: f64) -> f64 {
    let m = range.0.abs().max(range.1.abs());
    // Adding 0.0 turns -0.0 into 0.0.
    if v.abs() <= 1e-9 * m {
        0.0
    } else {
        v + 0.0
    }
}

/// A tick label with as many digits as values of `range`'s size need;
/// ticks that are zero but for rounding read "0" (see [`snap_tick`]).
pub fn tick_label(range: (f64, f64), v: f64) -> String {
    let m = range.0.abs().max(range.1.abs());
    let v = snap_tick(range, v);
    if v == 0.0 {
        "0".into()
    } else if !(0.01..1e4).contains(&m) {
        format!("{v:.1e}")
    } else if m >= 10.0 {
        format!("{v:.0}")
    } else if m >= 1.0 {
        format!("{v:.1}")
    } else {
        format!("{v:.3}")
    }
}

/// A chart with f64 axes (a planform chart: x span-wise, -y chord-wise,
/// mm, see the module doc).
pub(crate) type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// A chart of `x` against `y` (value ranges) filling `area`, with
/// `caption` above it (none when empty), the axis names `names` (x, y) and a light grid.
/// Ticks are labelled by [`tick_label`], about one per 60 px across and
/// one per 45 px up, so labels never run into each other.
pub(crate) fn xy_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    caption: &str,
    (x, y): ((f64, f64), (f64, f64)),
    names: (&str, &str),
    sizes: Sizes,
) -> std::result::Result<Chart<'a, DB>, String> {
    let (w, h) = area.dim_in_pixel();
    let mut builder = ChartBuilder::on(area);
    if !caption.is_empty() {
        builder.caption(caption, (FONT, sizes.caption));
    }
    let mut chart = builder
        .margin(14)
        .x_label_area_size(44)
        .y_label_area_size(66)
        .build_cartesian_2d(x.0..x.1, y.0..y.1)
        .map_err(de)?;
    chart
        .configure_mesh()
        .light_line_style(RGBColor(235, 235, 235))
        .x_labels((w as usize / 60).clamp(3, 12))
        .y_labels((h as usize / 45).clamp(3, 12))
        .x_label_formatter(&|v| tick_label(x, *v))
        .y_label_formatter(&|v| tick_label(y, *v))
        .x_desc(names.0)
        .y_desc(names.1)
        .label_style((FONT, sizes.tick))
        .axis_desc_style((FONT, sizes.axis))
        .draw()
        .map_err(de)?;
    Ok(chart)
}

/// How a planform chart sits in its area.
#[derive(Debug, Clone, Copy)]
pub struct PlanformLayout {
    /// Pixels around the chart.
    pub margin: u32,
    /// Extra pixels left of the chart (to centre a narrow planform).
    pub extra_left: u32,
    /// Pixels of the x labels (below) and the y labels (left).
    pub label_areas: (u32, u32),
    /// Text sizes.
    pub sizes: Sizes,
}

/// The point (x, y) in mm where a planform chart draws it.
pub fn flip(&(x, y): &(f64, f64)) -> (f64, f64) {
    (x, -y)
}

/// Builds a planform chart on `area` over `x` and `y` (mm ranges), with
/// an optional caption, and draws its axes.
pub fn planform<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    (x, y): ((f64, f64), (f64, f64)),
    caption: Option<&str>,
    layout: PlanformLayout,
) -> std::result::Result<Chart<'a, DB>, String> {
    let mut builder = ChartBuilder::on(area);
    builder
        .margin(layout.margin)
        .margin_left(layout.margin + layout.extra_left)
        .x_label_area_size(layout.label_areas.0)
        .y_label_area_size(layout.label_areas.1);
    if let Some(c) = caption {
        builder.caption(c, (FONT, layout.sizes.caption));
    }
    let mut chart = builder
        .build_cartesian_2d(x.0..x.1, -y.1..-y.0)
        .map_err(de)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("span-wise x (mm)")
        .y_desc("chord-wise y (mm), leading edge up")
        .x_label_formatter(&|v| format!("{v:.0}"))
        // Adding 0.0 turns -0.0 into 0.0, so the leading edge reads "0".
        .y_label_formatter(&|v| format!("{:.0}", -v + 0.0))
        .label_style((FONT, layout.sizes.tick))
        .axis_desc_style((FONT, layout.sizes.axis))
        .draw()
        .map_err(de)?;
    Ok(chart)
}

/// Widens `x` or `y` (mm ranges) about their middle so that they fill
/// `plot` pixels (width, height) at one scale on both axes.
pub(crate) fn one_scale(
    (mut x, mut y): ((f64, f64), (f64, f64)),
    plot: (f64, f64),
) -> ((f64, f64), (f64, f64)) {
    let (sx, sy) = ((x.1 - x.0) / plot.0, (y.1 - y.0) / plot.1);
    if sx > sy {
        let extra = sx * plot.1 - (y.1 - y.0);
        y = (y.0 - 0.5 * extra, y.1 + 0.5 * extra);
    } else {
        x.1 += sy * plot.0 - (x.1 - x.0);
    }
    (x, y)
}

/// The rest radials of `skel` as polylines (mm, root first).
pub(crate) fn radial_lines(skel: &Skeleton) -> Vec<Vec<(f64, f64)>> {
    (1..=skel.radials())
        .map(|r| skel.radial_joints(r).iter().map(|q| (q.x, q.y)).collect())
        .collect()
}

/// The rest fin margin of `skel`: the last joint of each radial (mm).
pub(crate) fn margin_line(skel: &Skeleton) -> Vec<(f64, f64)> {
    (1..=skel.radials())
        .map(|r| {
            let p = skel.rest_joint(r, skel.segments(r));
            (p.x, p.y)
        })
        .collect()
}

/// Draws polylines given in mm on a planform chart.
pub(crate) fn draw_lines<'l, DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    lines: impl IntoIterator<Item = &'l Vec<(f64, f64)>>,
    style: ShapeStyle,
) -> std::result::Result<(), String> {
    chart
        .draw_series(
            lines
                .into_iter()
                .map(|l| PathElement::new(l.iter().map(flip).collect::<Vec<_>>(), style)),
        )
        .map_err(de)?;
    Ok(())
}

/// The closed outline (mm) of a quadrilateral given in mm.
pub fn ring(q: &[(f64, f64); 4]) -> Vec<(f64, f64)> {
    q.iter().chain(&q[..1]).copied().collect()
}

/// The rest quadrilateral (mm) each link of `skel` stands for, in link
/// order: rest joints (r, s-1), (r, s), (r+1, s), (r+1, s-1).
pub(crate) fn link_quads(skel: &Skeleton) -> Vec<[(f64, f64); 4]> {
    skel.links()
        .iter()
        .map(|l| {
            let (r, s) = (l.radial, l.joint);
            let p = |r, j| {
                let q = skel.rest_joint(r, j);
                (q.x, q.y)
            };
            [p(r, s - 1), p(r, s), p(r + 1, s), p(r + 1, s - 1)]
        })
        .collect()
}

/// A region polygon given in (u, v) as a closed outline in mm on `skel`
/// (x = u*span, y = y_min + v*chord).
pub fn region_outline(skel: &Skeleton, polygon: &[[f64; 2]]) -> Vec<(f64, f64)> {
    let to_mm = |&[u, v]: &[f64; 2]| (u * skel.span(), skel.y_min() + v * skel.chord());
    polygon.iter().chain(polygon.first()).map(to_mm).collect()
}

/// Fills each quadrilateral (mm) of `quads` on a planform chart with its
/// colour from `colors`, with no outline: only a hairline of the fill
/// colour itself, which closes anti-aliasing seams between neighbours
/// without the moiré a contrasting outline makes on a dense mesh.
pub(crate) fn fill_quads<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    quads: &[[(f64, f64); 4]],
    colors: impl IntoIterator<Item = RGBColor>,
) -> std::result::Result<(), String> {
    for (q, c) in quads.iter().zip(colors) {
        chart
            .draw_series(std::iter::once(Polygon::new(
                q.iter().map(flip).collect::<Vec<_>>(),
                c.filled(),
            )))
            .map_err(de)?;
        draw_lines(chart, [&ring(q)], c.stroke_width(1))?;
    }
    Ok(())
}
