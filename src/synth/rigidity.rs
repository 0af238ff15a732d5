//! The synthetic rigidity example: a flat and a deformed CT scan of two
//! radials of the synthetic cownose skeleton (Russo et al. 2015, section
//! 4.1.1, figure 8, has the real pair; it is not published).
//!
//! The deformed scan poses the model's rigid segments and hinge joints with
//! every hinge at one angle, so `raygait rigidity` must recover that angle
//! to within the digitizing noise.

use crate::error::{Error, Result};
use crate::model::chain::Chain;
use crate::solvers::rng::SplitMix64;
use crate::synth::skeleton::{generate, SynthParams};
use nalgebra::{Point3, Vector3};

/// The command that remakes the shipped example pair.
pub(crate) const REMAKE: &str = "raygait rigidity synth --out data/rigidity";

/// Radials of the synthetic cownose skeleton in the example pair.
const SYNTH_RADIALS: [usize; 2] = [9, 17];

/// Hinge angle of every joint in the example's deformed scan (degrees):
/// theta_max + delta of the cownose Table 1 inputs, the fin flexed upward.
const SYNTH_HINGE_DEG: f64 = 1.95;

/// One synthetic scan: its file name, its header lines and its joints as
/// (radial, joint, position in mm), in file order.
#[derive(Debug, Clone, PartialEq)]
pub struct SynthScan {
    /// File name.
    pub name: String,
    /// Header lines (without the `# `).
    pub comments: Vec<String>,
    /// The digitized joints.
    pub joints: Vec<(usize, usize, Point3<f64>)>,
}

/// The synthetic example pair: the flat and the deformed scan of radials 9
/// and 17 of the synthetic cownose skeleton.
pub fn synth_pair() -> Result<[SynthScan; 2]> {
    let skel = generate(&SynthParams::cownose())?;
    let mut rng = SplitMix64(0x0C7_5CA4);
    let table = Vector3::new(0.0, 0.0, 35.0);
    let moved = Vector3::new(1.2, -0.8, 0.0);
    let noise = 0.1;
    let list = SYNTH_RADIALS
        .iter()
        .map(|r| r.to_string())
        .collect::<Vec<_>>()
        .join(" and ");
    let common = |what: &str| -> Vec<String> {
        vec![
            format!("SYNTHETIC {what} CT scan of cownose radials {list}: not CT data. Made by raygait"),
            "(src/synth/rigidity.rs, synth_pair) from the synthetic skeleton data/skeletons/legacy_cownose.csv"
                .into(),
            format!(
                "(generator preset cownose), with Gaussian digitizing noise of SD {noise} mm on every coordinate."
            ),
        ]
    };
    let mut flat = SynthScan {
        name: "cownose_flat.csv".into(),
        comments: common("flat"),
        joints: Vec::new(),
    };
    flat.comments
        .push("The rest joints of those radials at the scanner-table height z = 35 mm.".into());
    let mut deformed = SynthScan {
        name: "cownose_deformed.csv".into(),
        comments: common("deformed"),
        joints: Vec::new(),
    };
    deformed.comments.extend([
        format!("The model's rigid segments and hinge joints posed with every hinge at {SYNTH_HINGE_DEG} deg"),
        format!("(theta_s = s * {SYNTH_HINGE_DEG} deg: theta_max + delta of Table 1, the fin flexed upward),"),
        "the specimen moved by (1.2, -0.8, 0) mm on the table. `raygait rigidity` should recover".into(),
        "those angles to within the noise.".into(),
    ]);
    for scan in [&mut flat, &mut deformed] {
        scan.comments
            .push(format!("Remake byte for byte with: {REMAKE}"));
    }
    for &r in &SYNTH_RADIALS {
        let rest = skel.radial_joints(r);
        let chain = Chain::from_joints(rest).map_err(|s| {
            Error::setting(
                "rigidity synth",
                format!("radial {r}, segment {s} of the synthetic skeleton has zero length"),
            )
        })?;
        let theta: Vec<f64> = (1..=chain.segments())
            .map(|s| (s as f64 * SYNTH_HINGE_DEG).to_radians())
            .collect();
        let posed = chain.joints(&theta, 0.0);
        for (j, p) in rest.iter().enumerate() {
            let q = p.coords + table;
            let e = Vector3::new(rng.normal(), rng.normal(), rng.normal()) * noise;
            flat.joints.push((r, j, Point3::from(q + e)));
        }
        for (j, p) in posed.iter().enumerate() {
            let q = rest[0].coords + table + moved + p.coords;
            let e = Vector3::new(rng.normal(), rng.normal(), rng.normal()) * noise;
            deformed.joints.push((r, j, Point3::from(q + e)));
        }
    }
    Ok([flat, deformed])
}
