//! The failure-strain laws (issue 27, items 2 and 3) against independent
//! truths: SciPy's maximum-likelihood fits on the shipped tensile records
//! (tests/reference/distribution_fits.csv, made by
//! scripts/distribution_fits.py), a brute-force likelihood scan, the laws'
//! moments by quadrature, a joint Monte Carlo with its own samplers, and the
//! verdict line as the CLI prints it.

use crate::common::{raygait, shipped, skeleton, temp_dir};
use raygait::analysis::feasibility::{feasible_probability, FeasibilitySettings, GaitUncertainty};
use raygait::analysis::tensile::fit::{fit, LawFit};
use raygait::error::InputError;
use raygait::model::gait::Gait;
use raygait::model::kinematics::{evaluate, EvalOptions, Workspace};
use raygait::model::regions::{Distribution, FailureLaw, Limits, RegionSet};
use raygait::solvers::rng::SplitMix64;
use raygait::studies::tensile::{run_limits, LimitsOutput};
use statrs::distribution::{Continuous, ContinuousCDF, Normal, Weibull};
use statrs::function::gamma::ln_gamma;
use std::path::Path;

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs())
}

/// The shipped cownose regions with every region's law set to `law`.
fn cownose_as(law: &str) -> RegionSet {
    let text = std::fs::read_to_string(shipped("data/regions/cownose.toml")).expect("read");
    let text = text.replace(
        "distribution = \"normal\"",
        &format!("distribution = \"{law}\""),
    );
    RegionSet::parse(&text, Path::new("<cownose>")).unwrap_or_else(|e| panic!("{e}"))
}

fn exact_probability(set: &RegionSet, theta_deg: f64, delta_deg: f64) -> f64 {
    let skel = skeleton("cownose");
    let ws = Workspace::uniform(&skel, 100, EvalOptions::default()).expect("workspace");
    let gait = Gait {
        theta_max: theta_deg.to_radians(),
        nc: 0.2,
        ns: 0.2,
        delta: delta_deg.to_radians(),
        phase: 0.0,
    };
    let cov = vec![vec![0.0; 5]; 5];
    let g = GaitUncertainty::Normal { mean: gait, cov };
    feasible_probability(&skel, &ws, set, &g, &FeasibilitySettings::default())
        .expect("estimate")
        .feasible_probability
}

#[test]
fn feasible_probability_tends_to_one_as_the_strain_vanishes_under_positive_laws() {
    for law in ["lognormal", "weibull"] {
        let set = cownose_as(law);
        let p = exact_probability(&set, 0.01, 0.0);
        assert!(p >= 0.9999, "{law}: {p}");
        assert!(exact_probability(&set, 0.5, 0.0) <= p, "{law}");
    }
    // The Normal can never get there: its tail below zero alone leaves
    // prod_r Phi(mean_r / sd_r) < 0.9999 (the 0.4% chance).
    let normal = cownose_as("normal");
    let bound: f64 = normal
        .regions
        .iter()
        .map(|r| Normal::standard().cdf(r.mean / r.sd))
        .product();
    let p = exact_probability(&normal, 0.01, 0.0);
    // docs/uncertainty.md quotes the floor as 0.9961.
    assert!(p <= bound && (bound - 0.9961).abs() < 5e-5, "{p} {bound}");
}

#[test]
fn shipped_region_files_say_normal_and_its_tail_below_zero_is_small() {
    for name in ["cownose", "atlantic"] {
        let path = shipped(&format!("data/regions/{name}.toml"));
        let text = std::fs::read_to_string(&path).expect("read");
        let set = RegionSet::read(&path).expect("valid");
        assert_eq!(
            text.lines()
                .filter(|l| *l == "distribution = \"normal\"")
                .count(),
            set.regions.len()
        );
        assert!(set
            .regions
            .iter()
            .all(|r| r.distribution == Distribution::Normal));
        assert!(text.contains("# Law: distribution = \"normal\""));
        // The header says "Phi(-mean/SD) < 0.3%".
        for r in &set.regions {
            assert!(Normal::standard().cdf(-r.mean / r.sd) < 0.003, "{}", r.name);
        }
    }
}

#[test]
fn a_law_keeps_the_files_mean_and_sd_and_level_k_is_its_phi_minus_k_quantile() {
    let (mean, sd) = (0.1, 0.026);
    for family in [Distribution::Lognormal, Distribution::Weibull] {
        let law = FailureLaw::new(family, mean, sd).expect("law");
        // Mean and SD by the midpoint rule over the quantile function.
        const N: usize = 400_000;
        let (mut m1, mut m2) = (0.0, 0.0);
        for i in 0..N {
            let q = law.quantile((i as f64 + 0.5) / N as f64);
            m1 += q / N as f64;
            m2 += q * q / N as f64;
        }
        assert!(close(m1, mean, 1e-4), "{family:?} mean {m1}");
        assert!(close((m2 - m1 * m1).sqrt(), sd, 2e-3), "{family:?} sd");
        assert_eq!(law.failure_probability(0.0), 0.0);
        assert_eq!(law.hold_probability(0.0), 1.0);
        let text = format!(
            "[[region]]\nname = \"a\"\npolygon = [[0, 0], [1, 0], [1, 1], [0, 1]]\n\
             distribution = \"{}\"\nmean = {mean}\nsd = {sd}\nn = 4\n",
            family.name()
        );
        let set = RegionSet::parse(&text, Path::new("<t>")).expect("valid");
        let skel = skeleton("cownose");
        for k in [0.0, 1.0, 2.5] {
            let lim = Limits::new(&skel, &set, k).expect("limits").region[0];
            let phi_k = Normal::standard().cdf(k);
            assert!(
                close(law.hold_probability(lim), phi_k, 1e-9),
                "{family:?} k {k}"
            );
        }
    }
    // Lognormal: the median is mean / sqrt(1 + CV^2), by hand.
    let ln = FailureLaw::new(Distribution::Lognormal, mean, sd).expect("law");
    let cv2 = (sd / mean) * (sd / mean);
    assert!(close(ln.quantile(0.5), mean / (1.0 + cv2).sqrt(), 1e-12));
}

#[test]
fn region_files_read_the_distribution_key_and_refuse_bad_ones() {
    let region = |extra: &str, mean: f64, sd: f64| {
        format!(
            "[[region]]\nname = \"a\"\npolygon = [[0, 0], [1, 0], [1, 1], [0, 1]]\n\
             {extra}mean = {mean}\nsd = {sd}\nn = 4\n"
        )
    };
    let parse = |t: &str| RegionSet::parse(t, Path::new("r.toml"));
    let legacy = parse(&region("", 0.1, 0.02)).expect("valid");
    assert_eq!(legacy.regions[0].distribution, Distribution::Normal);
    let e = parse(&region("distribution = \"gamma\"\n", 0.1, 0.02)).expect_err("refused");
    let text = e.to_string();
    assert!(text.contains("r.toml") && text.contains("gamma"), "{text}");
    // An artificial fin's elastomer: 300% and 1000% are accepted, 1050% is not.
    for (mean, ok) in [(3.0, true), (10.0, true), (10.5, false)] {
        let got = parse(&region("distribution = \"lognormal\"\n", mean, 0.5));
        assert_eq!(got.is_ok(), ok, "{mean}");
    }
    let e = parse(&region("distribution = \"weibull\"\n", 0.1, 2.0)).expect_err("refused");
    assert!(
        matches!(e.input_error(), Some(InputError::RegionSpread { .. })),
        "{e}"
    );
    assert!(e.to_string().starts_with("r.toml:4:"), "{e}");
}

/// SciPy's fits: (species, region, distribution) -> (param_1, param_2, log L).
fn scipy_fits() -> Vec<(String, String, String, [f64; 3])> {
    let text = std::fs::read_to_string(shipped("tests/reference/distribution_fits.csv"))
        .expect("reference file");
    text.lines()
        .skip(1)
        .map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            let num = |i: usize| c[i].parse::<f64>().expect("number");
            (
                c[0].into(),
                c[1].into(),
                c[3].into(),
                [num(4), num(5), num(6)],
            )
        })
        .collect()
}

#[test]
fn limits_fits_match_scipy_on_the_shipped_records() {
    let dir = temp_dir("fits-scipy");
    let tests = [
        shipped("data/tensile/cownose"),
        shipped("data/tensile/atlantic"),
    ];
    let sites = [
        shipped("data/tensile/cownose/sites.toml"),
        shipped("data/tensile/atlantic/sites.toml"),
    ];
    let out = LimitsOutput {
        regions: dir.join("regions.toml"),
        ..LimitsOutput::default()
    };
    let report = run_limits(&tests, &sites, &out)
        .expect("analysed")
        .analysis
        .report;
    let reference = scipy_fits();
    assert_eq!(reference.len(), 3 * 14);
    for s in &report.species {
        let mut aic = [0.0; 3];
        for r in &s.regions {
            assert_eq!(r.fits.len(), 3, "{} {}", s.species, r.name);
            for (i, f) in r.fits.iter().enumerate() {
                let (_, _, _, want) = reference
                    .iter()
                    .find(|(sp, rg, d, _)| {
                        sp == &s.species && rg == &r.name && d == f.distribution.name()
                    })
                    .expect("reference row");
                // Closed forms agree to rounding; SciPy's Weibull is an
                // optimiser's answer (about 1e-5), its likelihood flat there.
                let (tol, ll_tol) = match f.distribution {
                    Distribution::Weibull => (2e-4, 1e-7),
                    _ => (1e-9, 1e-9),
                };
                let what = format!("{} {} {:?}", s.species, r.name, f.distribution);
                assert!(
                    close(f.param_1, want[0], tol),
                    "{what}: {} vs {}",
                    f.param_1,
                    want[0]
                );
                assert!(
                    close(f.param_2, want[1], tol),
                    "{what}: {} vs {}",
                    f.param_2,
                    want[1]
                );
                assert!((f.log_likelihood - want[2]).abs() <= ll_tol, "{what}");
                // A maximum: never below the optimiser's.
                assert!(f.log_likelihood >= want[2] - 1e-12, "{what}");
                aic[i] += 4.0 - 2.0 * want[2];
            }
        }
        let best = (0..3)
            .min_by(|&a, &b| aic[a].total_cmp(&aic[b]))
            .expect("three");
        assert_eq!(s.distribution, Distribution::ALL[best], "{}", s.species);
        for (i, fam) in s.distribution_fits.iter().enumerate() {
            assert!((fam.aic - aic[i]).abs() < 1e-6, "{}", s.species);
        }
    }
    // The written file carries the chosen law and reads back to it.
    let written = RegionSet::read(&dir.join("regions_cownose.toml")).expect("valid");
    let cownose = &report.species[0];
    for (w, r) in written.regions.iter().zip(&cownose.regions) {
        assert_eq!(w.distribution, cownose.distribution);
        let f: &LawFit = r
            .fits
            .iter()
            .find(|f| f.distribution == cownose.distribution)
            .expect("fit");
        if let (Some(FailureLaw::Weibull(d)), Distribution::Weibull) = (w.law(), f.distribution) {
            assert!(close(d.shape(), f.param_1, 1e-9) && close(d.scale(), f.param_2, 1e-9));
        }
    }
    let header = std::fs::read_to_string(dir.join("regions_cownose.toml")).expect("read");
    assert!(header.contains("# Maximum-likelihood fits") && header.contains("AIC"));
}

#[test]
fn weibull_mle_is_the_top_of_a_brute_force_likelihood_scan() {
    let xs = [0.081, 0.094, 0.102, 0.117, 0.088, 0.109];
    let f = fit(Distribution::Weibull, &xs).expect("fit");
    let ll = |c: f64, s: f64| -> f64 {
        let d = Weibull::new(c, s).expect("weibull");
        xs.iter().map(|&x| d.ln_pdf(x)).sum()
    };
    assert!((ll(f.param_1, f.param_2) - f.log_likelihood).abs() < 1e-10);
    let (mut best, mut at) = (f64::NEG_INFINITY, (0.0, 0.0));
    for i in 0..=600 {
        let c = 2.0 + 0.03 * i as f64;
        for j in 0..=400 {
            let s = 0.090 + 0.00005 * j as f64;
            let v = ll(c, s);
            if v > best {
                (best, at) = (v, (c, s));
            }
        }
    }
    assert!(
        best <= f.log_likelihood + 1e-12,
        "{best} > {}",
        f.log_likelihood
    );
    assert!(
        (at.0 - f.param_1).abs() <= 0.03 && (at.1 - f.param_2).abs() <= 5e-5,
        "{at:?} vs {f:?}"
    );
}

/// The Weibull shape with coefficient of variation `cv`, by bisection.
fn shape_of(cv: f64) -> f64 {
    let ratio = |c: f64| (ln_gamma(1.0 + 2.0 / c) - 2.0 * ln_gamma(1.0 + 1.0 / c)).exp() - 1.0;
    let (mut lo, mut hi) = (0.1, 100.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if ratio(mid) > cv * cv {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// One region's failure-strain sampler.
type Sampler = Box<dyn Fn(&mut SplitMix64) -> f64>;

#[test]
fn fails_first_under_positive_laws_matches_a_joint_monte_carlo() {
    let skel = skeleton("cownose");
    let mut ws = Workspace::uniform(&skel, 100, EvalOptions::default()).expect("workspace");
    let text = std::fs::read_to_string(shipped("data/regions/cownose.toml")).expect("read");
    // Odd regions lognormal, even ones Weibull.
    let mut k = 0;
    let text: String = text
        .lines()
        .map(|l| {
            if l == "distribution = \"normal\"" {
                k += 1;
                let law = if k % 2 == 1 { "lognormal" } else { "weibull" };
                format!("distribution = \"{law}\"\n")
            } else {
                format!("{l}\n")
            }
        })
        .collect();
    let set = RegionSet::parse(&text, Path::new("<mixed>")).expect("valid");
    let gait = Gait {
        theta_max: 1.45f64.to_radians(),
        nc: 0.2,
        ns: 0.2,
        delta: 0.5f64.to_radians(),
        phase: 0.0,
    };
    let cov = vec![vec![0.0; 5]; 5];
    let g = GaitUncertainty::Normal { mean: gait, cov };
    let got = feasible_probability(&skel, &ws, &set, &g, &FeasibilitySettings::default())
        .expect("estimate");
    let region_of = Limits::new(&skel, &set, 0.0).expect("limits").region_of;
    evaluate(&skel, &mut ws, &gait).expect("evaluate");
    let nr = set.regions.len();
    let mut peak = vec![f64::NEG_INFINITY; nr];
    for (l, &r) in region_of.iter().enumerate() {
        peak[r] = peak[r].max(ws.peak_strain(l));
    }
    // Own samplers: exp(mu + sigma z) and scale (-ln U)^(1/c).
    let draw: Vec<Sampler> = set
        .regions
        .iter()
        .map(|r| -> Sampler {
            let cv = r.sd / r.mean;
            match r.distribution {
                Distribution::Lognormal => {
                    let s2 = (1.0 + cv * cv).ln();
                    let mu = r.mean.ln() - 0.5 * s2;
                    Box::new(move |g| (mu + s2.sqrt() * g.normal()).exp())
                }
                _ => {
                    let c = shape_of(cv);
                    let scale = r.mean / ln_gamma(1.0 + 1.0 / c).exp();
                    Box::new(move |g| scale * (-(1.0 - g.uniform()).ln()).powf(1.0 / c))
                }
            }
        })
        .collect();
    const N: usize = 400_000;
    let mut rng = SplitMix64(0xFA11);
    let (mut holds, mut first) = (0usize, vec![0usize; nr]);
    for _ in 0..N {
        let t: Vec<f64> = draw.iter().map(|d| d(&mut rng)).collect();
        let worst = (0..nr)
            .filter(|&r| peak[r] > t[r])
            .max_by(|&a, &b| (peak[a] / t[a]).total_cmp(&(peak[b] / t[b])));
        match worst {
            Some(r) => first[r] += 1,
            None => holds += 1,
        }
    }
    let check = |what: &str, est: f64, se: f64, n: usize| {
        let truth = n as f64 / N as f64;
        let se_bf = (truth * (1.0 - truth) / N as f64).sqrt();
        let combined = (se * se + se_bf * se_bf).sqrt().max(1e-4);
        assert!(
            (est - truth).abs() <= 4.0 * combined,
            "{what}: {est} +- {se} against {truth} +- {se_bf}"
        );
    };
    check(
        "holds",
        got.feasible_probability,
        got.feasible_probability_se,
        holds,
    );
    for (r, reg) in got.regions.iter().enumerate() {
        check(
            &reg.name,
            reg.fails_first_probability,
            reg.fails_first_probability_se,
            first[r],
        );
    }
}

#[test]
fn the_verdict_line_names_the_verdict_and_both_numbers_wherever_a_verdict_is_printed() {
    let dir = temp_dir("verdict-line");
    let sk = shipped("data/skeletons/cownose.csv");
    let rg = shipped("data/regions/cownose.toml");
    let (sk, rg) = (sk.to_str().expect("utf-8"), rg.to_str().expect("utf-8"));
    let gait = [
        "--theta-max",
        "1.45",
        "--nc",
        "0.2",
        "--ns",
        "0.2",
        "--delta",
        "0.5",
    ];
    let mut args = vec!["simulate", "--skeleton", sk, "--regions", rg, "--json"];
    args.extend(gait);
    let (code, out, err) = raygait(&args, Some(&dir));
    assert_eq!(code, 0, "{err}");
    let j: serde_json::Value = serde_json::from_str(&out).expect("json");
    let p = j["feasibility"]["feasible_probability"]
        .as_f64()
        .expect("p");
    assert_eq!(j["feasible_probability"].as_f64(), Some(p));
    let regions = j["feasibility"]["regions"].as_array().expect("regions");
    let top = regions
        .iter()
        .max_by(|a, b| {
            let f = |v: &serde_json::Value| v["fails_first_probability"].as_f64().expect("f");
            f(a).total_cmp(&f(b))
        })
        .expect("a region");
    let q = top["fails_first_probability"].as_f64().expect("q");
    assert_eq!(j["fails_first_region"], top["name"]);
    assert_eq!(j["fails_first_probability"].as_f64(), Some(q));
    assert_eq!(j["feasible"], true);
    let line = format!(
        "FEASIBLE at the mean limits (k = 0); probability every region holds {p:.2} \u{2014} {} fails first with probability {q:.2}",
        top["name"].as_str().expect("name")
    );
    assert_eq!(j["verdict_line"].as_str(), Some(line.as_str()));
    args.retain(|a| *a != "--json");
    let (_, human, _) = raygait(&args, Some(&dir));
    assert!(human.lines().any(|l| l == line), "{human}");
    // fit and maxamp --gait print the same kind of line.
    let track = shipped("data/tracks/cownose.csv");
    let track = track.to_str().expect("utf-8");
    let fit = ["fit", "--skeleton", sk, "--track", track, "--regions", rg];
    let (code, human, err) = raygait(&fit, Some(&dir));
    assert_eq!(code, 0, "{err}");
    assert!(
        human.lines().any(|l| l
            .starts_with("FEASIBLE at the mean limits (k = 0); probability every region holds 0.")),
        "{human}"
    );
    let (_, json, _) = raygait(&[&fit[..], &["--json"]].concat(), Some(&dir));
    std::fs::write(dir.join("fit.json"), json).expect("write");
    let (code, human, err) = raygait(
        &[
            "maxamp",
            "--skeleton",
            sk,
            "--regions",
            rg,
            "--gait",
            "fit.json",
        ],
        Some(&dir),
    );
    assert_eq!(code, 0, "{err}");
    assert!(
        human.lines().any(|l| l.starts_with(
            "given gait: FEASIBLE at the mean limits (k = 0); probability every region holds 0."
        )),
        "{human}"
    );
}
