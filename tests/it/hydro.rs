//! The first-order hydrodynamic estimate (`analysis::hydro`): Theodorsen's
//! function against tables and an independent quadrature of the Bessel
//! functions, Garrick's closed forms through the strip code, scaling laws,
//! exact gradients against central differences, and the `hydro` command.

use crate::common::{chains, raygait, shipped, skeleton, temp_dir};
use nalgebra::Complex;
use raygait::analysis::hydro::garrick::{mean, Section};
use raygait::analysis::hydro::theodorsen::{bessel_j0_j1_y0_y1, theodorsen};
use raygait::analysis::hydro::{estimate, FlowConditions, HydroSettings, HydroWorkspace};
use raygait::model::gait::{Gait, ATLANTIC_TABLE1, COWNOSE_TABLE1, N_PARAMS};
use raygait::model::skeleton::Skeleton;
use raygait::solvers::rng::SplitMix64;
use std::f64::consts::{PI, TAU};

/// Composite Simpson's rule of `f` over [a, b] with `n` (even) intervals.
fn simpson(f: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
    let h = (b - a) / n as f64;
    let inner: f64 = (1..n)
        .map(|i| f(a + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 })
        .sum();
    (f(a) + inner + f(b)) * h / 3.0
}

/// J_n and Y_n (n = 0, 1) from their integral representations (Bessel's and
/// Schläfli's), independent of the library's polynomial approximations.
fn bessel_quadrature(n: i32, x: f64) -> (f64, f64) {
    let nf = n as f64;
    let j = simpson(|t| (nf * t - x * t.sin()).cos(), 0.0, PI, 4000) / PI;
    let sign = if n % 2 == 0 { 1.0 } else { -1.0 };
    let top = (80.0 / x).asinh() + 2.0;
    let tail = simpson(
        |t| ((nf * t).exp() + sign * (-nf * t).exp()) * (-x * t.sinh()).exp(),
        0.0,
        top,
        40_000,
    );
    let y = (simpson(|t| (x * t.sin() - nf * t).sin(), 0.0, PI, 4000) - tail) / PI;
    (j, y)
}

/// C(k) from the quadrature Bessel functions.
fn theodorsen_quadrature(k: f64) -> Complex<f64> {
    let (j0, y0) = bessel_quadrature(0, k);
    let (j1, y1) = bessel_quadrature(1, k);
    let h0 = Complex::new(j0, -y0);
    let h1 = Complex::new(j1, -y1);
    h1 / (h1 + Complex::new(0.0, 1.0) * h0)
}

#[test]
fn theodorsen_matches_published_table() {
    // Theodorsen (1935) / Bisplinghoff, Ashley & Halfman (1955), Table 5-1.
    for (k, f, g) in [
        (0.5, 0.5979, -0.1507),
        (0.1, 0.8319, -0.1723),
        (1.0, 0.5394, -0.1003),
    ] {
        let c = theodorsen(k);
        assert!((c.re - f).abs() < 1e-4, "F({k}) = {} vs {f}", c.re);
        assert!((c.im - g).abs() < 1e-4, "G({k}) = {} vs {g}", c.im);
    }
    assert_eq!(theodorsen(0.0), Complex::new(1.0, 0.0));
    let far = theodorsen(200.0);
    assert!((far.re - 0.5).abs() < 1e-3 && far.im.abs() < 1e-3, "{far}");
}

#[test]
fn theodorsen_matches_bessel_quadrature() {
    for k in [0.05, 0.3, 0.9, 2.5, 3.0, 3.5, 7.0, 20.0] {
        let (j0, j1, y0, y1) = bessel_j0_j1_y0_y1(k);
        let (qj0, qy0) = bessel_quadrature(0, k);
        let (qj1, qy1) = bessel_quadrature(1, k);
        for (a, b, name) in [
            (j0, qj0, "J0"),
            (j1, qj1, "J1"),
            (y0, qy0, "Y0"),
            (y1, qy1, "Y1"),
        ] {
            // A&S bound their absolute errors by about 1e-7 (x*Y1: 1.1e-7).
            assert!(
                (a - b).abs() < 2e-7 * b.abs().max(1.0),
                "{name}({k}) = {a} vs quadrature {b}"
            );
        }
        let (c, q) = (theodorsen(k), theodorsen_quadrature(k));
        assert!((c - q).norm() < 1e-6, "C({k}) = {c} vs {q}");
    }
}

/// Garrick's means, straight from the time-domain loads (Theodorsen's
/// L and M, Garrick's suction), averaged over one period. Per unit span.
fn garrick_time_domain(
    s: &Section,
    c: Complex<f64>,
    h: Complex<f64>,
    a: Complex<f64>,
) -> (f64, f64) {
    let (b, u, w, rho, p) = (s.semichord, s.speed, s.omega, s.density, s.pivot);
    let n = 4096;
    let (mut thrust, mut power) = (0.0, 0.0);
    for j in 0..n {
        let e = Complex::from_polar(1.0, TAU * j as f64 / n as f64);
        let iw = Complex::new(0.0, w);
        let re = |z: Complex<f64>| (z * e).re;
        let (hd, hdd) = (re(iw * h), re(iw * iw * h));
        let (al, ad, add) = (re(a), re(iw * a), re(iw * iw * a));
        let cq = re(c * (iw * h + u * a + b * (0.5 - p) * iw * a));
        let lift = PI * rho * b * b * (hdd + u * ad - b * p * add) + 2.0 * PI * rho * u * b * cq;
        let moment = PI
            * rho
            * b
            * b
            * (b * p * hdd - u * b * (0.5 - p) * ad - b * b * (0.125 + p * p) * add)
            + 2.0 * PI * rho * u * b * b * (p + 0.5) * cq;
        let suction = PI * rho * b / 2.0 * (2.0 * cq - b * ad).powi(2);
        thrust += suction - lift * al;
        power += lift * hd - moment * ad;
    }
    (thrust / n as f64, power / n as f64)
}

#[test]
fn garrick_pure_heave_closed_form() {
    // Garrick (1936): T = pi rho b w^2 h0^2 (F^2 + G^2), P = pi rho b U w^2 h0^2 F.
    for k in [0.1, 0.5, 1.0, 3.0] {
        let s = Section {
            semichord: 0.1,
            speed: 1.5,
            omega: k * 1.5 / 0.1,
            density: 1025.0,
            pivot: 0.0,
        };
        let h0 = 0.02;
        let f = s.forms();
        let c = theodorsen_quadrature(k);
        let base = PI * s.density * s.semichord * s.omega.powi(2) * h0 * h0;
        let u = [Complex::new(h0, 0.0), Complex::new(0.0, 0.0)];
        let (t, p) = (mean(&f.thrust, &u), mean(&f.power, &u));
        assert!(
            (t / (base * c.norm_sqr()) - 1.0).abs() < 1e-6,
            "k {k}: thrust {t}"
        );
        assert!(
            (p / (base * s.speed * c.re) - 1.0).abs() < 1e-6,
            "k {k}: power {p}"
        );
        let eta = t * s.speed / p;
        assert!(eta > 0.5 && eta < 1.0, "k {k}: pure-heave efficiency {eta}");
    }
}

#[test]
fn garrick_heave_pitch_matches_time_domain_and_energy() {
    let mut rng = SplitMix64(17);
    for k in [0.1, 0.4, 1.0, 2.5] {
        for _ in 0..4 {
            let s = Section {
                semichord: rng.range(0.02, 0.2),
                speed: rng.range(0.3, 2.0),
                omega: 0.0,
                density: 1025.0,
                pivot: rng.range(-1.0, 1.0),
            };
            let s = Section {
                omega: k * s.speed / s.semichord,
                ..s
            };
            let h = Complex::from_polar(rng.range(0.0, 0.05), rng.range(0.0, TAU));
            let a = Complex::from_polar(rng.range(0.0, 0.2), rng.range(0.0, TAU));
            let f = s.forms();
            let (t, p) = (mean(&f.thrust, &[h, a]), mean(&f.power, &[h, a]));
            let (tt, pt) = garrick_time_domain(&s, theodorsen_quadrature(k), h, a);
            let scale = tt.abs().max(pt.abs() / s.speed);
            assert!((t - tt).abs() < 1e-6 * scale, "k {k}: thrust {t} vs {tt}");
            assert!(
                (p - pt).abs() < 1e-6 * scale * s.speed,
                "k {k}: power {p} vs {pt}"
            );
            // Energy: input power = thrust power + wake energy >= thrust power.
            assert!(
                p >= t * s.speed - 1e-9 * scale * s.speed,
                "k {k}: P {p} < T U {}",
                t * s.speed
            );
        }
    }
}

/// Two straight radials along x (leading edge y = 0, trailing edge
/// y = chord), `segs` segments of `seg` mm each.
fn two_radials(chord: f64, seg: f64, segs: usize) -> Skeleton {
    let lead: Vec<(f64, f64)> = (0..=segs).map(|j| (j as f64 * seg, 0.0)).collect();
    let trail: Vec<(f64, f64)> = (0..=segs).map(|j| (j as f64 * seg, chord)).collect();
    chains(&[&lead, &trail])
}

/// The model's height (mm) of radial r (1..=2) at rest x, straight from
/// eqs. 1-6 for straight span-wise radials of equal segments.
fn height(g: &Gait, r: usize, x: f64, seg: f64, segs: usize, tau: f64) -> f64 {
    let (phi, psi) = (TAU * g.nc / 2.0, TAU * g.ns / segs as f64);
    let w = TAU * (tau + g.phase);
    let mut z = vec![0.0];
    for s in 1..=segs {
        let sf = s as f64;
        let theta = sf * g.theta_max * (r as f64 * phi + sf * psi - w).sin() + sf * g.delta;
        z.push(z[s - 1] + seg * theta.sin());
    }
    let j = ((x / seg).floor() as usize).min(segs - 1);
    let t = x / seg - j as f64;
    z[j] + t * (z[j + 1] - z[j])
}

#[test]
fn strips_reproduce_garrick_for_rigid_sections() {
    let (chord, seg, segs, n_strips) = (100.0, 20.0, 5, 10);
    let skel = two_radials(chord, seg, segs);
    let settings = HydroSettings {
        strips: n_strips,
        steps: 64,
        harmonics: 1,
        gradient: false,
    };
    let mut ws = HydroWorkspace::new(&skel, settings).unwrap();
    let width = seg * segs as f64 / n_strips as f64;
    // Pure heave (Nc = 0: both edges move together), then heave + pitch.
    for nc in [0.0, 0.25] {
        let g = Gait::from_degrees(0.5, nc, 0.1, 0.2, 0.1);
        for f in [0.5, 2.0, 8.0] {
            let flow = FlowConditions::sea_water(1.0, f);
            let est = estimate(&skel, &mut ws, &g, &flow).unwrap();
            let b = chord / 2e3;
            let k = TAU * f * b / flow.speed;
            let section = Section {
                semichord: b,
                speed: flow.speed,
                omega: TAU * f,
                density: flow.density,
                pivot: 0.0,
            };
            let c = theodorsen_quadrature(k);
            let mut want = 0.0;
            for i in 0..n_strips {
                let x = (i as f64 + 0.5) * width;
                // First harmonics of heave-down (m) and pitch-up (rad).
                let (mut h, mut a) = (Complex::new(0.0, 0.0), Complex::new(0.0, 0.0));
                for j in 0..64 {
                    let tau = j as f64 / 64.0;
                    let (z1, z2) = (
                        height(&g, 1, x, seg, segs, tau),
                        height(&g, 2, x, seg, segs, tau),
                    );
                    let e = Complex::from_polar(2.0 / 64.0, -TAU * tau);
                    h += e * (-(z1 + z2) / 2e3);
                    a += e * (-(z2 - z1) / chord);
                }
                let t = if nc == 0.0 {
                    assert!(a.norm() < 1e-15, "pure heave has no pitch: {a}");
                    PI * flow.density * b * section.omega.powi(2) * h.norm_sqr() * c.norm_sqr()
                } else {
                    garrick_time_domain(&section, c, h, a).0
                };
                let got = est.strips[i].thrust_n;
                assert!(
                    (got - t * width / 1e3).abs() < 1e-6 * got.abs(),
                    "strip {i}: {got} vs {}",
                    t * width / 1e3
                );
                want += t * width / 1e3;
            }
            assert!(
                (est.thrust_n / want - 1.0).abs() < 1e-6,
                "Nc {nc}, f {f}: {} vs {want}",
                est.thrust_n
            );
            assert!((est.strips[0].reduced_frequency / k - 1.0).abs() < 1e-12);
        }
    }
}

fn run(
    skel: &Skeleton,
    g: &Gait,
    flow: &FlowConditions,
    gradient: bool,
) -> raygait::analysis::hydro::HydroEstimate {
    let settings = HydroSettings {
        gradient,
        ..HydroSettings::default()
    };
    let mut ws = HydroWorkspace::new(skel, settings).unwrap();
    estimate(skel, &mut ws, g, flow).unwrap()
}

#[test]
fn thrust_scales_with_amplitude_squared_and_speed_squared() {
    let skel = skeleton("cownose");
    let flow = FlowConditions::sea_water(0.7, 1.4);
    let small = |th: f64| {
        run(
            &skel,
            &Gait::from_degrees(th, 0.2, 0.2, 0.0, 0.0),
            &flow,
            false,
        )
    };
    let ratio = small(0.02).thrust_n / small(0.01).thrust_n;
    assert!((ratio - 4.0).abs() < 1e-3, "thrust(2a)/thrust(a) = {ratio}");
    // Fixed St and k: U and f doubled together.
    let g = Gait::from(COWNOSE_TABLE1);
    let a = run(&skel, &g, &flow, false);
    let b = run(&skel, &g, &FlowConditions::sea_water(1.4, 2.8), false);
    assert!(
        (b.thrust_n / a.thrust_n - 4.0).abs() < 1e-9,
        "{}",
        b.thrust_n / a.thrust_n
    );
    assert!((b.power_w / a.power_w - 8.0).abs() < 1e-9);
    assert!(
        (b.strouhal - a.strouhal).abs() < 1e-12
            && (b.reduced_frequency - a.reduced_frequency).abs() < 1e-12
    );
}

#[test]
fn no_motion_gives_no_thrust() {
    let skel = skeleton("cownose");
    let flow = FlowConditions::sea_water(0.7, 1.4);
    let still = run(&skel, &Gait::default(), &flow, false);
    assert_eq!(
        (still.thrust_n, still.power_w, still.strouhal),
        (0.0, 0.0, 0.0)
    );
    assert_eq!(still.efficiency, None);
    let bent = run(
        &skel,
        &Gait::from_degrees(0.0, 0.2, 0.2, 2.0, 0.0),
        &flow,
        false,
    );
    assert!(
        bent.thrust_n.abs() < 1e-15 && bent.power_w.abs() < 1e-15,
        "{bent:?}"
    );
}

#[test]
fn efficiency_lies_between_zero_and_one() {
    let mut rng = SplitMix64(5);
    // 2 disc lengths/s and the frequency of St = 0.3 (docs/hydro.md).
    for (name, table, flow) in [
        (
            "cownose",
            COWNOSE_TABLE1,
            FlowConditions::sea_water(0.688, 1.41),
        ),
        (
            "atlantic",
            ATLANTIC_TABLE1,
            FlowConditions::sea_water(0.686, 4.28),
        ),
    ] {
        let skel = skeleton(name);
        let e = run(&skel, &Gait::from(table), &flow, false);
        let eta = e.efficiency.unwrap();
        assert!(e.thrust_n > 0.0 && eta > 0.0 && eta < 1.0, "{name}: {eta}");
        for _ in 0..6 {
            let g = Gait::from_degrees(
                rng.range(0.2, 3.0),
                rng.range(0.0, 1.5),
                rng.range(-0.5, 0.5),
                rng.range(-2.0, 2.0),
                rng.uniform(),
            );
            let flow = FlowConditions::sea_water(rng.range(0.2, 1.5), rng.range(0.3, 3.0));
            let e = run(&skel, &g, &flow, false);
            // A chord-wise wave slower than the flow extracts energy (power
            // and thrust negative); what always holds is the energy balance
            // P = T U + wake energy >= T U, so efficiency < 1 where defined.
            assert!(e.power_w >= e.thrust_n * flow.speed, "{name} {g:?}: {e:?}");
            if let Some(eta) = e.efficiency {
                assert!(eta < 1.0, "{name} {g:?}: {eta}");
            }
        }
    }
}

#[test]
fn gradients_match_central_differences() {
    let mut rng = SplitMix64(2015);
    for name in ["cownose", "atlantic"] {
        let skel = skeleton(name);
        // Fast enough for every wave here to outrun the flow: power > 0.
        let flow = FlowConditions::sea_water(0.5, 3.0);
        for _ in 0..3 {
            let g = Gait::from_degrees(
                rng.range(0.5, 2.5),
                rng.range(0.0, 1.4),
                rng.range(-0.4, 0.4),
                rng.range(-2.0, 2.0),
                rng.uniform(),
            );
            let e = run(&skel, &g, &flow, true);
            let grad = e.gradient.unwrap();
            let values = |e: &raygait::analysis::hydro::HydroEstimate| {
                [e.thrust_n, e.power_w, e.efficiency.unwrap(), e.strouhal]
            };
            let analytic = [
                grad.thrust_n,
                grad.power_w,
                grad.efficiency.unwrap(),
                grad.strouhal,
            ];
            for p in 0..N_PARAMS {
                let step = 1e-7;
                let at = |d: f64| {
                    let mut v = g.to_array();
                    v[p] += d;
                    values(&run(&skel, &Gait::from_array(v), &flow, false))
                };
                let (hi, lo) = (at(step), at(-step));
                for q in 0..4 {
                    let fd = (hi[q] - lo[q]) / (2.0 * step);
                    let an = analytic[q][p];
                    let norm = analytic[q].iter().map(|v| v * v).sum::<f64>().sqrt();
                    assert!(
                        (fd - an).abs() <= 1e-5 * an.abs() + 1e-7 * norm,
                        "{name} output {q} input {p}: analytic {an} vs central difference {fd}"
                    );
                }
            }
        }
    }
}

#[test]
fn hydro_cli_json_keys_and_gait_files_agree() {
    let dir = temp_dir("hydro-cli");
    let sk = shipped("data/skeletons/cownose.csv");
    let sk = sk.to_str().unwrap();
    let common = [
        "hydro",
        "--skeleton",
        sk,
        "--speed",
        "0.69",
        "--frequency",
        "1.5",
        "--json",
    ];
    let flags = [
        "--theta-max",
        "1.45",
        "--nc",
        "0.2",
        "--ns",
        "0.2",
        "--delta",
        "0.5",
    ];
    let (code, out, err) = raygait(&[&common[..], &flags[..]].concat(), None);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for key in [
        "thrust_n",
        "power_w",
        "efficiency",
        "strouhal",
        "reduced_frequency",
        "strips",
    ] {
        assert!(v.get(key).is_some(), "missing key {key} in {out}");
    }
    let lib = run(
        &skeleton("cownose"),
        &Gait::from(COWNOSE_TABLE1),
        &FlowConditions::sea_water(0.69, 1.5),
        false,
    );
    assert_eq!(v["thrust_n"].as_f64().unwrap(), lib.thrust_n);
    assert_eq!(v["strips"].as_array().unwrap().len(), lib.strips.len());
    let fit_json = dir.join("fit.json");
    std::fs::write(&fit_json, r#"{"fit": {"theta_max_deg": 1.45, "nc": 0.2, "ns": 0.2, "delta_deg": 0.5, "phase": 0.0, "period_s": 1.0}, "warnings": []}"#).unwrap();
    let gait_toml = dir.join("gait.toml");
    std::fs::write(
        &gait_toml,
        "theta_max_deg = 1.45\nnc = 0.2\nns = 0.2\ndelta_deg = 0.5\n",
    )
    .unwrap();
    for file in [&fit_json, &gait_toml] {
        let (code, out2, err) = raygait(
            &[&common[..], &["--gait", file.to_str().unwrap()]].concat(),
            None,
        );
        assert_eq!(code, 0, "{err}");
        let w: serde_json::Value = serde_json::from_str(&out2).unwrap();
        assert_eq!(w["thrust_n"], v["thrust_n"], "{}", file.display());
    }
}

#[test]
fn hydro_cli_refuses_bad_input_with_a_clear_message() {
    let dir = temp_dir("hydro-bad");
    let sk = shipped("data/skeletons/cownose.csv");
    let sk = sk.to_str().unwrap();
    let base = ["hydro", "--skeleton", sk, "--frequency", "1.5"];
    let (code, _, err) = raygait(&[&base[..], &["--speed", "0.7"]].concat(), None);
    assert_eq!(code, 2, "no gait at all is a usage error");
    assert!(err.contains("--theta-max"), "{err}");
    let flags = [
        "--theta-max",
        "1.45",
        "--nc",
        "0.2",
        "--ns",
        "0.2",
        "--delta",
        "0.5",
        "--speed",
        "0",
    ];
    let (code, _, err) = raygait(&[&base[..], &flags[..]].concat(), None);
    assert_eq!(code, 1);
    assert!(err.contains("speed"), "{err}");
    let partial = dir.join("partial.json");
    std::fs::write(
        &partial,
        r#"{"theta_max_deg": 1.45, "nc": 0.2, "delta_deg": 0.5}"#,
    )
    .unwrap();
    let (code, _, err) = raygait(
        &[
            &base[..],
            &["--speed", "0.7", "--gait", partial.to_str().unwrap()],
        ]
        .concat(),
        None,
    );
    assert_eq!(code, 1);
    assert!(
        err.contains("partial.json") && err.contains("`ns`"),
        "{err}"
    );
}

#[test]
fn documented_animal_runs_sit_in_the_cruising_strouhal_band() {
    let doc = std::fs::read_to_string(shipped("docs/hydro.md")).unwrap();
    let commands: Vec<&str> = doc
        .lines()
        .filter(|l| l.starts_with("raygait hydro ") && !l.starts_with("raygait hydro pareto"))
        .collect();
    assert_eq!(commands.len(), 2, "docs/hydro.md lists one run per species");
    for line in commands {
        let mut args: Vec<&str> = line.split_whitespace().skip(1).collect();
        args.push("--json");
        let (code, out, err) = raygait(&args, None);
        assert_eq!(code, 0, "{line}: {err}");
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        let st = v["strouhal"].as_f64().unwrap();
        let eta = v["efficiency"].as_f64().unwrap();
        // Taylor, Nudds & Thomas (2003): cruising at 0.2 < St < 0.4.
        assert!((0.2..0.4).contains(&st), "{line}: St {st}");
        assert!(
            eta > 0.0 && eta < 1.0 && v["thrust_n"].as_f64().unwrap() > 0.0,
            "{line}: {out}"
        );
    }
}

/// A gait that makes drag (the chord-wise wave running forward against a
/// fast flow) has no Froude efficiency: `None` in the library, `null` in the
/// JSON, "undefined" for a person; where thrust and power are positive the
/// efficiency is T U / P.
#[test]
fn a_drag_producing_gait_has_no_efficiency() {
    let skel = skeleton("cownose");
    let drag = Gait::from_degrees(1.45, -1.0, 0.2, 0.5, 0.0);
    let fast = FlowConditions::sea_water(5.0, 1.0);
    let e = run(&skel, &drag, &fast, true);
    assert!(e.thrust_n < 0.0 && e.power_w > 0.0, "{e:?}");
    assert_eq!(e.efficiency, None);
    assert_eq!(e.gradient.expect("gradient").efficiency, None);
    let slow = FlowConditions::sea_water(0.5, 1.0);
    let e = run(&skel, &drag, &slow, false);
    assert!(e.thrust_n > 0.0 && e.power_w > 0.0, "{e:?}");
    let eta = e.efficiency.expect("thrust and power positive");
    assert!((eta - e.thrust_n * 0.5 / e.power_w).abs() < 1e-15, "{eta}");
    let sk = shipped("data/skeletons/cownose.csv");
    let args = [
        "hydro",
        "--skeleton",
        sk.to_str().unwrap(),
        "--theta-max",
        "1.45",
        "--nc",
        "-1",
        "--ns",
        "0.2",
        "--delta",
        "0.5",
        "--speed",
        "5",
        "--frequency",
        "1",
    ];
    let (code, out, err) = raygait(&[&args[..], &["--json"]].concat(), None);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(v["thrust_n"].as_f64().unwrap() < 0.0, "{out}");
    assert!(v["efficiency"].is_null(), "{out}");
    let (code, out, err) = raygait(&args, None);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("Froude efficiency undefined"), "{out}");
}
