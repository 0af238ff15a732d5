//! The largest feasible amplitude against brute-force scans, the SQP on
//! problems with known answers, gradients against finite differences, and
//! the `maxamp` command's contract.

use crate::common::{raygait, shipped, skeleton};
use raygait::analysis::maxamp::{
    largest_theta, maximize, GaitSpace, GaitSpaceBuilder, MaxAmpSettings, Model, Param, Status,
    Target,
};
use raygait::model::gait::Gait;
use raygait::model::kinematics::{evaluate, EvalOptions, Workspace};
use raygait::model::regions::{Limits, RegionSet};
use raygait::model::units::Deg;
use raygait::solvers::rng::SplitMix64;
use raygait::solvers::sqp::{minimize, SqpPoint, SqpProblem, SqpSettings, SqpStatus};
use raygait::Skeleton;

fn regions(name: &str) -> RegionSet {
    RegionSet::read(&shipped(&format!("data/regions/{name}.toml"))).expect("regions")
}

fn space(sp: GaitSpaceBuilder) -> GaitSpace {
    sp.build().expect("space")
}

/// Brute force in theta_max alone: scan from 0 in steps of `h` (rad) until
/// the first point over a limit; returns (last feasible theta, largest
/// amplitude over the feasible prefix).
fn dense_theta(
    model: &Model,
    skel: &Skeleton,
    sp: &GaitSpace,
    x: [f64; 4],
    hi: f64,
    h: f64,
) -> (f64, f64) {
    let mut ws = Workspace::uniform(skel, 100, EvalOptions::default()).expect("ws");
    let (mut last, mut best) = (0.0, 0.0f64);
    let mut k = 0;
    loop {
        let t = (k as f64 * h).min(hi);
        let mut xt = x;
        xt[0] = t;
        evaluate(skel, &mut ws, &sp.gait(&xt)).expect("evaluate");
        if model.worst_link(&ws).1 > 1.0 {
            break;
        }
        last = t;
        best = best.max(model.amplitude(&ws).0);
        if t >= hi {
            break;
        }
        k += 1;
    }
    (last, best)
}

#[test]
fn largest_theta_matches_a_dense_scan() {
    let h = 0.002f64.to_radians();
    let cases: [(&str, [f64; 3], Option<f64>); 6] = [
        ("cownose", [0.0, 0.0, 0.0], None),
        ("cownose", [0.2, 0.2, 0.0], None),
        ("cownose", [1.3, 0.7, 0.0], None),
        ("cownose", [0.2, 0.2, 0.0], Some(0.5 / 1.45)),
        ("atlantic", [1.2, 0.0, 0.0], Some(2.0 / 2.2)),
        // On the first-wave Atlantic skeleton: feasible up to the bound,
        // the margin curls over, so the amplitude peaks inside the interval.
        ("atlantic", [0.0, 0.5, 0.0], None),
    ];
    let every = cases.iter().flat_map(|&c| [("", c), ("legacy_", c)]);
    for (prefix, (name, [nc, ns, delta_deg], ratio)) in every {
        let skel = skeleton(&format!("{prefix}{name}"));
        let set = regions(name);
        let limits = Limits::new(&skel, &set, 0.0).unwrap();
        let model = Model::new(&skel, &limits, Target::Tip).unwrap();
        let sp = space(match ratio {
            Some(r) => GaitSpace::builder().delta_ratio(r),
            None => GaitSpace::builder(),
        });
        let x = [0.0, nc, ns, delta_deg.to_radians()];
        let hi = 10f64.to_radians();
        let s = MaxAmpSettings::default();
        let mut ws = Workspace::uniform(&skel, 100, EvalOptions::default()).unwrap();
        let got = largest_theta(&model, &mut ws, &sp, &x, 0.0, hi, &s).unwrap();
        assert_eq!(got.status, Status::Solved, "{name} {nc} {ns}");
        let (t_scan, a_scan) = dense_theta(&model, &skel, &sp, x, hi, h);
        let tol = s.theta_tol_deg.to_radians();
        assert!(
            got.theta_max >= t_scan - tol && got.theta_max < t_scan + h + tol,
            "{name} nc {nc} ns {ns}: theta {} deg vs scan {} deg",
            got.theta_max.to_degrees(),
            t_scan.to_degrees()
        );
        // The answer itself is within every limit.
        let mut xt = x;
        xt[0] = got.theta_max;
        evaluate(&skel, &mut ws, &sp.gait(&xt)).unwrap();
        assert!(model.worst_link(&ws).1 <= 1.0);
        if prefix == "legacy_" && name == "atlantic" && ratio.is_none() {
            assert!(
                got.best_theta < got.theta_max - 0.5f64.to_radians(),
                "the amplitude peaks inside the interval"
            );
        }
        let rel = (got.best_amplitude - a_scan) / a_scan;
        assert!(
            (-2e-4..2e-3).contains(&rel),
            "{name} nc {nc} ns {ns}: amplitude {} vs scan {a_scan} ({rel:e})",
            got.best_amplitude
        );
    }
}

#[test]
fn largest_theta_refuses_nothing_but_reports_an_infeasible_lower_bound() {
    let skel = skeleton("cownose");
    let set = regions("cownose");
    let limits = Limits::new(&skel, &set, 0.0).unwrap();
    let model = Model::new(&skel, &limits, Target::Tip).unwrap();
    // A static curl of 6 degrees per joint tears the fin before it flaps.
    let sp = space(GaitSpace::builder().fix(Param::Delta, Deg(6.0)));
    let mut ws = Workspace::uniform(&skel, 100, EvalOptions::default()).unwrap();
    let x = [0.0, 0.2, 0.2, 6f64.to_radians()];
    let got = largest_theta(
        &model,
        &mut ws,
        &sp,
        &x,
        0.0,
        0.1,
        &MaxAmpSettings::default(),
    )
    .unwrap();
    assert_eq!(got.status, Status::Infeasible);
    assert!(got.worst.1 > 1.0);
}

/// Brute force over one more input: at each of `n` values of `p` in
/// [lo, hi], the 1-D answer in theta_max; the best amplitude.
fn brute_1d(model: &Model, sp: &GaitSpace, p: Param, lo: f64, hi: f64, n: usize) -> (f64, f64) {
    let skel = model.skeleton();
    let mut ws = Workspace::uniform(skel, 100, EvalOptions::default()).unwrap();
    let s = MaxAmpSettings::default();
    let t = Param::ThetaMax.index();
    let mut best = (f64::NAN, f64::NEG_INFINITY);
    for k in 0..=n {
        let v = lo + (hi - lo) * k as f64 / n as f64;
        let mut x = sp.base();
        x[p.index()] = v;
        let r = largest_theta(model, &mut ws, sp, &x, sp.lo[t], sp.hi[t], &s).unwrap();
        if r.status == Status::Solved && r.best_amplitude > best.1 {
            best = (v, r.best_amplitude);
        }
    }
    best
}

#[test]
fn maximize_matches_a_brute_force_scan_over_ns() {
    // On the first-wave cownose skeleton the optimum is a vertex where two
    // regions' limits cross (ns near 0.09).
    let skel = skeleton("legacy_cownose");
    let set = regions("cownose");
    let limits = Limits::new(&skel, &set, 0.0).unwrap();
    let model = Model::new(&skel, &limits, Target::Tip).unwrap();
    let sp = space(
        GaitSpace::builder()
            .fix(Param::Nc, 0.2)
            .free(Param::Ns, 0.0..=0.5),
    );
    let got = maximize(&model, &sp, &MaxAmpSettings::default()).unwrap();
    assert_eq!(got.status, Status::Solved);
    let (ns, amp) = brute_1d(&model, &sp, Param::Ns, 0.0, 0.5, 400);
    let rel = (got.amplitude_mm - amp) / amp;
    assert!(
        rel > -2e-4,
        "SQP {} mm at ns {} vs scan {amp} mm at ns {ns}",
        got.amplitude_mm,
        got.gait.ns
    );
    assert!(rel < 2e-3, "{rel:e}: more than the scan allows");
    assert!(
        (got.gait.ns - ns).abs() < 0.01,
        "ns {} vs {ns}",
        got.gait.ns
    );
    assert!(got.binding_link.is_some());
    assert!(
        got.binding_regions.len() >= 2,
        "two regions' limits cross at the optimum: {:?}",
        got.binding_regions
    );
    let mut ws = Workspace::uniform(&skel, 100, EvalOptions::default()).unwrap();
    evaluate(&skel, &mut ws, &got.gait).unwrap();
    assert!(model.worst_link(&ws).1 <= 1.0, "the answer is feasible");
}

#[test]
fn maximize_matches_a_brute_force_scan_with_delta_tied_at_a_station() {
    // delta = rho*theta_max (the chain rule through the tie) at a chord
    // station; the optimum is again where two links' limits cross.
    let skel = skeleton("cownose");
    let set = regions("cownose");
    let limits = Limits::new(&skel, &set, 0.0).unwrap();
    let model = Model::new(&skel, &limits, Target::Station(0.8)).unwrap();
    let sp = space(
        GaitSpace::builder()
            .fix(Param::Nc, 0.2)
            .free(Param::Ns, 0.0..=0.6)
            .delta_ratio(0.3448),
    );
    let got = maximize(&model, &sp, &MaxAmpSettings::default()).unwrap();
    assert_eq!(got.status, Status::Solved);
    assert!((got.gait.delta - 0.3448 * got.gait.theta_max).abs() < 1e-15);
    let (ns, amp) = brute_1d(&model, &sp, Param::Ns, 0.0, 0.6, 600);
    let rel = (got.amplitude_mm - amp) / amp;
    assert!(
        (-1e-3..2e-3).contains(&rel),
        "SQP {} mm at ns {} vs scan {amp} mm at ns {ns}",
        got.amplitude_mm,
        got.gait.ns
    );
}

#[test]
fn maximize_with_delta_free_keeps_it_at_zero() {
    // A static curl only adds strain: the largest flap has delta = 0. On
    // this skeleton the SQP stalls at a kink just outside the limits and
    // the theta_max polish puts it on them: a solved, feasible answer.
    let skel = skeleton("cownose");
    let set = regions("cownose");
    let limits = Limits::new(&skel, &set, 0.0).unwrap();
    let model = Model::new(&skel, &limits, Target::Tip).unwrap();
    let sp = space(
        GaitSpace::builder()
            .fix(Param::Nc, 0.2)
            .fix(Param::Ns, 0.2)
            .free(Param::Delta, Deg(0.0)..=Deg(3.0)),
    );
    let got = maximize(&model, &sp, &MaxAmpSettings::default()).unwrap();
    assert_eq!(got.status, Status::Solved);
    assert!(
        got.binding_bounds.contains(&"delta=lower".to_string()),
        "{:?}",
        got.binding_bounds
    );
    let (_, amp) = brute_1d(&model, &sp, Param::Delta, 0.0, 3f64.to_radians(), 30);
    assert!(
        got.amplitude_mm >= amp * (1.0 - 1e-3),
        "{} vs {amp}",
        got.amplitude_mm
    );
}

#[test]
fn maximize_matches_a_brute_force_grid_over_nc_and_ns() {
    let skel = skeleton("cownose");
    let set = regions("cownose");
    let limits = Limits::new(&skel, &set, 0.0).unwrap();
    let model = Model::new(&skel, &limits, Target::Tip).unwrap();
    let sp = space(
        GaitSpace::builder()
            .free(Param::Nc, 0.3..=0.8)
            .free(Param::Ns, 0.0..=0.6),
    );
    let got = maximize(&model, &sp, &MaxAmpSettings::default()).unwrap();
    assert_eq!(got.status, Status::Solved);
    let mut ws = Workspace::uniform(&skel, 100, EvalOptions::default()).unwrap();
    let s = MaxAmpSettings::default();
    let mut best = f64::NEG_INFINITY;
    let n = 24;
    for i in 0..=n {
        for j in 0..=n {
            let x = [
                0.0,
                0.3 + 0.5 * i as f64 / n as f64,
                0.6 * j as f64 / n as f64,
                0.0,
            ];
            let r = largest_theta(&model, &mut ws, &sp, &x, 0.0, sp.hi[0], &s).unwrap();
            best = best.max(r.best_amplitude);
        }
    }
    let rel = (got.amplitude_mm - best) / best;
    assert!(rel > -1e-3, "SQP {} mm vs grid {best} mm", got.amplitude_mm);
}

#[test]
fn maximize_with_theta_fixed_keeps_every_limit() {
    // theta_max fixed above what Nc = Ns = 0 allows at D1: the answer trades
    // Nc, Ns for feasibility; every point of a grid that is feasible has no
    // larger amplitude.
    let skel = skeleton("cownose");
    let set = regions("cownose");
    let limits = Limits::new(&skel, &set, 0.0).unwrap();
    let model = Model::new(&skel, &limits, Target::Tip).unwrap();
    let sp = space(
        GaitSpace::builder()
            .fix(Param::ThetaMax, Deg(1.6))
            .free(Param::Nc, 0.0..=1.0)
            .free(Param::Ns, 0.0..=1.0),
    );
    let got = maximize(&model, &sp, &MaxAmpSettings::default()).unwrap();
    assert_eq!(got.status, Status::Solved);
    let mut ws = Workspace::uniform(&skel, 100, EvalOptions::default()).unwrap();
    evaluate(&skel, &mut ws, &got.gait).unwrap();
    assert!(model.worst_link(&ws).1 <= 1.0 + 1e-9);
    let mut best = f64::NEG_INFINITY;
    for i in 0..=20 {
        for j in 0..=20 {
            let g = Gait::from_degrees(1.6, i as f64 / 20.0, j as f64 / 20.0, 0.0, 0.0);
            evaluate(&skel, &mut ws, &g).unwrap();
            if model.worst_link(&ws).1 <= 1.0 {
                best = best.max(model.amplitude(&ws).0);
            }
        }
    }
    assert!(
        got.amplitude_mm >= best * (1.0 - 1e-3),
        "{} vs {best}",
        got.amplitude_mm
    );
}

#[test]
fn a_stricter_level_never_enlarges_the_answer() {
    let skel = skeleton("cownose");
    let set = regions("cownose");
    let s = MaxAmpSettings::default();
    let sp = space(GaitSpace::builder());
    let mut ws = Workspace::uniform(&skel, 100, EvalOptions::default()).unwrap();
    let levels = [-0.5, 0.0, 0.5, 1.0, 2.0];
    let limits: Vec<Limits> = levels
        .iter()
        .map(|&k| Limits::new(&skel, &set, k).unwrap())
        .collect();
    let models: Vec<Model> = limits
        .iter()
        .map(|l| Model::new(&skel, l, Target::Tip).unwrap())
        .collect();
    let mut rng = SplitMix64(5);
    for _ in 0..12 {
        let x = [0.0, rng.range(0.0, 2.0), rng.range(0.0, 1.0), 0.0];
        let mut prev = f64::INFINITY;
        for m in &models {
            let r = largest_theta(m, &mut ws, &sp, &x, 0.0, sp.hi[0], &s).unwrap();
            assert!(
                r.theta_max <= prev + s.theta_tol_deg.to_radians(),
                "at {x:?}: a stricter level gave a larger theta_max"
            );
            prev = r.theta_max;
        }
    }
    let a: Vec<f64> = models
        .iter()
        .map(|m| {
            maximize(
                m,
                &space(
                    GaitSpace::builder()
                        .free(Param::Nc, 0.0..=0.5)
                        .free(Param::Ns, 0.0..=0.5),
                ),
                &s,
            )
            .unwrap()
            .amplitude_mm
        })
        .collect();
    for w in a.windows(2) {
        assert!(w[1] <= w[0] * (1.0 + 1e-4), "amplitudes by level: {a:?}");
    }
}

#[test]
fn amplitude_gradient_matches_finite_differences() {
    let skel = skeleton("cownose");
    let set = regions("cownose");
    let limits = Limits::new(&skel, &set, 0.0).unwrap();
    let opts = EvalOptions {
        derivatives: true,
        record: false,
    };
    let mut rng = SplitMix64(11);
    for target in [Target::Tip, Target::Station(0.37), Target::Station(0.8)] {
        let model = Model::new(&skel, &limits, target).unwrap();
        let mut ws = Workspace::uniform(&skel, 100, opts).unwrap();
        let mut wp = Workspace::uniform(&skel, 100, EvalOptions::default()).unwrap();
        for _ in 0..4 {
            let g = Gait::from_degrees(
                rng.range(0.5, 2.5),
                rng.range(0.0, 1.5),
                rng.range(0.0, 1.0),
                rng.range(0.0, 1.0),
                0.0,
            );
            evaluate(&skel, &mut ws, &g).unwrap();
            let (a0, khi, klo) = model.amplitude(&ws);
            let grad = model.amplitude_gradient(&ws, khi, klo);
            for p in 0..4 {
                let h = 1e-6;
                let mut up = g.to_array();
                up[p] += h;
                let mut dn = g.to_array();
                dn[p] -= h;
                evaluate(&skel, &mut wp, &Gait::from_array(up)).unwrap();
                let (au, ku, lu) = model.amplitude(&wp);
                evaluate(&skel, &mut wp, &Gait::from_array(dn)).unwrap();
                let (ad, kd, ld) = model.amplitude(&wp);
                // The active samples must not change across the difference.
                assert_eq!((ku, lu, kd, ld), (khi, klo, khi, klo));
                let fd = (au - ad) / (2.0 * h);
                let err = (fd - grad[p]).abs();
                assert!(
                    err <= 1e-5 * fd.abs().max(grad[p].abs()) + 1e-4,
                    "{target} param {p}: exact {} vs fd {fd} (amplitude {a0})",
                    grad[p]
                );
            }
        }
    }
}

/// maximize x + 2y s.t. x^2 + y^2 <= 1 (n = 2), or with a max-type
/// constraint max(x, y) <= 0.5 written as two pieces; optionally with an
/// unreachable constraint x >= 2.
struct Toy {
    kind: usize,
}

impl SqpProblem for Toy {
    fn dim(&self) -> usize {
        2
    }
    fn constraints(&self) -> usize {
        if self.kind == 0 {
            40
        } else {
            1
        }
    }
    fn eval(&mut self, y: &[f64], pt: &mut SqpPoint) -> bool {
        let (a, b) = (y[0], y[1]);
        pt.f = -(a + 2.0 * b);
        pt.g[0] = -1.0;
        pt.g[1] = -2.0;
        match self.kind {
            0 => {
                // The disc, plus 39 slack copies (a working set smaller than m).
                for i in 0..40 {
                    let shift = i as f64;
                    pt.c[i] = a * a + b * b - 1.0 - shift;
                    pt.jac[2 * i] = 2.0 * a;
                    pt.jac[2 * i + 1] = 2.0 * b;
                }
            }
            1 => {
                // max(a, b) - 0.5 with the gradient of the active piece.
                let (v, g) = if a >= b {
                    (a, [1.0, 0.0])
                } else {
                    (b, [0.0, 1.0])
                };
                pt.c[0] = v - 0.5;
                pt.jac[0] = g[0];
                pt.jac[1] = g[1];
            }
            _ => {
                pt.c[0] = 2.0 - a;
                pt.jac[0] = -1.0;
                pt.jac[1] = 0.0;
            }
        }
        true
    }
}

#[test]
fn sqp_finds_known_optima_and_reports_infeasibility() {
    let s = SqpSettings {
        working_set: 8,
        ..SqpSettings::default()
    };
    let lo = [-2.0, -2.0];
    let hi = [2.0, 2.0];
    let r = minimize(&mut Toy { kind: 0 }, &[0.0, 0.0], &lo, &hi, &s).unwrap();
    assert_eq!(r.status, SqpStatus::Solved);
    let want = [1.0 / 5f64.sqrt(), 2.0 / 5f64.sqrt()];
    let (y, _) = r.best_feasible.clone().expect("feasible");
    assert!(
        (y[0] - want[0]).abs() < 1e-4 && (y[1] - want[1]).abs() < 1e-4,
        "{y:?} vs {want:?}"
    );
    // A kink at the optimum (0.5, 0.5) of a max-type constraint.
    let r = minimize(&mut Toy { kind: 1 }, &[-1.0, 0.3], &lo, &hi, &s).unwrap();
    assert_eq!(r.status, SqpStatus::Solved);
    let (y, f) = r.best_feasible.clone().expect("feasible");
    assert!((f + 1.5).abs() < 1e-5, "{y:?} f {f}");
    // x >= 2 cannot hold within x <= 1.
    let r = minimize(&mut Toy { kind: 2 }, &[0.0, 0.0], &lo, &[1.0, 1.0], &s).unwrap();
    assert_eq!(r.status, SqpStatus::Infeasible);
    assert!(r.best_feasible.is_none());
    assert!((r.violation - 1.0).abs() < 1e-6);
}

#[test]
fn maxamp_json_carries_the_contract_keys() {
    let (sk, rg) = (
        shipped("data/skeletons/cownose.csv"),
        shipped("data/regions/cownose.toml"),
    );
    let (code, out, err) = raygait(
        &[
            "maxamp",
            "--skeleton",
            sk.to_str().unwrap(),
            "--regions",
            rg.to_str().unwrap(),
            "--fix",
            "nc=0.2,ns=0.2",
            "--delta-ratio",
            "0.3448",
            "--json",
        ],
        None,
    );
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).expect("JSON");
    for key in [
        "theta_max_deg",
        "nc",
        "ns",
        "delta_deg",
        "amplitude_mm",
        "amplitude_per_chord",
        "binding_region",
        "status",
    ] {
        assert!(v.get(key).is_some(), "missing `{key}` in {out}");
    }
    assert_eq!(v["status"], "solved");
    assert_eq!(v["nc"], 0.2);
    let t = v["theta_max_deg"].as_f64().unwrap();
    let d = v["delta_deg"].as_f64().unwrap();
    assert!((d - 0.3448 * t).abs() < 1e-9, "delta tied to theta_max");
    let a = v["amplitude_mm"].as_f64().unwrap();
    assert!((v["amplitude_per_chord"].as_f64().unwrap() - a / 344.0).abs() < 1e-3);
    assert!(v["binding_region"].is_string());
    // Human output names the binding region too.
    let (code, out, _) = raygait(
        &[
            "maxamp",
            "--skeleton",
            sk.to_str().unwrap(),
            "--regions",
            rg.to_str().unwrap(),
            "--fix",
            "nc=0.2,ns=0.2",
        ],
        None,
    );
    assert_eq!(code, 0);
    assert!(out.contains("binding: region"), "{out}");
}

#[test]
fn maxamp_strict_exits_3_when_nothing_is_feasible() {
    let (sk, rg) = (
        shipped("data/skeletons/cownose.csv"),
        shipped("data/regions/cownose.toml"),
    );
    let args = [
        "maxamp",
        "--skeleton",
        sk.to_str().unwrap(),
        "--regions",
        rg.to_str().unwrap(),
        "--fix",
        "nc=0.2,ns=0.2,delta=6",
        "--json",
    ];
    let (code, out, err) = raygait(&args, None);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["status"], "infeasible");
    let mut strict = args.to_vec();
    strict.push("--strict");
    let (code, _, _) = raygait(&strict, None);
    assert_eq!(code, 3);
}

#[test]
fn maxamp_refuses_bad_settings_with_exit_1() {
    let (sk, rg) = (
        shipped("data/skeletons/cownose.csv"),
        shipped("data/regions/cownose.toml"),
    );
    let cases: [(&[&str], &str); 7] = [
        (&["--fix", "nc"], "NAME=VALUE"),
        (&["--fix", "nc=abc"], "not a number"),
        (&["--fix", "speed=1"], "not a gait input"),
        (&["--bounds", "nc=1:0"], "lower <= upper"),
        (&["--bounds", "theta_max=0-5"], "LOWER:UPPER"),
        (&["--target", "station:1.5"], "station:C"),
        (&["--delta-ratio", "0.5", "--free", "delta"], "delta_ratio"),
    ];
    for (extra, want) in cases {
        let mut args = vec![
            "maxamp",
            "--skeleton",
            sk.to_str().unwrap(),
            "--regions",
            rg.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        let (code, _, err) = raygait(&args, None);
        assert_eq!(code, 1, "{extra:?}: {err}");
        assert!(err.contains(want), "{extra:?}: `{err}` lacks `{want}`");
    }
}
