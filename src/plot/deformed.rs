//! The deformed fin, after Russo et al. (2015) figure 4(a): the radials as
//! polylines (joint positions of eqs. 4-6) at one to four phases of the
//! cycle, one panel per phase, in an oblique 3-D view: x span-wise and y
//! chord-wise at one scale (mm), z dorsal at that scale times a stated
//! exaggeration when the flap is small beside the planform, so the curl
//! reads. Each cross-brace link is drawn between its two joints in the
//! colour of its strain at that phase (eq. 7; one scale for all panels,
//! its bar at the right). Under them the flat rest outline (grey), along
//! them the fin margin (dark blue).

use crate::error::{Error, Result};
use crate::model::gait::Gait;
use crate::model::kinematics::{evaluate, EvalOptions, Workspace};
use crate::model::skeleton::Skeleton;
use crate::plot::kit::{de, headed, save, viridis, ColorBar, Figure, FONT, HEADING_H, NORMAL};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// Phases (cycles) of the deformed-fin figure: the start and each third.
pub const DEFORMED_PHASES: [f64; 3] = [0.0, 1.0 / 3.0, 2.0 / 3.0];

/// The factor z is drawn at so that a flap of height `z` (mm) shows at
/// least about a third of the planform's size `plan`: 1 when it already
/// does, else the next of 2, 5, 10, 20, 50 (never more than 50).
fn exaggeration(z: f64, plan: f64) -> f64 {
    let want = 0.35 * plan / z.max(1e-9);
    [1.0, 2.0, 5.0, 10.0, 20.0, 50.0]
        .into_iter()
        .find(|&f| f >= want)
        .unwrap_or(50.0)
}

/// The deformed fin at a few phases of one gait (see the module doc).
#[derive(Debug, Clone)]
pub struct DeformedFin {
    title: String,
    phases: Vec<f64>,
    /// Per phase, per radial: joint positions (mm), root first.
    radials: Vec<Vec<Vec<(f64, f64, f64)>>>,
    /// Per phase, per link: its two joints (mm) and its strain (fraction).
    links: Vec<Vec<[(f64, f64, f64); 2]>>,
    strains: Vec<Vec<f64>>,
    /// The flat fin's outline: root joints, then margin joints back.
    rest: Vec<(f64, f64, f64)>,
    /// z is drawn at this many times the scale of x and y.
    exaggeration: f64,
    x_range: (f64, f64),
    y_range: (f64, f64),
    z_range: (f64, f64),
}

const PANEL_W: u32 = 560;
const PANEL_H: u32 = 520;
const BAR_W: u32 = 130;

impl DeformedFin {
    /// Evaluates `gait` on `skel` at `phases` (cycles; 1 to 4 of them, each
    /// added to the gait's own phase offset).
    pub fn new(skel: &Skeleton, gait: &Gait, phases: &[f64], title: &str) -> Result<DeformedFin> {
        if phases.is_empty() || phases.len() > 4 {
            return Err(Error::setting(
                "phases",
                "the deformed-fin figure shows 1 to 4 phases",
            ));
        }
        let opts = EvalOptions {
            derivatives: false,
            record: true,
        };
        let mut ws = Workspace::with_phases(skel, phases, opts)?;
        evaluate(skel, &mut ws, gait)?;
        let radials: Vec<Vec<Vec<(f64, f64, f64)>>> = (0..phases.len())
            .map(|k| {
                (1..=skel.radials())
                    .map(|r| {
                        (0..=skel.segments(r))
                            .map(|j| {
                                let p = ws.position(k, r, j);
                                (p[0], p[1], p[2])
                            })
                            .collect()
                    })
                    .collect()
            })
            .collect();
        let links: Vec<Vec<[(f64, f64, f64); 2]>> = (0..phases.len())
            .map(|k| {
                skel.links()
                    .iter()
                    .map(|l| {
                        let a = ws.position(k, l.radial, l.joint);
                        let b = ws.position(k, l.radial + 1, l.joint);
                        [(a[0], a[1], a[2]), (b[0], b[1], b[2])]
                    })
                    .collect()
            })
            .collect();
        let strains = (0..phases.len())
            .map(|k| (0..skel.links().len()).map(|l| ws.strain(k, l)).collect())
            .collect();
        let mut rest: Vec<(f64, f64, f64)> = (1..=skel.radials())
            .map(|r| {
                let p = skel.rest_joint(r, 0);
                (p.x, p.y, 0.0)
            })
            .collect();
        rest.extend((1..=skel.radials()).rev().map(|r| {
            let p = skel.rest_joint(r, skel.segments(r));
            (p.x, p.y, 0.0)
        }));
        if let Some(&first) = rest.first() {
            rest.push(first);
        }
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for &(x, y, z) in radials.iter().flatten().flatten().chain(&rest) {
            for (i, v) in [x, y, z].into_iter().enumerate() {
                lo[i] = lo[i].min(v);
                hi[i] = hi[i].max(v);
            }
        }
        let plan = (hi[0] - lo[0]).max(hi[1] - lo[1]);
        let pad = 0.03 * plan;
        Ok(DeformedFin {
            title: title.to_string(),
            phases: phases.to_vec(),
            radials,
            links,
            strains,
            rest,
            exaggeration: exaggeration(hi[2] - lo[2], plan),
            x_range: (lo[0].min(0.0), hi[0] + pad),
            y_range: (lo[1] - pad, hi[1] + pad),
            z_range: (lo[2] - pad, hi[2] + pad),
        })
    }

    /// How many times the scale of x and y z is drawn at.
    pub fn exaggeration(&self) -> f64 {
        self.exaggeration
    }

    /// The strain colour scale (fraction): 0 or the least strain, to the
    /// largest, over every panel.
    pub fn strain_range(&self) -> (f64, f64) {
        let all = self.strains.iter().flatten().copied();
        let lo = all.clone().fold(0.0f64, f64::min);
        let hi = all.fold(0.0f64, f64::max);
        (lo, if hi > lo { hi } else { lo + 1e-6 })
    }

    /// Pixel size (width, height): one panel per phase, side by side.
    pub fn size(&self) -> (u32, u32) {
        (
            PANEL_W * self.phases.len() as u32 + BAR_W,
            PANEL_H + HEADING_H,
        )
    }

    /// The pixel width of the phase panels (left of the colour bar).
    pub fn panels_width(&self) -> u32 {
        PANEL_W * self.phases.len() as u32
    }

    /// Writes `<base>.svg` and `<base>.png`.
    pub fn save(&self, base: &Path) -> Result<[PathBuf; 2]> {
        save(self, base, self.size())
    }
}

impl Figure for DeformedFin {
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), String> {
        root.fill(&WHITE).map_err(de)?;
        let scale = if self.exaggeration > 1.0 {
            format!("x and y at one scale, z exaggerated {}x", self.exaggeration)
        } else {
            "one scale on all axes".to_string()
        };
        let body = headed(
            root,
            &self.title,
            &format!(
                "links coloured by their strain at that phase; radials (blue), margin (dark blue), flat fin (grey); x span-wise, y chord-wise, z dorsal; {scale}"
            ),
        )?;
        let (panels_area, bar) = body.split_horizontally(self.panels_width());
        let panels = panels_area.split_evenly((1, self.phases.len()));
        let range = self.strain_range();
        let shade = |v: f64| viridis((v - range.0) / (range.1 - range.0));
        for (k, panel) in panels.iter().enumerate() {
            self.panel(panel, k, &shade)?;
        }
        let format = |v: f64| format!("{:.1}", 100.0 * v);
        ColorBar {
            range,
            label: "strain at that phase (%)",
            color: &shade,
            format: &format,
            margins: (60, 70),
            pad_right: 0,
            mark: None,
            sizes: NORMAL,
        }
        .draw(&bar)
    }
}

impl DeformedFin {
    /// The panel of phase `k`.
    fn panel<DB: DrawingBackend>(
        &self,
        panel: &DrawingArea<DB, Shift>,
        k: usize,
        shade: &dyn Fn(f64) -> RGBColor,
    ) -> std::result::Result<(), String> {
        let f = self.exaggeration;
        let (xs, ys, zs) = (
            self.x_range.1 - self.x_range.0,
            self.y_range.1 - self.y_range.0,
            self.z_range.1 - self.z_range.0,
        );
        // One pixel scale for x and y (z times the exaggeration), chosen so
        // the projected box fills its panel.
        let (yaw, pitch) = (0.75f64, 0.3f64);
        let (c, s) = (yaw.cos(), yaw.sin());
        let wide = xs * c + ys * s;
        let tall = f * zs * pitch.cos() + (xs * s + ys * c) * pitch.sin();
        let px = (0.84 * PANEL_W as f64 / wide).min(0.8 * PANEL_H as f64 / tall);
        let size = (
            (xs * px).round() as i32,
            (f * zs * px).round() as i32,
            (ys * px).round() as i32,
        );
        let caption = format!("phase {:.2} of the cycle", self.phases[k]);
        // plotters draws its second axis upward, so z (dorsal) goes there
        // and the chord (y) goes into the depth.
        let mut chart = ChartBuilder::on(panel)
            .caption(caption, (FONT, NORMAL.caption))
            .margin(8)
            .build_cartesian_3d(
                self.x_range.0..self.x_range.1,
                self.z_range.0..self.z_range.1,
                self.y_range.0..self.y_range.1,
            )
            .map_err(de)?;
        chart.set_3d_pixel_range(size);
        chart.with_projection(|mut pb| {
            pb.yaw = yaw;
            pb.pitch = pitch;
            pb.scale = 1.0;
            pb.into_matrix()
        });
        let fmt = |v: &f64| format!("{v:.0}");
        chart
            .configure_axes()
            .label_style((FONT, NORMAL.tick))
            .x_labels(4)
            .y_labels(4)
            .z_labels(4)
            .x_formatter(&fmt)
            .y_formatter(&fmt)
            .z_formatter(&fmt)
            .max_light_lines(1)
            .draw()
            .map_err(de)?;
        let (x0, x1) = self.x_range;
        let (y0, y1) = self.y_range;
        let (z0, z1) = self.z_range;
        let axis = (FONT, 15).into_font().color(&BLACK);
        let names = [
            ("x (mm)", (0.5 * (x0 + x1), z0, y1 + 0.22 * ys)),
            ("y (mm)", (x1 + 0.22 * xs, z0, 0.5 * (y0 + y1))),
            ("z (mm)", (x0, z1 + 0.12 * zs, y1)),
        ];
        chart
            .draw_series(
                names
                    .iter()
                    .map(|&(t, at)| Text::new(t.to_string(), at, axis.clone())),
            )
            .map_err(de)?;
        let swap = |&(x, y, z): &(f64, f64, f64)| (x, z, y);
        chart
            .draw_series(std::iter::once(PathElement::new(
                self.rest.iter().map(swap).collect::<Vec<_>>(),
                RGBColor(150, 150, 150).stroke_width(2),
            )))
            .map_err(de)?;
        chart
            .draw_series(
                self.links[k]
                    .iter()
                    .zip(&self.strains[k])
                    .map(|(ends, &e)| {
                        PathElement::new(
                            ends.iter().map(swap).collect::<Vec<_>>(),
                            shade(e).stroke_width(3),
                        )
                    }),
            )
            .map_err(de)?;
        let blue = RGBColor(31, 100, 180);
        for r in &self.radials[k] {
            chart
                .draw_series(std::iter::once(PathElement::new(
                    r.iter().map(swap).collect::<Vec<_>>(),
                    blue.stroke_width(1),
                )))
                .map_err(de)?;
        }
        let margin: Vec<(f64, f64, f64)> = self.radials[k]
            .iter()
            .filter_map(|r| r.last().map(swap))
            .collect();
        chart
            .draw_series(std::iter::once(PathElement::new(
                margin,
                RGBColor(10, 40, 100).stroke_width(2),
            )))
            .map_err(de)?;
        Ok(())
    }
}
