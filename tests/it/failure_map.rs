//! The strain map coloured by failure probability (issue 16, part 3): each
//! link's value against Phi((peak - mean) / SD) computed by hand, and the
//! figure and the flag.

use crate::common::{raygait, shipped, skeleton, temp_dir};
use raygait::model::gait::Gait;
use raygait::model::kinematics::{evaluate, EvalOptions, Workspace};
use raygait::model::regions::{Limits, RegionSet};
use raygait::plot::strainmap::{ColorBy, StrainMap};
use statrs::distribution::{ContinuousCDF, Normal};

#[test]
fn failure_probability_map_is_phi_of_each_links_standardized_peak() {
    let skel = skeleton("cownose");
    let set = RegionSet::read(&shipped("data/regions/cownose.toml")).expect("regions");
    let limits = Limits::new(&skel, &set, 1.0).expect("limits");
    let mut ws = Workspace::uniform(&skel, 60, EvalOptions::default()).expect("ws");
    evaluate(&skel, &mut ws, &Gait::from_degrees(2.0, 0.2, 0.2, 0.5, 0.0)).expect("evaluate");
    let map = StrainMap::new(
        &skel,
        &ws,
        Some((&set, &limits)),
        ColorBy::FailureProbability,
        "test",
    )
    .expect("map");
    assert_eq!(map.scale(), (0.0, 1.0));
    let values = map.values();
    assert_eq!(values.len(), skel.links().len());
    let (mut high, mut low) = (0, 0);
    for (l, &v) in values.iter().enumerate() {
        let reg = &set.regions[limits.region_of[l]];
        let z = (ws.peak_strain(l) - reg.mean) / reg.sd;
        let want = Normal::new(0.0, 1.0).unwrap().cdf(z);
        assert!((v - want).abs() < 1e-12, "link {l}: {v} against {want}");
        // Over its level-1 limit (mean - SD) exactly when above Phi(-1).
        let over = ws.peak_strain(l) > limits.link[l];
        assert_eq!(
            over,
            v > Normal::new(0.0, 1.0).unwrap().cdf(-1.0),
            "link {l}"
        );
        high += usize::from(v > 0.5);
        low += usize::from(v < 0.01);
    }
    // At 2 deg the tip is near its limits and the root far from them.
    assert!(
        high >= 1 && low >= values.len() / 2,
        "{high} high, {low} low"
    );
    let dir = temp_dir("failure-map");
    map.save(&dir.join("map")).expect("figure");
    let svg = std::fs::read_to_string(dir.join("map.svg")).expect("svg");
    assert!(svg.contains("P(link fails), 0 to 1") && svg.contains("the gait exact"));
    assert!(std::fs::metadata(dir.join("map.png")).expect("png").len() > 1000);
    let none = StrainMap::new(&skel, &ws, None, ColorBy::FailureProbability, "test");
    assert!(none
        .expect_err("needs regions")
        .to_string()
        .contains("region file"));
    assert_eq!(
        "failure-probability".parse::<ColorBy>().expect("parse"),
        ColorBy::FailureProbability
    );
    let from_toml: ColorBy = serde_json::from_str("\"failure-probability\"").expect("serde");
    assert_eq!(from_toml, ColorBy::FailureProbability);
}

#[test]
fn simulate_color_by_failure_probability_writes_the_map_and_needs_regions() {
    let dir = temp_dir("failure-map-cli");
    let base = dir.join("map");
    let base = base.to_str().expect("path");
    let mut args = vec![
        "simulate",
        "--skeleton",
        "data/skeletons/cownose.csv",
        "--theta-max",
        "1.45",
        "--nc",
        "0.2",
        "--ns",
        "0.2",
        "--delta",
        "0.5",
        "--plot",
        base,
        "--color-by",
        "failure-probability",
    ];
    let (code, _, err) = raygait(&args, None);
    assert_ne!(code, 0);
    assert!(
        err.contains("--regions") && !err.contains("panicked"),
        "{err}"
    );
    args.extend(["--regions", "data/regions/cownose.toml"]);
    let (code, _, err) = raygait(&args, None);
    assert_eq!(code, 0, "{err}");
    assert!(dir.join("map.png").is_file() && dir.join("map.svg").is_file());
}
