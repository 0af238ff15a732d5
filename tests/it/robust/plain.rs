//! Issue 29, items 12 and 13: messages that name the real fault (a TOML
//! `nan`, JSON given as TOML, too few hydro steps, a huge path, a tiny
//! fps or period), and small faults that used to pass in silence (a tidy
//! track's likelihood column, a constant track, a Sobol count that is not
//! a power of two, 3-component vertices, `individual` on a single-animal
//! file, a station as rest plane, a problem writing into its own folder,
//! escape sequences in a title, a skeleton in metres).

use super::refused;
use crate::common::{raygait, shipped, temp_dir};
use std::path::Path;

fn s(p: &Path) -> String {
    p.display().to_string()
}

/// A string that lives as long as the test binary (for argument lists).
fn leak(s: &str) -> &'static str {
    Box::leak(s.to_string().into_boxed_str())
}

fn gait_flags() -> Vec<&'static str> {
    super::cli_props::GAIT.to_vec()
}

#[test]
fn a_toml_nan_or_inf_in_a_gait_file_is_named_as_such_at_its_line() {
    let dir = temp_dir("plain-nan");
    let sk = s(&shipped("data/skeletons/cownose.csv"));
    for (value, shown) in [("nan", "NaN"), ("inf", "inf"), ("-inf", "-inf")] {
        let g = dir.join("g.toml");
        std::fs::write(
            &g,
            format!("nc = 0.2\ntheta_max_deg = {value}\nns = 0.2\ndelta_deg = 0.5\n"),
        )
        .expect("write");
        let gf = s(&g);
        let err = refused(
            &["simulate", "--skeleton", &sk, "--gait", &gf],
            &[&format!("{gf}:2:"), &format!("`theta_max_deg` is {shown}")],
        );
        assert!(!err.contains("null"), "{err}");
    }
}

#[test]
fn json_given_as_a_toml_problem_is_called_json() {
    let dir = temp_dir("plain-json");
    let p = dir.join("p.toml");
    std::fs::write(&p, "{\"kind\": \"maxamp\", \"skeleton\": \"s.csv\"}\n").expect("write");
    refused(
        &["run", &s(&p)],
        &[&s(&p), "looks like JSON", "read as TOML"],
    );
}

#[test]
fn too_few_hydro_steps_are_blamed_on_the_steps() {
    let sk = s(&shipped("data/skeletons/cownose.csv"));
    let mut args = vec![
        "hydro",
        "--skeleton",
        &sk,
        "--speed",
        "0.7",
        "--frequency",
        "1.4",
    ];
    args.extend(gait_flags());
    for steps in ["0", "6"] {
        let mut a = args.clone();
        a.extend(["--steps", steps]);
        let err = refused(&a, &["`steps`", "give at least 7 steps"]);
        assert!(!err.contains("`harmonics`"), "{err}");
    }
    args.extend(["--steps", "7"]);
    let (code, _, err) = raygait(&args, None);
    assert_eq!(code, 0, "7 steps resolve 3 harmonics: {err}");
}

#[test]
fn a_huge_path_is_shown_by_its_start_length_and_name() {
    let long = "d".repeat(100_000) + ".csv";
    let mut args = vec!["simulate", "--skeleton", long.as_str()];
    args.extend(gait_flags());
    let err = refused(&args, &["(100004 characters, file name"]);
    assert!(err.len() < 2_000, "{} bytes", err.len());
}

#[test]
fn a_tiny_fps_or_period_is_refused_by_its_bound_in_short_form() {
    let sk = s(&shipped("data/skeletons/cownose.csv"));
    let dlc = leak(&s(&shipped("data/tracks/dlc_example.csv")));
    let cfg = s(&shipped("data/tracks/dlc_example.toml"));
    let tidy = leak(&s(&shipped("data/tracks/cownose.csv")));
    let fit = |track: &'static str| vec!["fit", "--skeleton", leak(&sk), "--track", track];
    let mut a = fit(dlc);
    a.extend(["--dlc-config", cfg.as_str(), "--fps", "5e-324"]);
    let err = refused(&a, &["`fps`", "5e-324 is outside"]);
    assert!(!err.contains("appears twice"), "{err}");
    for (period, shown) in [("1e-308", "1e-308"), ("2e4", "20000")] {
        let mut a = fit(tidy);
        a.extend(["--period", period]);
        let err = refused(
            &a,
            &[
                "`period`",
                &format!("{shown} is outside 0.001 s to 10000 s"),
            ],
        );
        assert!(!err.contains("start point"), "{err}");
    }
    let mut a = fit(tidy);
    a.extend(["--bounds", "period=1e-9:1"]);
    refused(&a, &["`period`", "1e-9 is outside"]);
}

#[test]
fn a_tidy_tracks_likelihood_column_is_cut_by_the_likelihood_cutoff() {
    let dir = temp_dir("plain-likelihood");
    let p = dir.join("t.csv");
    let mut text = String::from("t,station,z,likelihood\n");
    for k in 0..10 {
        for (c, l) in [(0.25, 0.9), (0.75, if k % 3 == 0 { 0.2 } else { 0.95 })] {
            text += &format!("{},{c},{},{l}\n", k as f64 * 0.1, (k as f64).sin());
        }
    }
    std::fs::write(&p, text).expect("write");
    let info = |extra: &[&str]| {
        let f = s(&p);
        let mut a = vec!["track", "info", "--track", f.as_str()];
        a.extend(extra);
        let (code, out, err) = raygait(&a, None);
        assert_eq!(code, 0, "{err}");
        out
    };
    assert!(info(&[]).contains("20 usable samples, 0 masked"));
    // Frames 0, 3, 6 and 9 of station 0.75 are below 0.5.
    let cut = info(&["--likelihood-cutoff", "0.5"]);
    assert!(cut.contains("16 usable samples, 4 masked"), "{cut}");
    assert!(cut.contains("station 0.75: 6 usable, 4 masked"), "{cut}");
    // A cutoff above every likelihood of a station (0.25's are all 0.9)
    // leaves it empty: refused.
    let f = s(&p);
    refused(
        &[
            "track",
            "info",
            "--track",
            &f,
            "--likelihood-cutoff",
            "0.92",
        ],
        &[&f, "station 0.25: no usable sample"],
    );
    // A track without a likelihood column has nothing to cut.
    let plain = s(&shipped("data/tracks/cownose.csv"));
    refused(
        &[
            "track",
            "info",
            "--track",
            &plain,
            "--likelihood-cutoff",
            "0.5",
        ],
        &["`likelihood_cutoff`", "no likelihood column"],
    );
}

#[test]
fn a_track_that_does_not_move_is_refused_not_fitted_to_nan() {
    let dir = temp_dir("plain-constant");
    let p = dir.join("t.csv");
    let mut text = String::from("t,station,z\n");
    for k in 0..40 {
        text += &format!("{},0.5,3.25\n", k as f64 * 0.05);
    }
    std::fs::write(&p, text).expect("write");
    let sk = s(&shipped("data/skeletons/cownose.csv"));
    let f = s(&p);
    let err = refused(
        &["fit", "--skeleton", &sk, "--track", &f, "--period", "1"],
        &[&f, "does not move"],
    );
    assert!(!err.contains("NaN"), "{err}");
}

#[test]
fn a_sobol_count_that_is_not_a_power_of_two_is_refused() {
    let sk = s(&shipped("data/skeletons/cownose.csv"));
    let sobol = |n: &str| {
        vec![
            "sensitivity".to_string(),
            "sobol".into(),
            "--skeleton".into(),
            sk.clone(),
            "--range".into(),
            "theta_max=1:2,nc=0:1".into(),
            "--ns".into(),
            "0.3".into(),
            "--samples".into(),
            n.into(),
            "--bootstrap".into(),
            "20".into(),
            "--steps".into(),
            "16".into(),
        ]
    };
    for (n, says) in [("3", "give 2 or 4"), ("100", "give 64 or 128")] {
        let a = sobol(n);
        let a: Vec<&str> = a.iter().map(String::as_str).collect();
        refused(&a, &["`samples`", "not a power of two", says]);
    }
    let a = sobol("4");
    let a: Vec<&str> = a.iter().map(String::as_str).collect();
    let (code, _, err) = raygait(&a, None);
    assert_eq!(code, 0, "{err}");
}

#[test]
fn a_vertex_with_three_numbers_is_refused_at_its_line() {
    let dir = temp_dir("plain-vertex");
    let text = std::fs::read_to_string(shipped("data/regions/cownose.toml")).expect("regions");
    let line = text
        .lines()
        .position(|l| l.starts_with("polygon"))
        .expect("a polygon")
        + 1;
    let forged: String = text
        .lines()
        .enumerate()
        .map(|(i, l)| match i + 1 == line {
            true => l.replacen("[0, 0]", "[0, 0, 5]", 1) + "\n",
            false => l.to_string() + "\n",
        })
        .collect();
    assert_ne!(forged, text, "the first polygon starts at [0, 0]");
    let p = dir.join("r.toml");
    std::fs::write(&p, forged).expect("write");
    let e = raygait::model::regions::RegionSet::read(&p).expect_err("refused");
    let msg = e.to_string();
    assert!(
        msg.starts_with(&format!("{}:{line}:", p.display())),
        "{msg}"
    );
    assert!(msg.contains("vertex 1 has 3 numbers"), "{msg}");
}

#[test]
fn dlc_individual_on_a_single_animal_file_and_a_station_as_rest_plane_are_refused() {
    let sk = s(&shipped("data/skeletons/cownose.csv"));
    let dlc = s(&shipped("data/tracks/dlc_example.csv"));
    let cfg = s(&shipped("data/tracks/dlc_example.toml"));
    let base = ["track", "info", "--track", &dlc, "--dlc-config", &cfg];
    let mut a = base.to_vec();
    a.extend(["--dlc-individual", "ray1"]);
    refused(&a, &[&dlc, "`ray1`", "single-animal file"]);
    // The example's sidecar sets zero_px; a reference replaces it.
    let dir = temp_dir("plain-reference");
    let side = std::fs::read_to_string(&cfg).expect("sidecar");
    let side = side.replace("zero_px = 400.0", "reference = \"edge1\"");
    let c2 = dir.join("c.toml");
    std::fs::write(&c2, side).expect("write");
    let c2 = s(&c2);
    refused(
        &[
            "fit",
            "--skeleton",
            &sk,
            "--track",
            &dlc,
            "--dlc-config",
            &c2,
        ],
        &["`reference`", "`edge1` is also a station"],
    );
}

#[test]
fn a_problem_may_not_write_into_its_own_folder() {
    let dir = temp_dir("plain-own-folder");
    let sk = s(&shipped("data/skeletons/cownose.csv"));
    for out in ["", ".", "..", "sub/.."] {
        let p = dir.join("p.toml");
        std::fs::write(
            &p,
            format!(
                "kind = \"simulate\"\nskeleton = '{sk}'\noutput_dir = '{out}'\npositions_csv = true\n[gait]\ntheta_max_deg = 1.45\nnc = 0.2\nns = 0.2\ndelta_deg = 0.5\n"
            ),
        )
        .expect("write");
        std::fs::create_dir_all(dir.join("sub")).expect("mkdir");
        let before = listing(&dir);
        refused(&["run", &s(&p)], &[&s(&p), "output_dir: is"]);
        assert_eq!(listing(&dir), before, "output_dir = {out:?} wrote nothing");
    }
}

fn listing(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .expect("list")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn a_title_with_escape_sequences_reaches_the_terminal_escaped() {
    let dir = temp_dir("plain-title");
    let sk = s(&shipped("data/skeletons/cownose.csv"));
    let p = dir.join("p.toml");
    std::fs::write(
        &p,
        format!(
            "kind = \"simulate\"\ntitle = \"\\u001b[2J\\u001b[31mred \\\"fin\\\"\"\nskeleton = '{sk}'\noutput_dir = 'out'\n[gait]\ntheta_max_deg = 1.45\nnc = 0.2\nns = 0.2\ndelta_deg = 0.5\n"
        ),
    )
    .expect("write");
    let (code, out, err) = raygait(&["run", &s(&p)], None);
    assert_eq!(code, 0, "{err}");
    assert!(
        !out.contains('\u{1b}') && !err.contains('\u{1b}'),
        "{out:?}"
    );
    assert!(out.contains("\\u{1b}[2J\\u{1b}[31mred \"fin\""), "{out}");
}

#[test]
fn a_skeleton_in_metres_is_read_with_a_warning() {
    let dir = temp_dir("plain-metres");
    let text = std::fs::read_to_string(shipped("data/skeletons/cownose.csv")).expect("csv");
    let mut scaled = String::new();
    for l in text.lines() {
        let f: Vec<&str> = l.split(',').collect();
        match f.len() == 5 && f[2].parse::<f64>().is_ok() {
            true => {
                let m = |v: &str| v.parse::<f64>().expect("mm") / 1000.0;
                scaled += &format!("{},{},{},{},{}\n", f[0], f[1], m(f[2]), m(f[3]), m(f[4]));
            }
            false => scaled += &format!("{l}\n"),
        }
    }
    let p = dir.join("m.csv");
    std::fs::write(&p, scaled).expect("write");
    let mut a = vec!["simulate", "--skeleton"];
    let f = s(&p);
    a.push(&f);
    a.extend(gait_flags());
    let (code, _, err) = raygait(&a, None);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("warning:") && err.contains("scale it by 1000"),
        "{err}"
    );
    let mut a = vec!["simulate", "--skeleton"];
    let mm = s(&shipped("data/skeletons/cownose.csv"));
    a.push(&mm);
    a.extend(gait_flags());
    let (_, _, err) = raygait(&a, None);
    assert!(!err.contains("scale it"), "{err}");
}
