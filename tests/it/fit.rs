//! The gait fit: exactness of its model and derivatives, recovery of known
//! gaits, strain limits, robust losses, masking, identifiability, the CLI.

use crate::common::{chains, raygait, shipped, skeleton, temp_dir};
use raygait::analysis::fit::{
    fit_track, gait_of, margin_skeleton, Constraint, FitOutcome, FitSettings, FitStatus, Loss,
    TrackModel, BACKOFF, BINDING_TOL, NX,
};
use raygait::io::track::parse_tidy;
use raygait::model::kinematics::{evaluate, EvalOptions, Stations, Workspace};
use raygait::model::regions::{Limits, RegionSet, Verdict};
use raygait::model::skeleton::Skeleton;
use raygait::model::track::Track;
use raygait::solvers::rng::SplitMix64;
use raygait::synth::track::{synth_track, TrackSynth, DEFAULT_STATIONS};
use raygait::Gait;
use std::path::Path;

struct Truth {
    theta_max_deg: f64,
    nc: f64,
    ns: f64,
    delta_deg: f64,
    phase: f64,
    period_s: f64,
}

const COWNOSE: Truth = Truth {
    theta_max_deg: 1.45,
    nc: 0.2,
    ns: 0.2,
    delta_deg: 0.5,
    phase: 0.7,
    period_s: 1.0,
};

const ATLANTIC: Truth = Truth {
    theta_max_deg: 2.2,
    nc: 1.2,
    ns: 0.0,
    delta_deg: 2.0,
    phase: 0.45,
    period_s: 0.5,
};

fn gait(t: &Truth) -> Gait {
    Gait::from_degrees(t.theta_max_deg, t.nc, t.ns, t.delta_deg, t.phase)
}

fn synth(skel: &Skeleton, t: &Truth, frames: usize, cycles: f64, noise: f64, seed: u64) -> Track {
    let p = TrackSynth {
        gait: gait(t),
        period_s: t.period_s,
        stations: DEFAULT_STATIONS.to_vec(),
        frames,
        cycles,
        noise,
        seed,
    };
    synth_track(skel, &p)
        .expect("synthetic track")
        .to_track(Path::new("synthetic"))
}

fn fit(skel: &Skeleton, track: &Track, s: &FitSettings) -> FitOutcome {
    fit_track(skel, track, None, s).unwrap_or_else(|e| panic!("{e}"))
}

fn period_given(t: f64) -> FitSettings {
    let mut s = FitSettings::default();
    s.fix.period_s = Some(t);
    s
}

/// Circular distance of two phases (cycles).
fn phase_gap(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(1.0);
    d.min(1.0 - d)
}

fn assert_close(o: &FitOutcome, t: &Truth, tol: [f64; 6], what: &str) {
    let f = &o.report.fit;
    let got = [
        f.theta_max_deg,
        f.nc,
        f.ns,
        f.delta_deg,
        0.0,
        f.period_s / t.period_s,
    ];
    let want = [t.theta_max_deg, t.nc, t.ns, t.delta_deg, 0.0, 1.0];
    for j in [0, 1, 2, 3, 5] {
        assert!(
            (got[j] - want[j]).abs() <= tol[j],
            "{what}: unknown {j}: {} vs {} (tol {}): {:?}",
            got[j],
            want[j],
            tol[j],
            f
        );
    }
    assert!(
        phase_gap(f.phase, t.phase) <= tol[4],
        "{what}: phase {} vs {}",
        f.phase,
        t.phase
    );
}

#[test]
fn margin_skeleton_gives_bit_identical_station_displacement() {
    let mut rng = SplitMix64(11);
    for name in ["cownose", "atlantic"] {
        let skel = skeleton(name);
        for _ in 0..3 {
            let c: Vec<f64> = (0..5).map(|_| rng.uniform()).chain([0.0, 1.0]).collect();
            let margin = margin_skeleton(&skel, &c).expect("margin skeleton");
            assert_eq!(margin.radials(), skel.radials());
            assert_eq!(margin.max_segments(), skel.max_segments());
            assert!(margin.links().len() < skel.links().len());
            let st = Stations::new(&skel, &c).expect("stations");
            let g = Gait::from_degrees(
                rng.range(0.5, 3.0),
                rng.range(0.0, 2.0),
                rng.range(-0.5, 0.5),
                rng.range(-2.0, 2.0),
                rng.uniform(),
            );
            let opts = EvalOptions {
                derivatives: true,
                record: false,
            };
            let mut a = Workspace::uniform(&skel, 17, opts).expect("ws");
            let mut b = Workspace::uniform(&margin, 17, opts).expect("ws");
            evaluate(&skel, &mut a, &g).expect("full");
            evaluate(&margin, &mut b, &g).expect("margin");
            for k in 0..17 {
                for (i, ci) in c.iter().enumerate() {
                    assert_eq!(st.z(&a, k, i), st.z(&b, k, i), "{name} station {ci}");
                    assert_eq!(st.z_gradient(&a, k, i), st.z_gradient(&b, k, i));
                }
            }
        }
    }
}

#[test]
fn residual_jacobian_matches_finite_differences_including_the_period() {
    let skel = skeleton("cownose");
    let truth = Truth {
        period_s: 0.8,
        ..COWNOSE
    };
    let track = synth(&skel, &truth, 45, 3.0, 0.01, 5);
    let mut model = TrackModel::new(&skel, &track, false).expect("model");
    let n = model.len();
    let mut rng = SplitMix64(3);
    for _ in 0..3 {
        let x: [f64; NX] = [
            rng.range(1.0, 2.5).to_radians(),
            rng.range(0.0, 1.5),
            rng.range(-0.4, 0.4),
            rng.range(-1.0, 1.0).to_radians(),
            rng.uniform(),
            rng.range(0.7, 0.9),
        ];
        let mut r = vec![0.0; n];
        let mut jac = vec![0.0; n * NX];
        model.eval(&x, &mut r, Some(&mut jac)).expect("eval");
        let h = [1e-7, 1e-6, 1e-6, 1e-7, 1e-6, 1e-6];
        for j in 0..NX {
            let (mut xp, mut xm) = (x, x);
            xp[j] += h[j];
            xm[j] -= h[j];
            let (mut rp, mut rm) = (vec![0.0; n], vec![0.0; n]);
            model.eval(&xp, &mut rp, None).expect("eval");
            model.eval(&xm, &mut rm, None).expect("eval");
            let scale = (0..n).map(|i| jac[i * NX + j].abs()).fold(0.0, f64::max);
            for i in 0..n {
                let fd = (rp[i] - rm[i]) / (2.0 * h[j]);
                let an = jac[i * NX + j];
                assert!(
                    (fd - an).abs() <= 1e-5 * scale + 1e-9,
                    "d r_{i} / d x_{j}: finite difference {fd} vs exact {an}"
                );
            }
        }
    }
}

#[test]
fn noise_free_tracks_are_recovered_to_solver_precision() {
    let skel = skeleton("cownose");
    let t = synth(&skel, &COWNOSE, 60, 2.0, 0.0, 1);
    let o = fit(&skel, &t, &FitSettings::default());
    assert_eq!(o.report.fit.status, FitStatus::Converged);
    assert_close(
        &o,
        &COWNOSE,
        [1e-5, 1e-5, 1e-5, 1e-5, 1e-6, 1e-7],
        "cownose, exact",
    );
    assert!(o.report.fit.nrmse < 1e-7, "{}", o.report.fit.nrmse);
    let skel = skeleton("atlantic");
    let t = synth(&skel, &ATLANTIC, 60, 1.0, 0.0, 1);
    let o = fit(&skel, &t, &period_given(0.5));
    assert_eq!(o.report.fit.status, FitStatus::Converged);
    assert_close(
        &o,
        &ATLANTIC,
        [1e-5, 1e-5, 1e-5, 1e-5, 1e-6, 0.0],
        "atlantic, exact",
    );
}

/// Stated tolerances for noisy recovery: theta_max and delta 0.05 deg,
/// Nc 0.05, Ns 0.1, phase 0.02 cycles, period 0.5%.
const NOISY_TOL: [f64; 6] = [0.05, 0.05, 0.1, 0.05, 0.02, 0.005];

#[test]
fn noisy_tracks_over_several_cycles_recover_the_gait_from_a_phase_offset() {
    let skel = skeleton("cownose");
    let t = synth(&skel, &COWNOSE, 120, 3.0, 0.02, 21);
    let o = fit(&skel, &t, &FitSettings::default());
    assert_eq!(o.report.fit.status, FitStatus::Converged);
    assert_close(&o, &COWNOSE, NOISY_TOL, "cownose, 2% noise, period fitted");
    let nrmse = o.report.fit.nrmse;
    assert!(
        (nrmse - 0.02).abs() < 0.003,
        "nrmse {nrmse} is about the noise level"
    );
    let skel = skeleton("atlantic");
    let t = synth(&skel, &ATLANTIC, 90, 3.0, 0.04, 22);
    let o = fit(&skel, &t, &FitSettings::default());
    assert_eq!(o.report.fit.status, FitStatus::Converged);
    assert_close(
        &o,
        &ATLANTIC,
        NOISY_TOL,
        "atlantic, 4% noise, period fitted",
    );
    for phase in [0.05, 0.5, 0.95] {
        let truth = Truth { phase, ..ATLANTIC };
        let t = synth(&skel, &truth, 50, 1.0, 0.02, 23);
        let o = fit(&skel, &t, &period_given(0.5));
        assert_close(
            &o,
            &truth,
            NOISY_TOL,
            &format!("atlantic from phase {phase}"),
        );
    }
}

#[test]
fn confidence_intervals_cover_the_truth_about_95_percent_of_the_time() {
    let skel = skeleton("cownose");
    let truth = Truth {
        phase: 0.3,
        ..COWNOSE
    };
    let runs = 20;
    let mut covered = [0; 5];
    for seed in 0..runs {
        let t = synth(&skel, &truth, 40, 1.0, 0.03, 100 + seed);
        let o = fit(&skel, &t, &period_given(1.0));
        let ci = &o.report.fit.ci95;
        let want = [
            (ci.theta_max_deg, truth.theta_max_deg),
            (ci.nc, truth.nc),
            (ci.ns, truth.ns),
            (ci.delta_deg, truth.delta_deg),
            (ci.phase, truth.phase),
        ];
        for (j, (iv, w)) in want.iter().enumerate() {
            let [lo, hi] = iv.expect("identified");
            // The phase interval is around the wrapped phase.
            let w = if j == 4 {
                w + ((lo + hi) / 2.0 - w).round()
            } else {
                *w
            };
            if lo <= w && w <= hi {
                covered[j] += 1;
            }
        }
    }
    // Binomial(20, 0.95): 15 or fewer happens with probability < 0.3%.
    for (j, c) in covered.iter().enumerate() {
        assert!(
            *c >= 16,
            "unknown {j}: the 95% interval covered the truth {c} of {runs} times"
        );
    }
}

fn cost(model: &mut TrackModel, x: &[f64; NX]) -> f64 {
    let mut r = vec![0.0; model.len()];
    model.eval(x, &mut r, None).expect("eval");
    0.5 * r.iter().map(|v| v * v).sum::<f64>()
}

fn unknowns(o: &FitOutcome) -> [f64; NX] {
    let g = o.gait;
    [g.theta_max, g.nc, g.ns, g.delta, g.phase, o.period_s]
}

#[test]
fn the_fit_is_a_minimum_along_every_axis_by_brute_force() {
    let skel = skeleton("cownose");
    let t = synth(&skel, &COWNOSE, 80, 2.0, 0.02, 31);
    let o = fit(&skel, &t, &FitSettings::default());
    let x = unknowns(&o);
    let mut model = TrackModel::new(&skel, &t, false).expect("model");
    let best = cost(&mut model, &x);
    assert!((best - o.report.fit.cost).abs() <= 1e-12 * best);
    // Whole default range of each unknown, and a fine scan close by.
    let ranges = [
        (0.0, 10f64.to_radians()),
        (0.0, 2.5),
        (-1.0, 1.0),
        (-10f64.to_radians(), 10f64.to_radians()),
        (0.0, 1.0),
        (0.5 * x[5], 2.0 * x[5]),
    ];
    for (j, &(lo, hi)) in ranges.iter().enumerate() {
        let near = 1e-3 * (hi - lo);
        let scan = (0..=200)
            .map(|k| lo + (hi - lo) * k as f64 / 200.0)
            .chain((0..=40).map(|k| x[j] - near + 2.0 * near * k as f64 / 40.0));
        for v in scan {
            let mut y = x;
            y[j] = v;
            let c = cost(&mut model, &y);
            assert!(
                c >= best * (1.0 - 1e-9),
                "unknown {j} = {v}: cost {c} below the fit's {best}"
            );
        }
    }
}

#[test]
fn fixed_unknowns_stay_fixed_and_bounds_hold() {
    let skel = skeleton("cownose");
    let t = synth(&skel, &COWNOSE, 60, 2.0, 0.02, 41);
    let mut s = period_given(1.0);
    s.fix.ns = Some(0.2);
    s.fix.delta_deg = Some(0.5);
    let o = fit(&skel, &t, &s);
    let f = &o.report.fit;
    assert_eq!((f.ns, f.period_s), (0.2, 1.0));
    assert!((f.delta_deg - 0.5).abs() < 1e-12);
    assert!(f.ci95.ns.is_none() && f.ci95.delta_deg.is_none() && f.ci95.period_s.is_none());
    assert_eq!(o.report.fixed, vec!["ns", "delta_deg", "period_s"]);
    assert_eq!(f.correlation.names, vec!["theta_max_deg", "nc", "phase"]);
    for (a, row) in f.correlation.matrix.iter().enumerate() {
        assert!((row[a] - 1.0).abs() < 1e-12);
        for (b, v) in row.iter().enumerate() {
            assert!((v - f.correlation.matrix[b][a]).abs() < 1e-12 && v.abs() <= 1.0 + 1e-12);
        }
    }
    let mut s = period_given(1.0);
    s.bounds.nc = Some([0.5, 1.0]);
    let o = fit(&skel, &t, &s);
    assert!(
        (o.report.fit.nc - 0.5).abs() < 1e-9,
        "nc {}",
        o.report.fit.nc
    );
    assert!(
        o.report
            .warnings
            .iter()
            .any(|w| w.contains("nc = 0.500000 sits at its lower bound")),
        "{:?}",
        o.report.warnings
    );
    let mut s = period_given(1.0);
    s.bounds.nc = Some([1.0, 0.5]);
    assert!(fit_track(&skel, &t, None, &s).is_err(), "inverted bounds");
    s.bounds.nc = None;
    s.fix.nc = Some(0.2);
    s.bounds.nc = Some([0.0, 1.0]);
    assert!(fit_track(&skel, &t, None, &s).is_err(), "fixed and bounded");
}

#[test]
fn a_track_too_short_for_the_period_asks_for_it() {
    let skel = skeleton("cownose");
    let t = synth(&skel, &COWNOSE, 40, 1.0, 0.01, 1);
    let e = fit_track(&skel, &t, None, &FitSettings::default()).expect_err("1 cycle");
    assert!(e.to_string().contains("--period"), "{e}");
}

#[test]
fn not_converging_is_a_status_not_an_error() {
    let skel = skeleton("atlantic");
    let t = synth(&skel, &ATLANTIC, 60, 1.0, 0.02, 2);
    let mut s = period_given(0.5);
    s.max_iters = 1;
    s.starts = 1;
    let o = fit(&skel, &t, &s);
    assert_eq!(o.report.fit.status, FitStatus::MaxIterations);
    assert_eq!(o.report.fit.iterations, 1);
}

#[test]
fn constrained_fit_stays_within_every_link_limit_and_names_the_binding_region() {
    // The cownose skeleton driven by the Atlantic inputs breaks its limits
    // (the paper's swap experiment).
    let skel = skeleton("cownose");
    let set = RegionSet::read(&shipped("data/regions/cownose.toml")).expect("regions");
    let limits = Limits::new(&skel, &set, 0.0).expect("limits");
    let truth = Truth {
        phase: 0.3,
        ..ATLANTIC
    };
    let t = synth(&skel, &truth, 60, 2.0, 0.01, 51);
    let c = Constraint { limits: &limits };
    let o = fit_track(&skel, &t, Some(c), &period_given(0.5)).expect("fit");
    let r = &o.report;
    let unc = r
        .unconstrained
        .as_ref()
        .expect("unconstrained fit reported");
    assert_eq!(unc.feasible, Some(false));
    assert!(
        (unc.theta_max_deg - 2.2).abs() < 0.05,
        "the unconstrained fit is the truth"
    );
    assert_eq!(r.fit.feasible, Some(true));
    assert_eq!(r.fit.status, FitStatus::Converged);
    assert!(!r.fit.active_regions.is_empty());
    // Independent check: a fresh evaluation of the returned gait.
    let check = |samples: usize| {
        let mut ws = Workspace::uniform(&skel, samples, EvalOptions::default()).expect("ws");
        let g = Gait {
            phase: 0.0,
            ..o.gait
        };
        evaluate(&skel, &mut ws, &g).expect("evaluate");
        ws
    };
    let ws = check(100);
    for (l, lim) in limits.link.iter().enumerate() {
        assert!(
            ws.peak_strain(l) <= *lim,
            "link {l}: {} over {lim}",
            ws.peak_strain(l)
        );
    }
    let fine = check(1000);
    for (l, lim) in limits.link.iter().enumerate() {
        assert!(
            fine.peak_strain(l) <= lim * 1.005,
            "link {l} between samples"
        );
    }
    let v = Verdict::new(&skel, &ws, &limits);
    assert!(v.feasible);
    for name in &r.fit.active_regions {
        let reg = v.regions.iter().find(|g| &g.name == name).expect("region");
        assert!(reg.margin.expect("links") <= BINDING_TOL, "{name} binds");
    }
    let tight = v
        .regions
        .iter()
        .filter_map(|g| g.margin.map(|m| m / g.limit))
        .fold(f64::INFINITY, f64::min);
    assert!(
        tight <= 2e-3,
        "some region is at its limit: relative margin {tight}"
    );
    // Brute force: along theta_max and delta (the others at the returned
    // gait), and at random gaits close by, no gait within every limit
    // (backed off by BACKOFF, as the solver keeps them) fits better.
    let x = unknowns(&o);
    let mut model = TrackModel::new(&skel, &t, false).expect("model");
    let best = cost(&mut model, &x);
    let mut ws = Workspace::uniform(&skel, 100, EvalOptions::default()).expect("ws");
    let mut within = |y: &[f64; NX]| {
        let g = Gait {
            phase: 0.0,
            ..gait_of(y)
        };
        evaluate(&skel, &mut ws, &g).expect("evaluate");
        (0..limits.link.len()).all(|l| ws.peak_strain(l) <= limits.link[l] * (1.0 - BACKOFF))
    };
    let mut tried = Vec::new();
    for j in [0, 3] {
        for k in 0..=60 {
            let mut y = x;
            y[j] = x[j] * (0.8 + 0.4 * k as f64 / 60.0);
            tried.push(y);
        }
    }
    let mut rng = SplitMix64(52);
    let scale = [1f64.to_radians(), 0.5, 0.5, 1f64.to_radians(), 0.1];
    for radius in [0.1, 0.01] {
        for _ in 0..150 {
            let mut y = x;
            for (j, s) in scale.iter().enumerate() {
                y[j] += radius * s * rng.range(-1.0, 1.0);
            }
            tried.push(y);
        }
    }
    let mut feasible = 0;
    for y in &tried {
        if within(y) {
            feasible += 1;
            let c = cost(&mut model, y);
            assert!(
                c >= best * (1.0 - 1e-9),
                "{y:?}: feasible cost {c} < {best}"
            );
        }
    }
    assert!(
        feasible > 100,
        "the scan met the limits often enough: {feasible}"
    );
}

#[test]
fn robust_losses_recover_the_gait_despite_gross_outliers() {
    let skel = skeleton("cownose");
    let mut t = synth(&skel, &COWNOSE, 80, 2.0, 0.01, 61);
    let mut rng = SplitMix64(62);
    let mut hit = 0;
    for s in t.samples.iter_mut() {
        if rng.uniform() < 0.05 {
            s.z_mm += 90.0 * if rng.uniform() < 0.5 { 1.0 } else { -1.0 };
            hit += 1;
        }
    }
    assert!(hit > 10);
    let ls = fit(&skel, &t, &period_given(1.0));
    let err = |o: &FitOutcome| {
        let f = &o.report.fit;
        (f.theta_max_deg - 1.45).abs() / 0.05
            + (f.nc - 0.2).abs() / 0.05
            + (f.delta_deg - 0.5).abs() / 0.05
    };
    for loss in [Loss::Huber, Loss::SoftL1] {
        let mut s = period_given(1.0);
        s.loss = loss;
        let o = fit(&skel, &t, &s);
        assert_close(&o, &COWNOSE, NOISY_TOL, &format!("{loss:?} with outliers"));
        assert!(o.report.loss_scale_mm.is_some_and(|c| c > 0.0 && c < 10.0));
        assert!(
            err(&o) * 3.0 < err(&ls),
            "{loss:?} error {} vs least squares {}",
            err(&o),
            err(&ls)
        );
    }
}

#[test]
fn likelihood_weights_discount_low_confidence_samples() {
    let skel = skeleton("cownose");
    let mut t = synth(&skel, &COWNOSE, 80, 2.0, 0.01, 71);
    t.has_likelihood = true;
    let mut rng = SplitMix64(72);
    for s in t.samples.iter_mut() {
        if rng.uniform() < 0.08 {
            s.z_mm += 70.0;
            s.likelihood = 0.001;
        }
    }
    let plain = fit(&skel, &t, &period_given(1.0));
    let mut s = period_given(1.0);
    s.likelihood_weights = true;
    let weighted = fit(&skel, &t, &s);
    assert_close(&weighted, &COWNOSE, NOISY_TOL, "likelihood-weighted");
    let gap = |o: &FitOutcome| {
        (o.report.fit.theta_max_deg - 1.45).abs() + (o.report.fit.delta_deg - 0.5).abs()
    };
    assert!(
        gap(&weighted) * 3.0 < gap(&plain),
        "{} vs {}",
        gap(&weighted),
        gap(&plain)
    );
    let mut untagged = t.clone();
    untagged.has_likelihood = false;
    assert!(
        fit_track(&skel, &untagged, None, &s).is_err(),
        "no likelihoods to weight by"
    );
}

#[test]
fn masked_samples_change_nothing_but_the_count() {
    let skel = skeleton("cownose");
    let p = TrackSynth {
        gait: gait(&COWNOSE),
        period_s: 1.0,
        stations: DEFAULT_STATIONS.to_vec(),
        frames: 40,
        cycles: 1.0,
        noise: 0.02,
        seed: 81,
    };
    let text = raygait::io::track::tidy_csv(&synth_track(&skel, &p).expect("synth"), &[]);
    let mut blanked = String::new();
    let mut dropped = String::new();
    for (i, line) in text.lines().enumerate() {
        if i > 0 && i % 7 == 0 {
            let (head, _) = line.rsplit_once(',').expect("row");
            let z = if i % 2 == 0 { "" } else { "NaN" };
            blanked.push_str(&format!("{head},{z}\n"));
        } else {
            blanked.push_str(line);
            blanked.push('\n');
            dropped.push_str(line);
            dropped.push('\n');
        }
    }
    let a = parse_tidy(&blanked, Path::new("blanked.csv")).expect("blanked");
    let b = parse_tidy(&dropped, Path::new("dropped.csv")).expect("dropped");
    assert_eq!(a.times, b.times, "no whole frame was dropped");
    assert!(a.masked_total() > 20);
    let (fa, fb) = (
        fit(&skel, &a, &period_given(1.0)),
        fit(&skel, &b, &period_given(1.0)),
    );
    assert_eq!(fa.gait, fb.gait);
    assert_eq!(fa.report.track.masked, a.masked_total());
    assert_eq!(fb.report.track.masked, 0);
}

#[test]
fn an_unidentifiable_unknown_gets_a_null_interval_and_a_warning() {
    // One segment per radial: S = 1, so Ns only shifts every radial's phase
    // like the phase offset does. The two are exactly confounded.
    let radials: Vec<Vec<(f64, f64)>> = (0..10)
        .map(|r| {
            let y = 10.0 * r as f64;
            vec![(0.0, y), (60.0, y + 4.0)]
        })
        .collect();
    let refs: Vec<&[(f64, f64)]> = radials.iter().map(|c| c.as_slice()).collect();
    let skel = chains(&refs);
    assert_eq!(skel.max_segments(), 1);
    let truth = Truth {
        theta_max_deg: 8.0,
        nc: 0.5,
        ns: 0.1,
        delta_deg: 2.0,
        phase: 0.2,
        period_s: 1.0,
    };
    let t = synth(&skel, &truth, 40, 1.0, 0.01, 91);
    let o = fit(&skel, &t, &period_given(1.0));
    let f = &o.report.fit;
    assert!(
        f.ci95.ns.is_none() && f.ci95.phase.is_none(),
        "{:?}",
        f.ci95
    );
    assert!(f.ci95.theta_max_deg.is_some() && f.ci95.nc.is_some());
    for name in ["ns", "phase"] {
        assert!(
            o.report
                .warnings
                .iter()
                .any(|w| w.starts_with(&format!("{name} is not identified"))),
            "{name}: {:?}",
            o.report.warnings
        );
    }
    assert!(!f.correlation.names.contains(&"ns".to_string()));
}

#[test]
fn a_skeleton_that_barely_responds_to_ns_is_warned_about() {
    // Two segments per radial, the second 1% of the first: Ns moves the
    // first segment's phase (like the phase offset) and otherwise only the
    // tiny second segment.
    let radials: Vec<Vec<(f64, f64)>> = (0..10)
        .map(|r| {
            let y = 10.0 * r as f64;
            vec![(0.0, y), (60.0, y + 4.0), (60.6, y + 4.04)]
        })
        .collect();
    let refs: Vec<&[(f64, f64)]> = radials.iter().map(|c| c.as_slice()).collect();
    let skel = chains(&refs);
    let truth = Truth {
        theta_max_deg: 6.0,
        nc: 0.5,
        ns: 0.1,
        delta_deg: 1.0,
        phase: 0.2,
        period_s: 1.0,
    };
    let t = synth(&skel, &truth, 40, 1.0, 0.01, 92);
    let o = fit(&skel, &t, &period_given(1.0));
    assert!(
        o.report
            .warnings
            .iter()
            .any(|w| w.starts_with("ns is poorly identified")),
        "{:?}",
        o.report.warnings
    );
    for clear in ["nc", "delta_deg"] {
        assert!(
            !o.report
                .warnings
                .iter()
                .any(|w| w.starts_with(&format!("{clear} is"))),
            "{clear}: {:?}",
            o.report.warnings
        );
    }
    let n = o.report.warnings.len();
    let mut w = o.report.warnings.clone();
    w.dedup();
    assert_eq!(w.len(), n, "each warning once");
}

#[test]
fn fit_json_carries_the_contract_keys_and_the_plot_is_written() {
    let dir = temp_dir("fit-json");
    let plot = dir.join("fit.png");
    let (code, out, err) = raygait(
        &[
            "fit",
            "--skeleton",
            "data/skeletons/cownose.csv",
            "--track",
            "data/tracks/cownose.csv",
            "--regions",
            "data/regions/cownose.toml",
            "--level",
            "0",
            "--json",
            "--plot",
            plot.to_str().expect("path"),
        ],
        None,
    );
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).expect("one JSON object");
    for key in [
        "theta_max_deg",
        "nc",
        "ns",
        "delta_deg",
        "phase",
        "period_s",
        "nrmse",
        "status",
        "feasible",
        "active_regions",
        "ci95",
        "correlation",
        "unconstrained",
        "warnings",
    ] {
        assert!(v.get(key).is_some(), "key {key} missing: {out}");
    }
    assert_eq!(v["status"], "converged");
    assert_eq!(v["feasible"], true);
    assert!(v["active_regions"].is_array());
    let ci = &v["ci95"]["theta_max_deg"];
    let (lo, hi) = (ci[0].as_f64().expect("lo"), ci[1].as_f64().expect("hi"));
    let th = v["theta_max_deg"].as_f64().expect("theta");
    assert!(
        lo < th && th < hi && hi - lo < 0.1,
        "degrees: {lo} {th} {hi}"
    );
    assert_eq!(
        v["correlation"]["names"].as_array().expect("names").len(),
        6
    );
    assert_eq!(
        v["correlation"]["matrix"].as_array().expect("rows").len(),
        6
    );
    assert!(v["nrmse"].as_f64().expect("nrmse") < 0.03);
    assert!(dir.join("fit.png").is_file() && dir.join("fit.svg").is_file());
}

#[test]
fn fit_cli_takes_deeplabcut_flags_and_strict_exits_3() {
    let base = [
        "fit",
        "--skeleton",
        "data/skeletons/cownose.csv",
        "--track",
        "data/tracks/dlc_example.csv",
        "--json",
    ];
    let mut flags = base.to_vec();
    flags.extend([
        "--dlc-map",
        "edge1=0.0833,edge2=0.25,edge3=0.4167,edge4=0.5833,edge5=0.75,edge6=0.9167",
        "--px-per-mm",
        "2",
        "--fps",
        "30",
        "--zero-px",
        "400",
        "--vertical",
        "-y",
    ]);
    let (code, a, err) = raygait(&flags, None);
    assert_eq!(code, 0, "{err}");
    let mut side = base.to_vec();
    side.extend(["--dlc-config", "data/tracks/dlc_example.toml"]);
    let (code, b, err) = raygait(&side, None);
    assert_eq!(code, 0, "{err}");
    assert_eq!(a, b, "flags and sidecar read the same track");
    let v: serde_json::Value = serde_json::from_str(&a).expect("json");
    assert!((v["theta_max_deg"].as_f64().expect("theta") - 1.45).abs() < 0.05);
    assert!(v["track"]["masked"].as_u64().expect("masked") > 0);
    let mut strict = side.clone();
    strict.extend(["--max-iters", "1", "--strict"]);
    let (code, out, _) = raygait(&strict, None);
    assert_eq!(code, 3, "{out}");
    let (code, _, err) = raygait(
        &[
            "fit",
            "--skeleton",
            "data/skeletons/cownose.csv",
            "--track",
            "tests/data/bad/track_text_in_z.csv",
        ],
        None,
    );
    assert_eq!(code, 1);
    assert!(err.contains("track_text_in_z.csv:5:"), "{err}");
}

#[test]
fn fit_problem_files_run_and_write_their_outputs() {
    let dir = temp_dir("fit-problem");
    for name in ["fit_cownose", "fit_atlantic", "fit_dlc_example"] {
        let text =
            std::fs::read_to_string(shipped(&format!("problems/{name}.toml"))).expect("problem");
        let text = text.replace("../", &format!("{}/", shipped("").display()));
        let out = dir.join(name);
        let text = text
            .lines()
            .filter(|l| !l.starts_with("output_dir"))
            .collect::<Vec<_>>()
            .join("\n");
        let p = dir.join(format!("{name}.toml"));
        std::fs::write(&p, format!("output_dir = \"{}\"\n{text}\n", out.display())).expect("write");
        let (code, stdout, err) = raygait(&["run", p.to_str().expect("path")], None);
        assert_eq!(code, 0, "{name}: {err}");
        assert!(stdout.contains("status converged"), "{name}: {stdout}");
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("fit.json")).expect("fit.json"))
                .expect("json");
        assert!(json["nrmse"].as_f64().is_some());
        assert!(out.join("fit.png").is_file());
    }
}

#[test]
fn multi_start_finds_random_gaits_on_both_skeletons() {
    // Without noise the cost is zero only at the truth: any other end is a
    // local minimum the screen let through. With 4% noise the stated
    // tolerances hold.
    let mut rng = SplitMix64(2024);
    for name in ["cownose", "atlantic"] {
        let skel = skeleton(name);
        for k in 0..16 {
            let truth = Truth {
                theta_max_deg: rng.range(1.0, 2.5),
                nc: rng.range(0.0, 2.0),
                ns: rng.range(-0.4, 0.4),
                delta_deg: rng.range(-1.0, 2.0),
                phase: rng.uniform(),
                period_s: 1.0,
            };
            let (noise, tol) = if k % 2 == 0 {
                (0.0, [1e-4, 1e-4, 1e-4, 1e-4, 1e-5, 0.0])
            } else {
                (0.04, [0.15, 0.15, 0.3, 0.15, 0.05, 0.0])
            };
            let t = synth(&skel, &truth, 30, 1.0, noise, k);
            let o = fit(&skel, &t, &period_given(1.0));
            let what = format!(
                "{name}, noise {noise}: theta {:.3} nc {:.3} ns {:.3} delta {:.3} phase {:.3}",
                truth.theta_max_deg, truth.nc, truth.ns, truth.delta_deg, truth.phase
            );
            assert_close(&o, &truth, tol, &what);
        }
    }
}

/// `fit` shows a spinner of its solver steps on a terminal (a pseudo
/// terminal made by util-linux `script`), and nothing of it when stderr is
/// a pipe, so logs and scripts stay clean.
#[test]
fn fit_spins_on_a_terminal_and_stays_quiet_in_a_pipe() {
    let sk = shipped("data/skeletons/cownose.csv");
    let tr = shipped("data/tracks/cownose.csv");
    let args = [
        "fit",
        "--skeleton",
        sk.to_str().unwrap(),
        "--track",
        tr.to_str().unwrap(),
    ];
    let (code, out, err) = raygait(&args, None);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("status converged"), "{out}");
    assert!(!err.contains("solver steps"), "spinner in a pipe: {err}");

    let has_script = std::process::Command::new("script")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if !has_script {
        eprintln!("util-linux `script` is missing: the terminal half is not run");
        return;
    }
    let dir = temp_dir("fit_spinner");
    let log = dir.join("typescript");
    let command = std::iter::once(env!("CARGO_BIN_EXE_raygait"))
        .chain(args)
        .collect::<Vec<_>>()
        .join(" ");
    let run = std::process::Command::new("script")
        .args(["-qec", &command])
        .arg(&log)
        .current_dir(&dir)
        .output()
        .expect("script runs");
    assert!(run.status.success(), "{run:?}");
    let screen = std::fs::read_to_string(&log).expect("typescript");
    assert!(screen.contains("solver steps"), "{screen}");
    assert!(screen.contains("status converged"), "{screen}");
}
