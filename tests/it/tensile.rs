//! Tensile tests to regional limits: failure detection on hand-made curves,
//! record input and its errors, the statistics against independently
//! computed values, the shipped synthetic set, the command and its outputs.

use crate::common::{raygait, shipped, temp_dir};
use raygait::analysis::tensile::stats::{anova, summary, welch};
use raygait::analysis::tensile::{detect_failure, NoFailure};
use raygait::error::InputError;
use raygait::io::tensile::{load_tests, read_record};
use raygait::model::regions::RegionSet;
use raygait::solvers::rng::SplitMix64;
use raygait::studies::problem::{load_problem, run_problem, Problem};
use raygait::studies::tensile::{run_limits, LimitsOutput};
use std::path::{Path, PathBuf};

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs().max(1e-300)
}

#[test]
fn failure_at_a_row_exactly_at_40_percent_is_that_row() {
    let strain = [0.0, 0.01, 0.02, 0.03, 0.04, 0.05];
    let load = [0.0, 5.0, 10.0, 7.0, 4.0, 1.0];
    let f = detect_failure(&strain, &load, 0.4).expect("fails");
    assert_eq!(f.peak_index, 2);
    assert_eq!(f.peak_load_n, 10.0);
    assert_eq!(f.threshold_n, 4.0);
    assert_eq!(f.failure_index, 4);
    assert_eq!(f.at, 1.0);
    assert_eq!(f.failure_strain, 0.04);
}

#[test]
fn failure_strain_is_interpolated_to_exactly_40_percent() {
    // Threshold 4 N lies halfway between 6 N (strain 0.03) and 2 N (0.04).
    let strain = [0.0, 0.01, 0.02, 0.03, 0.04];
    let load = [0.0, 5.0, 10.0, 6.0, 2.0];
    let f = detect_failure(&strain, &load, 0.4).expect("fails");
    assert_eq!(f.failure_index, 4);
    assert!((f.failure_strain - 0.035).abs() < 1e-15, "{f:?}");
    assert!((f.interpolate(&[0.0, 1.0, 2.0, 3.0, 4.0]) - 3.5).abs() < 1e-15);
}

#[test]
fn noise_around_the_peak_does_not_count_as_failure() {
    // A local maximum (9.5) before the global peak (10), dips to 8.9 and 9.2
    // around it, a slow fall through 4.2 and the first value <= 4 at 3.0.
    let load = [
        0.0, 4.0, 8.0, 9.5, 8.9, 10.0, 9.2, 9.9, 7.0, 5.0, 4.2, 3.0, 1.0,
    ];
    let strain: Vec<f64> = (0..load.len()).map(|i| 0.01 * i as f64).collect();
    let f = detect_failure(&strain, &load, 0.4).expect("fails");
    assert_eq!(f.peak_index, 5);
    assert_eq!(f.failure_index, 11);
    let expected = 0.10 + (4.2 - 4.0) / (4.2 - 3.0) * 0.01;
    assert!((f.failure_strain - expected).abs() < 1e-15, "{f:?}");
    // A dip below 40% of the final peak before that peak is not a failure.
    let load = [0.0, 3.0, 1.0, 6.0, 10.0, 3.0];
    let f = detect_failure(&[0.0, 0.1, 0.2, 0.3, 0.4, 0.5], &load, 0.4).expect("fails");
    assert_eq!((f.peak_index, f.failure_index), (4, 5));
}

#[test]
fn seeded_noisy_curves_fail_where_the_clean_curve_crosses_40_percent() {
    // Clean curve: rises linearly to 1 at strain 0.08, falls linearly to 0 at
    // 0.12, so it crosses 0.4 at 0.104. Noise of at most 3% of the peak moves
    // the threshold by at most 1.2% and the crossing by at most
    // (0.03 + 0.4*0.03) / 25 per unit strain of slope, plus one row spacing.
    let mut rng = SplitMix64(7);
    for _ in 0..50 {
        let n = 600;
        let strain: Vec<f64> = (0..n).map(|i| 0.14 * i as f64 / (n - 1) as f64).collect();
        let load: Vec<f64> = strain
            .iter()
            .map(|&e| {
                let clean = if e <= 0.08 {
                    e / 0.08
                } else {
                    (1.0 - (e - 0.08) / 0.04).max(0.0)
                };
                clean + rng.range(-0.03, 0.03)
            })
            .collect();
        let f = detect_failure(&strain, &load, 0.4).expect("fails");
        let slack = (0.03 + 0.4 * 0.06) / 25.0 + 0.14 / (n - 1) as f64;
        assert!(
            (f.failure_strain - 0.104).abs() <= slack,
            "{} vs 0.104",
            f.failure_strain
        );
        assert!(load[f.peak_index] >= 0.97 && strain[f.peak_index] < 0.09);
    }
}

#[test]
fn a_load_that_never_drops_to_40_percent_is_no_failure() {
    let e = detect_failure(&[0.0, 0.1, 0.2, 0.3], &[0.0, 10.0, 6.0, 4.5], 0.4);
    assert_eq!(
        e,
        Err(NoFailure::NeverDrops {
            peak_index: 1,
            lowest_index: 3
        })
    );
    let e = detect_failure(&[0.0, 0.1], &[0.0, -1.0], 0.4);
    assert_eq!(e, Err(NoFailure::NoPeakLoad { largest: 0.0 }));
}

fn bad(name: &str) -> PathBuf {
    shipped(&format!("tests/data/bad/{name}"))
}

fn refuse_record(name: &str) -> (InputError, String) {
    let p = bad(name);
    let result = read_record(&p, None).and_then(|s| s.failure().map(|_| ()));
    let e = result.expect_err("refused");
    let msg = e.to_string();
    assert!(msg.contains(name), "the message names the file: {msg}");
    (e.input_error().cloned().expect("an input error"), msg)
}

#[test]
fn a_record_that_never_fails_is_refused_naming_its_last_row_and_peak() {
    let (e, msg) = refuse_record("tensile_never_fails.csv");
    assert!(
        matches!(e, InputError::NoFailure { peak, peak_line: 12, lowest, .. } if peak == 10.0 && lowest == 6.0),
        "{e:?}"
    );
    assert!(msg.contains("tensile_never_fails.csv:15:"), "{msg}");
    assert!(msg.contains("never drops to 40%"), "{msg}");
}

#[test]
fn time_going_back_is_refused_at_its_row() {
    let (e, msg) = refuse_record("tensile_time_backwards.csv");
    assert_eq!(
        e,
        InputError::TimeNotIncreasing {
            time: 25.0,
            previous: 30.0,
            previous_line: 10
        }
    );
    assert!(msg.contains("tensile_time_backwards.csv:11:"), "{msg}");
}

#[test]
fn a_negative_gauge_length_in_the_header_is_refused_at_its_line() {
    let (e, msg) = refuse_record("tensile_negative_gauge.csv");
    assert!(
        matches!(e, InputError::OutOfRange { ref item, ref value, .. } if item == "gauge_length_mm" && value == "-42"),
        "{e:?}"
    );
    assert!(msg.contains("tensile_negative_gauge.csv:2:"), "{msg}");
}

#[test]
fn a_negative_gauge_length_in_the_sidecar_is_refused_at_its_line() {
    let e = load_tests(&[bad("tensile_sidecar")]).expect_err("refused");
    let msg = e.to_string();
    assert!(
        matches!(e.input_error(), Some(InputError::OutOfRange { item, value, .. }) if item == "gauge_length_mm" && value == "-20"),
        "{e:?}"
    );
    assert!(msg.contains("samples.toml:5:"), "{msg}");
    assert!(msg.contains("tensile_plain.csv"), "names the record: {msg}");
}

#[test]
fn a_missing_displacement_column_is_refused_at_the_header() {
    let (e, msg) = refuse_record("tensile_missing_column.csv");
    assert!(
        matches!(e, InputError::MissingColumn { ref column, .. } if column == "displacement"),
        "{e:?}"
    );
    assert!(msg.contains("tensile_missing_column.csv:6:"), "{msg}");
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).expect("write");
    p
}

#[test]
fn header_units_are_converted_to_seconds_newtons_and_millimetres() {
    let dir = temp_dir("tensile-units");
    let p = write(
        &dir,
        "units.csv",
        "# gauge_length_mm: 20\n# species: s\n# fin: 1\n# region: A\n\
         \"Time (min)\",Force [kN],Crosshead (mm),Extension_um\n\
         0,0.001,0,100\n0.5,0.010,5,1100\n1.0,0.002,9,2100\n",
    );
    let s = read_record(&p, None).expect("read");
    let same = |a: &[f64], b: &[f64]| {
        a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-12)
    };
    assert!(same(&s.time_s, &[0.0, 30.0, 60.0]), "{:?}", s.time_s);
    assert!(same(&s.load_n, &[1.0, 10.0, 2.0]), "{:?}", s.load_n);
    assert!(
        same(&s.displacement_mm, &[0.1, 1.1, 2.1]),
        "{:?}",
        s.displacement_mm
    );
    assert_eq!(s.site, "A");
    let strain = s.strain();
    assert!((strain[2] - 0.1).abs() < 1e-15, "{strain:?}");
    for header in [
        "time_s,load (lbf),displacement_mm",
        "time_s,load_lbf,displacement_mm",
    ] {
        let w = write(&dir, "unit.csv", &format!("{header}\n0,0,0\n"));
        let e = read_record(&w, None).expect_err("refused");
        assert!(
            matches!(e.input_error(), Some(InputError::UnknownUnit { unit, .. }) if unit == "lbf"),
            "{e}"
        );
    }
}

#[test]
fn descriptors_must_be_given_and_agree() {
    let dir = temp_dir("tensile-desc");
    let rows = "time_s,load_N,displacement_mm\n0,0,0\n1,10,1\n2,1,2\n";
    let p = write(
        &dir,
        "a.csv",
        &format!("# species: s\n# fin: 1\n# site: A\n{rows}"),
    );
    let e = read_record(&p, None).expect_err("refused");
    assert!(
        matches!(e.input_error(), Some(InputError::MissingMetadata { key }) if key == "gauge_length_mm"),
        "{e}"
    );
    write(
        &dir,
        "samples.toml",
        "[[sample]]\nfile = \"a.csv\"\ngauge_length_mm = 20\nspecies = \"t\"\n",
    );
    let e = load_tests(std::slice::from_ref(&p)).expect_err("refused");
    assert!(
        matches!(e.input_error(), Some(InputError::MetadataConflict { key, header, header_line: 1, sidecar })
            if key == "species" && header == "s" && sidecar == "t"),
        "{e}"
    );
    assert!(e.to_string().contains("samples.toml:4"), "{e}");
    write(
        &dir,
        "samples.toml",
        "[[sample]]\nfile = \"a.csv\"\ngauge_length_mm = 20\nfin = 1\n",
    );
    let s = load_tests(std::slice::from_ref(&dir)).expect("read");
    assert_eq!(s.len(), 1);
    assert_eq!((s[0].gauge_length_mm, s[0].fin.as_str()), (20.0, "1"));
    write(&dir, "samples.toml", "[[sample]]\nfile = \"b.csv\"\n");
    let e = load_tests(&[dir]).expect_err("refused");
    assert!(
        matches!(e.input_error(), Some(InputError::MissingFile { .. })),
        "{e}"
    );
}

// Reference values from SciPy, independent of raygait: produced by
// `python3 tests/reference/tensile_reference.py` (Python 3.11.7, NumPy 2.4.6,
// SciPy 1.17.1), i.e. scipy.stats.ttest_ind(a, b, equal_var=False) and
// scipy.stats.f_oneway(*groups) on the samples below.
const HAND_A: [f64; 6] = [0.081, 0.094, 0.102, 0.117, 0.088, 0.109];
const HAND_B: [f64; 5] = [0.142, 0.171, 0.128, 0.199, 0.156];

#[test]
fn welch_t_test_matches_scipy_on_hand_made_samples() {
    let w = welch(&HAND_A, &HAND_B).expect("computed");
    assert!(close(w.t, -4.521924932439984, 1e-12), "t = {}", w.t);
    assert!(close(w.df, 5.582504763410924, 1e-12), "df = {}", w.df);
    assert!(close(w.p, 0.0047922270894179735, 1e-9), "p = {}", w.p);
    let back = welch(&HAND_B, &HAND_A).expect("computed");
    assert!(close(back.t, 4.521924932439984, 1e-12) && close(back.p, w.p, 1e-12));
    // By hand: the Welch-Satterthwaite df lies between min(n) - 1 and n_a + n_b - 2.
    assert!(w.df > 4.0 && w.df < 9.0);
    assert!(welch(&[0.1], &HAND_B).is_err());
    assert!(welch(&[0.1, 0.1], &[0.2, 0.2]).is_err());
}

#[test]
fn one_way_anova_matches_scipy_on_hand_made_groups() {
    let g: [&[f64]; 3] = [
        &[0.072, 0.065, 0.091, 0.080],
        &[0.095, 0.088, 0.101],
        &[0.112, 0.125, 0.104, 0.119, 0.108],
    ];
    let a = anova(&g).expect("computed");
    assert_eq!((a.df_between, a.df_within), (2, 9));
    assert!(close(a.f, 18.104857501344316, 1e-12), "F = {}", a.f);
    assert!(close(a.p, 0.0007007261591335281, 1e-9), "p = {}", a.p);
    // Total sum of squares splits into between and within (hand identity).
    let all: Vec<f64> = g.iter().flat_map(|x| x.iter().copied()).collect();
    let m = all.iter().sum::<f64>() / all.len() as f64;
    let sst: f64 = all.iter().map(|x| (x - m) * (x - m)).sum();
    assert!(close(a.ss_between + a.ss_within, sst, 1e-12));
    assert!(anova(&[&[0.1, 0.2]]).is_err());
    assert!(anova(&[&[0.1], &[0.2]]).is_err());
    let s = summary(&[2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0]).expect("some");
    assert!(close(s.sd, (32.0f64 / 7.0).sqrt(), 1e-15) && s.mean == 5.0);
}

fn shipped_outputs(dir: &Path) -> LimitsOutput {
    LimitsOutput {
        regions: dir.join("regions.toml"),
        plots: None,
        samples_csv: Some(dir.join("samples.csv")),
        json: Some(dir.join("limits.json")),
    }
}

fn shipped_sets() -> (Vec<PathBuf>, Vec<PathBuf>) {
    (
        vec![
            shipped("data/tensile/cownose"),
            shipped("data/tensile/atlantic"),
        ],
        vec![
            shipped("data/tensile/cownose/sites.toml"),
            shipped("data/tensile/atlantic/sites.toml"),
        ],
    )
}

#[test]
fn shipped_synthetic_set_statistics_match_an_independent_python_analysis() {
    // Reference: `python3 tests/reference/tensile_reference.py` (Python
    // 3.11.7, NumPy 2.4.6, SciPy 1.17.1) parses every shipped record itself,
    // detects failure with NumPy and runs scipy.stats.ttest_ind(equal_var=False)
    // and scipy.stats.f_oneway. No raygait code is involved.
    let dir = temp_dir("tensile-shipped");
    let (tests, sites) = shipped_sets();
    let out = run_limits(&tests, &sites, &shipped_outputs(&dir)).expect("analysed");
    let r = &out.analysis.report;
    assert_eq!(r.samples.len(), 60);
    let cownose = &r.species[0];
    let atlantic = &r.species[1];
    assert_eq!(
        (cownose.species.as_str(), cownose.n, cownose.fins),
        ("cownose", 40, 4)
    );
    assert_eq!(
        (atlantic.species.as_str(), atlantic.n, atlantic.fins),
        ("atlantic", 20, 5)
    );
    assert!(close(cownose.mean, 0.09867962920340576, 1e-12));
    assert!(close(cownose.sd, 0.02632304938585264, 1e-12));
    assert!(close(atlantic.mean, 0.1649106070857071, 1e-12));
    assert!(close(atlantic.sd, 0.049992662658020944, 1e-12));
    let p1 = &cownose.regions[0];
    assert_eq!((p1.name.as_str(), p1.n), ("P1", 4));
    assert!(close(p1.mean, 0.0717831503458762, 1e-12));
    assert!(close(p1.sd, 0.025915587823644982, 1e-12));
    let r4 = &atlantic.regions[3];
    assert_eq!((r4.name.as_str(), r4.n), ("4", 5));
    assert!(close(r4.mean, 0.2272698282089498, 1e-12));
    assert!(close(r4.sd, 0.03652288600858966, 1e-12));
    let a = cownose.anova.expect("computed");
    assert_eq!((a.df_between, a.df_within), (9, 30));
    assert!(close(a.f, 1.1338041995959567, 1e-10), "F = {}", a.f);
    assert!(close(a.p, 0.370692799531965, 1e-9), "p = {}", a.p);
    let a = atlantic.anova.expect("computed");
    assert_eq!((a.df_between, a.df_within), (3, 16));
    assert!(close(a.f, 6.500796918486022, 1e-10), "F = {}", a.f);
    assert!(close(a.p, 0.004395576501256141, 1e-9), "p = {}", a.p);
    let w = r.comparisons[0].welch.expect("computed");
    assert!(close(w.t, -5.552393679536473, 1e-10), "t = {}", w.t);
    assert!(close(w.df, 24.40424732766076, 1e-10), "df = {}", w.df);
    assert!(close(w.p, 9.763980614300342e-06, 1e-8), "p = {}", w.p);
}

#[test]
fn shipped_set_reproduces_the_designed_limits_it_was_drawn_to() {
    // The generator drew each region's failure strains to have exactly the
    // mean and SD of data/regions/*.toml; the curves are noisy and sampled,
    // so the measured sample means and SDs agree within 0.5% (means) and
    // 1% (SDs). (The region file written holds the fitted law's moments,
    // checked in failure_law.rs.)
    let dir = temp_dir("tensile-design");
    let (tests, sites) = shipped_sets();
    let report = run_limits(&tests, &sites, &shipped_outputs(&dir))
        .expect("analysed")
        .analysis
        .report;
    for (i, name) in ["cownose", "atlantic"].into_iter().enumerate() {
        let made = RegionSet::read(&dir.join(format!("regions_{name}.toml"))).expect("valid");
        let design =
            RegionSet::read(&shipped(&format!("data/regions/{name}.toml"))).expect("valid");
        assert_eq!(made.regions.len(), design.regions.len());
        let stats = &report.species[i].regions;
        for ((w, m), d) in made.regions.iter().zip(stats).zip(&design.regions) {
            assert_eq!((&w.name, w.n, &w.polygon), (&d.name, d.n, &d.polygon));
            assert_eq!((&m.name, m.n), (&d.name, d.n as usize));
            assert!(
                close(m.mean, d.mean, 5e-3),
                "{name} {}: {} vs {}",
                m.name,
                m.mean,
                d.mean
            );
            assert!(
                close(m.sd, d.sd, 1e-2),
                "{name} {}: {} vs {}",
                m.name,
                m.sd,
                d.sd
            );
        }
    }
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("limits.json")).expect("json"))
            .expect("parses");
    for key in ["failure_fraction", "samples", "species", "comparisons"] {
        assert!(json.get(key).is_some(), "{key}");
    }
    let csv = std::fs::read_to_string(dir.join("samples.csv")).expect("csv");
    assert_eq!(csv.lines().count(), 61);
}

#[test]
fn limits_command_writes_region_files_that_simulate_accepts() {
    let dir = temp_dir("tensile-cli");
    let out = dir.join("regions.toml");
    let (code, stdout, err) = raygait(
        &[
            "limits",
            "--tests",
            "data/tensile/cownose",
            "data/tensile/atlantic",
            "--sites",
            "data/tensile/cownose/sites.toml",
            "data/tensile/atlantic/sites.toml",
            "--out-file",
            out.to_str().unwrap(),
        ],
        None,
    );
    assert_eq!(code, 0, "{err}");
    assert!(
        stdout.contains("Welch t-test cownose vs atlantic: t = -5.552"),
        "{stdout}"
    );
    assert!(stdout.contains("F(3, 16) = 6.501"), "{stdout}");
    for f in [
        "curves_cownose",
        "bars_cownose",
        "curves_atlantic",
        "bars_atlantic",
    ] {
        for ext in ["svg", "png"] {
            let p = dir.join(format!("{f}.{ext}"));
            assert!(
                std::fs::metadata(&p).expect("figure").len() > 1000,
                "{}",
                p.display()
            );
        }
    }
    for (name, skeleton) in [("cownose", "cownose"), ("atlantic", "atlantic")] {
        let regions = dir.join(format!("regions_{name}.toml"));
        let (code, stdout, err) = raygait(
            &[
                "simulate",
                "--skeleton",
                &format!("data/skeletons/{skeleton}.csv"),
                "--theta-max",
                "1.45",
                "--nc",
                "0.2",
                "--ns",
                "0.2",
                "--delta",
                "0.5",
                "--steps",
                "20",
                "--json",
                "--regions",
                regions.to_str().unwrap(),
            ],
            None,
        );
        assert_eq!(code, 0, "{err}");
        let v: serde_json::Value = serde_json::from_str(&stdout).expect("json");
        assert!(v["feasible"].is_boolean(), "{stdout}");
    }
    let (code, _, err) = raygait(
        &[
            "limits",
            "--tests",
            "tests/data/bad/tensile_never_fails.csv",
            "--sites",
            "data/tensile/cownose/sites.toml",
            "--out-file",
            dir.join("never.toml").to_str().unwrap(),
        ],
        None,
    );
    assert_eq!(code, 1);
    assert!(err.contains("tensile_never_fails.csv:15:"), "{err}");
    assert!(
        !dir.join("never.toml").exists(),
        "nothing written on refusal"
    );
}

#[test]
fn samples_of_an_undescribed_species_or_site_are_refused() {
    let dir = temp_dir("tensile-sites");
    let sites = write(
        &dir,
        "sites.toml",
        "species = \"cownose\"\n[[site]]\nname = \"Q\"\npolygon = [[0, 0], [1, 0], [1, 1]]\n",
    );
    let out = LimitsOutput {
        regions: dir.join("r.toml"),
        ..LimitsOutput::default()
    };
    let rec = shipped("data/tensile/cownose/cownose_F1_P1.csv");
    let e = run_limits(std::slice::from_ref(&rec), &[sites], &out).expect_err("refused");
    assert!(
        matches!(e.input_error(), Some(InputError::UnknownSite { site, .. }) if site == "P1"),
        "{e}"
    );
    let atlantic = shipped("data/tensile/atlantic/sites.toml");
    let e = run_limits(&[rec], &[atlantic], &out).expect_err("refused");
    assert!(
        matches!(e.input_error(), Some(InputError::UnknownSpecies { species, .. }) if species == "cownose"),
        "{e}"
    );
}

#[test]
fn limits_synth_regenerates_the_shipped_set_byte_for_byte() {
    let dir = temp_dir("tensile-synth");
    let (code, _, err) = raygait(&["limits", "synth", "--out", "data/tensile"], Some(&dir));
    assert_eq!(code, 0, "{err}");
    let mut count = 0;
    for species in ["cownose", "atlantic"] {
        let shipped_dir = shipped(&format!("data/tensile/{species}"));
        let mut names: Vec<_> = std::fs::read_dir(&shipped_dir)
            .expect("shipped")
            .map(|e| e.expect("entry").file_name())
            .collect();
        names.sort();
        for n in names {
            let made = std::fs::read(dir.join("data/tensile").join(species).join(&n));
            let made = made.unwrap_or_else(|_| panic!("{n:?} is not generated"));
            let ship = std::fs::read(shipped_dir.join(&n)).expect("shipped");
            assert!(
                made == ship,
                "{species}/{n:?} differs from what the generator makes"
            );
            assert!(String::from_utf8_lossy(&ship).starts_with("# SYNTHETIC"));
            count += 1;
        }
    }
    assert_eq!(count, 40 + 20 + 2 + 1);
}

#[test]
fn limits_problem_writes_its_outputs() {
    let mut lp = load_problem(&shipped("problems/limits_synthetic.toml")).expect("loads");
    let dir = temp_dir("tensile-problem");
    match &mut lp.problem {
        Problem::Limits(p) => {
            p.output_dir = Some(dir.clone());
            p.plots = false;
        }
        _ => panic!("kind is limits"),
    }
    let lines = run_problem(&lp).expect("runs");
    assert!(
        lines.iter().any(|l| l.contains("Welch t-test")),
        "{lines:?}"
    );
    for f in [
        "regions_cownose.toml",
        "regions_atlantic.toml",
        "limits.json",
        "samples.csv",
    ] {
        assert!(dir.join(f).is_file(), "{f}");
    }
}
