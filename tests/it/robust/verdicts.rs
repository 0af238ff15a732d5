//! No verdict is FEASIBLE over a NaN (issue 12, section 1): the region
//! verdict (simulate, swap, transplant, pareto, fit's feasibility) counts a
//! non-finite peak strain as over its limit.

use crate::common::{shipped, skeleton};
use raygait::model::regions::{Limits, RegionSet, Verdict};
use raygait::{evaluate, EvalOptions, Gait, Workspace};

#[test]
fn a_nan_or_infinite_peak_strain_is_never_a_feasible_verdict() {
    let skel = skeleton("cownose");
    let set = RegionSet::read(&shipped("data/regions/cownose.toml")).expect("regions");
    let limits = Limits::new(&skel, &set, 0.0).expect("limits");
    let mut ws = Workspace::uniform(&skel, 40, EvalOptions::default()).expect("ws");
    // A small, feasible gait: the control.
    evaluate(&skel, &mut ws, &Gait::from_degrees(0.2, 0.2, 0.2, 0.0, 0.0)).expect("eval");
    let peaks: Vec<f64> = (0..skel.links().len()).map(|l| ws.peak_strain(l)).collect();
    let from_ws = Verdict::new(&skel, &ws, &limits);
    assert!(from_ws.feasible, "the control gait is feasible");
    assert_eq!(
        Verdict::from_peaks(&skel, &peaks, &limits).expect("one per link"),
        from_ws
    );
    // One peak too few or too many is refused, not indexed past.
    for n in [peaks.len() - 1, peaks.len() + 1, 0] {
        let p = vec![0.0; n];
        let err = Verdict::from_peaks(&skel, &p, &limits).expect_err("wrong count");
        assert!(err.to_string().contains("one per link"), "{err}");
    }
    let other = skeleton("legacy_cownose");
    let err = Verdict::from_peaks(&other, &vec![0.0; other.links().len()], &limits)
        .expect_err("limits of another skeleton");
    assert!(err.to_string().contains("limits"), "{err}");
    for bad in [f64::NAN, f64::INFINITY, -f64::NAN] {
        for at in [0, peaks.len() / 2, peaks.len() - 1] {
            let mut p = peaks.clone();
            p[at] = bad;
            let v = Verdict::from_peaks(&skel, &p, &limits).expect("one per link");
            assert!(!v.feasible, "{bad} at link {at} is not feasible");
            let over: usize = v.regions.iter().map(|r| r.links_over).sum();
            assert_eq!(over, 1, "{bad} at link {at} counts as one link over");
            let region = &v.regions[limits.region_of[at]];
            assert!(
                region.peak_strain.is_some_and(|s| !s.is_finite()),
                "its region's peak is the non-finite one: {:?}",
                region.peak_strain
            );
        }
    }
}
