//! Span-wise strips of a fin: chord-wise sections at fixed rest x, and the
//! linear maps from joint heights to each strip's heave and pitch.
//!
//! Strip i is centred at x_i = x_lo + (i + 1/2)*dx, x_lo the smallest root
//! x, x_lo + n*dx the largest rest joint x. Every radial whose rest polyline
//! crosses x = x_i gives one chord point: rest y by linear interpolation
//! along its segment, height z(t) the same interpolation of the recorded
//! joint heights (small amplitude: Lagrangian and Eulerian points coincide
//! to first order). The section spans the crossing points (leading to
//! trailing y); a strip crossed by fewer than two radials has no chord and
//! is dropped. Per sample, a least-squares line through the chord points
//! gives the heave at mid-chord and the slope dz/dy; both are fixed linear
//! combinations of the points' heights, built here once.

use crate::error::{Error, Result};
use crate::model::skeleton::Skeleton;

/// Where a radial crosses a strip, and the point's weights in the fit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Crossing {
    /// Radial (1-based).
    pub radial: usize,
    /// The crossed segment's outer joint j >= 1; the point lies between
    /// joints j - 1 and j.
    pub joint: usize,
    /// Interpolation fraction from joint j - 1 (0) to joint j (1).
    pub t: f64,
    /// Rest y (mm).
    pub y: f64,
    /// Weight of this point's height in the mid-chord heave.
    pub w_heave: f64,
    /// Weight of this point's height in the slope dz/dy (1/mm).
    pub w_slope: f64,
}

/// One chord-wise section.
#[derive(Debug, Clone, PartialEq)]
pub struct Strip {
    /// Rest x of the section (mm).
    pub x: f64,
    /// Leading-edge rest y (mm).
    pub y_lead: f64,
    /// Chord: trailing minus leading y (mm).
    pub chord: f64,
    /// The chord points, by radial.
    pub points: Vec<Crossing>,
}

impl Strip {
    /// Mid-chord rest y (mm).
    pub(crate) fn y_mid(&self) -> f64 {
        self.y_lead + 0.5 * self.chord
    }
}

/// The strips of one skeleton (built once, never changed).
#[derive(Debug, Clone, PartialEq)]
pub struct Strips {
    /// Strip width dx (mm).
    pub width: f64,
    /// Strips with a chord, from root to tip.
    pub strips: Vec<Strip>,
}

impl Strips {
    /// Cuts `skel` into `n` strips of equal width; drops the ones fewer
    /// than two radials cross.
    pub fn new(skel: &Skeleton, n: usize) -> Result<Strips> {
        if n == 0 {
            return Err(Error::setting("strips", "at least one strip"));
        }
        crate::model::limits::check_count("strips", n, crate::model::limits::MAX_STRIPS)?;
        let radials = 1..=skel.radials();
        let x_lo = radials
            .clone()
            .map(|r| skel.rest_joint(r, 0).x)
            .fold(f64::INFINITY, f64::min);
        let x_hi = radials
            .clone()
            .flat_map(|r| skel.radial_joints(r).iter().map(|p| p.x))
            .fold(f64::NEG_INFINITY, f64::max);
        let width = (x_hi - x_lo) / n as f64;
        if width.is_nan() || width <= 0.0 {
            return Err(Error::setting(
                "strips",
                "the skeleton has no span-wise extent to cut into strips",
            ));
        }
        let mut strips = Vec::with_capacity(n);
        for i in 0..n {
            let x = x_lo + (i as f64 + 0.5) * width;
            let points: Vec<Crossing> = radials
                .clone()
                .filter_map(|r| crossing(skel, r, x))
                .collect();
            if let Some(strip) = fitted(x, points) {
                strips.push(strip);
            }
        }
        if strips.is_empty() {
            return Err(Error::setting(
                "strips",
                "no strip is crossed by two radials: the fin has no chord-wise section",
            ));
        }
        Ok(Strips { width, strips })
    }
}

/// The first segment of radial `r` whose rest x range holds `x`.
fn crossing(skel: &Skeleton, r: usize, x: f64) -> Option<Crossing> {
    let p = skel.radial_joints(r);
    (1..p.len()).find_map(|j| {
        let (a, b) = (p[j - 1], p[j]);
        if a.x == b.x || (x - a.x) * (x - b.x) > 0.0 {
            return None;
        }
        let t = (x - a.x) / (b.x - a.x);
        Some(Crossing {
            radial: r,
            joint: j,
            t,
            y: a.y + t * (b.y - a.y),
            w_heave: 0.0,
            w_slope: 0.0,
        })
    })
}

/// The strip through `points`, with its least-squares weights, if the
/// points span a chord.
fn fitted(x: f64, mut points: Vec<Crossing>) -> Option<Strip> {
    let m = points.len() as f64;
    let y_mean = points.iter().map(|c| c.y).sum::<f64>() / m;
    let syy: f64 = points.iter().map(|c| (c.y - y_mean).powi(2)).sum();
    let y_lead = points.iter().map(|c| c.y).fold(f64::INFINITY, f64::min);
    let y_trail = points.iter().map(|c| c.y).fold(f64::NEG_INFINITY, f64::max);
    let chord = y_trail - y_lead;
    if points.len() < 2 || chord.is_nan() || chord <= 0.0 || syy.is_nan() || syy <= 0.0 {
        return None;
    }
    let y_mid = y_lead + 0.5 * chord;
    for c in &mut points {
        c.w_slope = (c.y - y_mean) / syy;
        c.w_heave = 1.0 / m + c.w_slope * (y_mid - y_mean);
    }
    Some(Strip {
        x,
        y_lead,
        chord,
        points,
    })
}
