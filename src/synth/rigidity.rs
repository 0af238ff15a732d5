//! The synthetic rigidity example: a flat and a deformed CT scan of two
//! radials of the synthetic cownose skeleton (Russo et al. 2015, section
//! 4.1.1, figure 8, has the real pair; it is not published).
//!
//! The deformed scan poses the model's rigid segments and hinge joints with
//! every hinge at one angle, so `raygait rigidity` must recover that angle
//! to within the digitizing noise.

use crate::error::{Error, Result};
use crate::model::chain::Chain;
use crate::model::skeleton::JOINT_HEADER;
use crate::solvers::rng::SplitMix64;
use crate::synth::skeleton::{generate, SynthParams};
use nalgebra::Vector3;

/// The command that remakes the shipped example pair.
pub const REMAKE: &str = "raygait rigidity synth --out data/rigidity";

/// Radials of the synthetic cownose skeleton in the example pair.
const SYNTH_RADIALS: [usize; 2] = [9, 17];

/// Hinge angle of every joint in the example's deformed scan (degrees):
/// theta_max + delta of the cownose Table 1 inputs, the fin flexed upward.
const SYNTH_HINGE_DEG: f64 = 1.95;

/// The synthetic example pair: (file name, text) of the flat and the
/// deformed scan of radials 9 and 17 of the synthetic cownose skeleton.
pub fn synth_pair() -> Result<Vec<(String, String)>> {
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
    let common = |what: &str| -> String {
        [
            format!("SYNTHETIC {what} CT scan of cownose radials {list}: not CT data. Made by raygait"),
            "(src/synth/rigidity.rs, synth_pair) from the synthetic skeleton data/skeletons/legacy_cownose.csv"
                .into(),
            format!(
                "(generator preset cownose), with Gaussian digitizing noise of SD {noise} mm on every coordinate."
            ),
        ]
        .iter()
        .map(|l| format!("# {l}\n"))
        .collect()
    };
    let mut flat = common("flat");
    flat.push_str("# The rest joints of those radials at the scanner-table height z = 35 mm.\n");
    let mut deformed = common("deformed");
    deformed.push_str(&format!(
        "# The model's rigid segments and hinge joints posed with every hinge at {SYNTH_HINGE_DEG} deg\n# (theta_s = s * {SYNTH_HINGE_DEG} deg: theta_max + delta of Table 1, the fin flexed upward),\n# the specimen moved by (1.2, -0.8, 0) mm on the table. `raygait rigidity` should recover\n# those angles to within the noise.\n"
    ));
    for text in [&mut flat, &mut deformed] {
        text.push_str(&format!("# Remake byte for byte with: {REMAKE}\n"));
        text.push_str(JOINT_HEADER);
        text.push('\n');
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
            let q = q + e;
            flat.push_str(&format!("{r},{j},{:.3},{:.3},{:.3}\n", q.x, q.y, q.z));
        }
        for (j, p) in posed.iter().enumerate() {
            let q = rest[0].coords + table + moved + p.coords;
            let e = Vector3::new(rng.normal(), rng.normal(), rng.normal()) * noise;
            let q = q + e;
            deformed.push_str(&format!("{r},{j},{:.3},{:.3},{:.3}\n", q.x, q.y, q.z));
        }
    }
    Ok(vec![
        ("cownose_flat.csv".into(), flat),
        ("cownose_deformed.csv".into(), deformed),
    ])
}
