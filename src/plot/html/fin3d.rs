//! The data of the 3-D view: what the page's player needs to move the fin
//! (Russo et al. 2015, eqs. 4-6) and colour its cross-bracing (eq. 7).
//!
//! Per radial its root joint and its segments (L_rs mm, beta_rs rad); per
//! link its radials and joint, rest length, region and level-k limit; per
//! region its failure-strain law sampled as P(T <= strain) on a grid, so
//! the page looks the probability up instead of restating the laws.

use crate::model::gait::GaitDeg;
use crate::model::regions::{Limits, Region};
use crate::model::skeleton::Skeleton;
use serde::Serialize;

/// Points of each region's failure-probability table.
pub const CDF_POINTS: usize = 257;

/// The fin as the player reads it.
#[derive(Debug, Clone, Serialize)]
pub struct FinScene {
    /// R.
    pub radials: usize,
    /// S (the longest radial's segments), for Psi = 2 pi Ns / S.
    pub max_segments: usize,
    /// Per radial (1..R): the root joint (x, y) in mm.
    pub roots: Vec<[f64; 2]>,
    /// Per radial: per segment (1..n_r), L_rs (mm) and beta_rs (rad).
    pub segments: Vec<Vec<[f64; 2]>>,
    /// The cross-brace links.
    pub links: Vec<SceneLink>,
    /// The regions, when limits are given.
    pub regions: Vec<SceneRegion>,
    /// Chord (mm), for the view's scale.
    pub chord_mm: f64,
}

/// One link for the player.
#[derive(Debug, Clone, Serialize)]
pub struct SceneLink {
    /// Radial r (1-based): the link joins r and r+1.
    pub r: usize,
    /// Joint s (1-based).
    pub s: usize,
    /// Rest length (mm).
    pub rest: f64,
    /// Region index into [`FinScene::regions`] (absent without limits).
    pub region: Option<usize>,
    /// The level-k limit (fraction; absent without limits).
    pub limit: Option<f64>,
}

/// One region's failure-strain law as a table.
#[derive(Debug, Clone, Serialize)]
pub struct SceneRegion {
    /// Its name.
    pub name: String,
    /// The table's last strain (fraction); P(T <= strain) at
    /// `top * i / (CDF_POINTS - 1)`.
    pub top: f64,
    /// P(T <= strain) at each grid strain.
    pub cdf: Vec<f64>,
}

impl SceneRegion {
    fn new(region: &Region) -> SceneRegion {
        let law = region.law();
        let top = law
            .as_ref()
            .map_or(2.0 * region.mean, |l| l.quantile(1.0 - 1e-6))
            .max(region.mean)
            * 1.05;
        let cdf = (0..CDF_POINTS)
            .map(|i| {
                let strain = top * i as f64 / (CDF_POINTS - 1) as f64;
                law.as_ref().map_or(0.0, |l| l.failure_probability(strain))
            })
            .collect();
        SceneRegion {
            name: region.name.clone(),
            top,
            cdf,
        }
    }
}

impl FinScene {
    /// The scene of `skel`, with `limits` when given.
    pub fn new(skel: &Skeleton, limits: Option<&Limits>) -> FinScene {
        let roots = (1..=skel.radials())
            .map(|r| {
                let p = skel.rest_joint(r, 0);
                [p.x, p.y]
            })
            .collect();
        let segments = (1..=skel.radials())
            .map(|r| {
                (1..=skel.segments(r))
                    .map(|s| {
                        let (l, b) = skel.segment(r, s);
                        [l, b]
                    })
                    .collect()
            })
            .collect();
        let links = skel
            .links()
            .iter()
            .enumerate()
            .map(|(l, link)| SceneLink {
                r: link.radial,
                s: link.joint,
                rest: link.rest_length,
                region: limits.map(|lim| lim.region_of[l]),
                limit: limits.map(|lim| lim.link[l]),
            })
            .collect();
        let regions = limits.map_or_else(Vec::new, |lim| {
            lim.regions().regions.iter().map(SceneRegion::new).collect()
        });
        FinScene {
            radials: skel.radials(),
            max_segments: skel.max_segments(),
            roots,
            segments,
            links,
            regions,
            chord_mm: skel.chord(),
        }
    }
}

/// A gait for the player (degrees, cycles), with the text it shows.
#[derive(Debug, Clone, Serialize)]
pub struct SceneGait {
    /// The gait.
    #[serde(flatten)]
    pub gait: GaitDeg,
    /// What the view says it shows.
    pub label: String,
}

impl SceneGait {
    /// `gait`, labelled `what`.
    pub fn new(gait: GaitDeg, what: &str) -> SceneGait {
        SceneGait {
            label: format!(
                "{what}: theta_max {:.3} deg, Nc {:.3}, Ns {:.3}, delta {:.3} deg, phase {:.3} cycles",
                gait.theta_max_deg, gait.nc, gait.ns, gait.delta_deg, gait.phase
            ),
            gait,
        }
    }
}
