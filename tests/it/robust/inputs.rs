//! Inputs that parse but cannot be right (issue 12, section 4): reversed
//! and crossing radials, a flatness tolerance that is not a number; tensile
//! records with a tiny gauge length, a stuck or reversed extensometer, a
//! failure strain <= 0 or an unknown unit; statistics that would hand statrs
//! a NaN.

use crate::common::{raygait, shipped, temp_dir};
use raygait::analysis::tensile::stats::{anova, welch};
use raygait::error::InputError;
use raygait::io::skeleton::read_skeleton;
use raygait::io::tensile::read_record;
use raygait::model::skeleton::SkeletonOptions;
use std::path::{Path, PathBuf};

/// The shipped cownose skeleton with `edit` applied to each data row
/// (radial, joint, x, y, z as text); returns the file and the 1-based line
/// of every row, by (radial, joint).
fn edited(
    dir: &Path,
    edit: impl Fn(&mut Vec<String>, &[Vec<String>]),
) -> (PathBuf, Vec<(u32, u32, usize)>) {
    let text = std::fs::read_to_string(shipped("data/skeletons/cownose.csv")).expect("read");
    let rows: Vec<Vec<String>> = text
        .lines()
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect();
    let mut out = String::new();
    let mut lines = Vec::new();
    for (i, row) in rows.iter().enumerate() {
        let mut row = row.clone();
        if row.len() == 5 && row[0].parse::<u32>().is_ok() {
            edit(&mut row, &rows);
            lines.push((
                row[0].parse().expect("r"),
                row[1].parse().expect("j"),
                i + 1,
            ));
        }
        out.push_str(&row.join(","));
        out.push('\n');
    }
    let p = dir.join("edited.csv");
    std::fs::write(&p, out).expect("write");
    (p, lines)
}

fn line_of(lines: &[(u32, u32, usize)], radial: u32, joint: u32) -> usize {
    lines
        .iter()
        .find(|l| (l.0, l.1) == (radial, joint))
        .expect("row")
        .2
}

fn joint_count(rows: &[Vec<String>], radial: &str) -> u32 {
    rows.iter()
        .filter(|r| r.len() == 5 && r[0] == radial)
        .count() as u32
}

#[test]
fn a_reversed_radial_is_refused_at_its_root_line() {
    let dir = temp_dir("reversed-radial");
    let (p, lines) = edited(&dir, |row, rows| {
        if row[0] == "5" {
            let n = joint_count(rows, "5");
            row[1] = (n - 1 - row[1].parse::<u32>().expect("joint")).to_string();
        }
    });
    let e = read_skeleton(&p, SkeletonOptions::default()).expect_err("refused");
    assert!(
        matches!(
            e.input_error(),
            Some(InputError::RootNotInnermost { radial: 5, .. })
        ),
        "{e:?}"
    );
    let at = format!("{}:{}: radial 5", p.display(), line_of(&lines, 5, 0));
    assert!(e.to_string().starts_with(&at), "{e}");
    // The shipped skeletons all number their radials from the root.
    for name in ["cownose", "atlantic"] {
        read_skeleton(
            &shipped(&format!("data/skeletons/{name}.csv")),
            SkeletonOptions::default(),
        )
        .expect("shipped skeleton");
    }
}

#[test]
fn radials_that_cross_in_the_rest_pose_are_refused_or_warned_about_behind_a_flag() {
    let dir = temp_dir("crossing-radials");
    // Radials 10 and 11 trade their joints from joint 10 outward: segment
    // 10 of each runs from its own joint 9 to the other's joint 10, so the
    // two segments cross and nothing else does.
    let (p, lines) = edited(&dir, |row, rows| {
        let joint: u32 = row[1].parse().expect("joint");
        let other = match row[0].as_str() {
            "10" => "11",
            "11" => "10",
            _ => return,
        };
        if joint >= 10 && joint < joint_count(rows, other) {
            let twin = rows
                .iter()
                .find(|r| r.len() == 5 && r[0] == other && r[1] == row[1])
                .expect("twin joint");
            row[2..].clone_from_slice(&twin[2..]);
        }
    });
    let e = read_skeleton(&p, SkeletonOptions::default()).expect_err("refused");
    match e.input_error() {
        Some(InputError::CrossingRadials {
            radial,
            segment,
            other,
            other_segment,
            ..
        }) => assert_eq!(
            (*radial, *segment, *other, *other_segment),
            (10, 10, 11, 10)
        ),
        other => panic!("crossing radials, not {other:?}"),
    }
    let at = format!("{}:{}: radial 10", p.display(), line_of(&lines, 10, 10));
    assert!(e.to_string().starts_with(&at), "{e}");
    let opts = SkeletonOptions {
        allow_crossing: true,
        ..SkeletonOptions::default()
    };
    let (_, warnings) = read_skeleton(&p, opts).expect("accepted behind the flag");
    assert!(
        warnings.iter().any(|w| w.contains("crosses radial 11")),
        "{warnings:?}"
    );
    let skel = p.display().to_string();
    let (code, _, err) = raygait(&["skeleton", "info", "--skeleton", &skel], None);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("--allow-crossing-radials"), "{err}");
    let (code, out, err) = raygait(
        &[
            "skeleton",
            "info",
            "--skeleton",
            &skel,
            "--allow-crossing-radials",
        ],
        None,
    );
    assert_eq!(code, 0, "{out}{err}");
    assert!(
        err.contains("warning: ") && err.contains("crosses radial 11"),
        "{err}"
    );
}

#[test]
fn a_flatness_tolerance_that_is_nan_infinite_or_negative_is_refused() {
    let good = shipped("data/skeletons/cownose.csv");
    for tol in [f64::NAN, f64::INFINITY, -1.0] {
        let opts = SkeletonOptions {
            max_rest_z: Some(tol),
            ..SkeletonOptions::default()
        };
        let e = read_skeleton(&good, opts).expect_err("refused");
        assert!(e.to_string().contains("max-rest-z"), "{e}");
    }
    for tol in ["nan", "inf", "-1"] {
        let (code, out, err) = raygait(
            &[
                "skeleton",
                "info",
                "--skeleton",
                "data/skeletons/cownose.csv",
                "--max-rest-z",
                tol,
            ],
            None,
        );
        assert_eq!(code, 1, "{tol}: {out}{err}");
        assert!(err.contains("`max-rest-z`"), "{err}");
    }
    let zero = SkeletonOptions {
        max_rest_z: Some(0.0),
        ..SkeletonOptions::default()
    };
    read_skeleton(&good, zero).expect("0 mm: the shipped rest pose is exactly flat");
}

/// A record of three rows with the given gauge length and displacements.
fn record(dir: &Path, gauge: &str, header: &str, disp: [&str; 3]) -> PathBuf {
    let p = dir.join("r.csv");
    let text = format!(
        "# gauge_length_mm: {gauge}\n# species: s\n# fin: 1\n# site: A\n{header}\n\
         0,0,{}\n1,10,{}\n2,1,{}\n",
        disp[0], disp[1], disp[2]
    );
    std::fs::write(&p, text).expect("write");
    p
}

const HEADER: &str = "time_s,load_N,displacement_mm";

#[test]
fn a_gauge_length_too_small_for_its_strains_is_refused_at_the_row_not_panicked_on() {
    let dir = temp_dir("tiny-gauge");
    // 1e-300 mm is below the plausible range (issue 29): refused at its line.
    let p = record(&dir, "1e-300", HEADER, ["0", "1", "2"]);
    let e = read_record(&p, None).expect_err("refused");
    assert!(
        matches!(e.input_error(), Some(InputError::OutOfRange { item, .. }) if item == "gauge_length_mm"),
        "{e:?}"
    );
    assert!(
        e.to_string().starts_with(&format!("{}:1:", p.display())),
        "{e}"
    );
    // The smallest plausible gauge with strains past 1000%: at the row.
    let p = record(&dir, "1", HEADER, ["0", "10", "20"]);
    let e = read_record(&p, None).expect_err("refused");
    assert!(
        matches!(e.input_error(), Some(InputError::StrainTooLarge { gauge, .. }) if *gauge == 1.0),
        "{e:?}"
    );
    assert!(
        e.to_string().starts_with(&format!("{}:8:", p.display())),
        "{e}"
    );
    let (code, out, err) = raygait(
        &[
            "limits",
            "--tests",
            p.to_str().expect("utf-8"),
            "--sites",
            "data/tensile/cownose/sites.toml",
            "--no-plots",
            "--out-file",
            dir.join("regions.toml").to_str().expect("utf-8"),
        ],
        None,
    );
    assert_eq!(code, 1, "{out}{err}");
    assert!(!err.contains("panicked"), "{err}");
    // 1000% is the most a record may reach; just under it is read.
    let p = record(&dir, "1", HEADER, ["0", "5", "9.95"]);
    read_record(&p, None).expect("strain 9.95");
}

#[test]
fn an_extensometer_that_never_rises_or_ends_below_its_start_is_refused_at_its_row() {
    let dir = temp_dir("stuck-extensometer");
    for disp in [["0", "0", "0"], ["0", "-1", "-2"]] {
        let p = record(&dir, "20", HEADER, disp);
        let e = read_record(&p, None).expect_err("refused");
        assert!(
            matches!(
                e.input_error(),
                Some(InputError::DisplacementNeverRises { .. })
            ),
            "{e:?}"
        );
        assert!(
            e.to_string().starts_with(&format!("{}:6:", p.display())),
            "{e}"
        );
    }
    // It rises to the peak and falls back below its start by the failure
    // row: the failure strain is -0.05, refused at the failure row.
    let p = record(&dir, "20", HEADER, ["0", "1", "-1"]);
    let e = read_record(&p, None)
        .expect("read")
        .failure()
        .expect_err("refused");
    assert!(
        matches!(
            e.input_error(),
            Some(InputError::FailureStrainNotPositive { strain }) if *strain < 0.0
        ),
        "{e:?}"
    );
    assert!(
        e.to_string().starts_with(&format!("{}:8:", p.display())),
        "{e}"
    );
}

#[test]
fn an_unknown_unit_suffix_of_any_length_is_refused() {
    let dir = temp_dir("unit-suffix");
    for (header, unit) in [
        ("time_s,load_N,displacement_inches", "inches"),
        ("time_hours,load_N,displacement_mm", "hours"),
        ("time_s,load_kgf,displacement_mm", "kgf"),
    ] {
        let p = record(&dir, "20", header, ["0", "1", "2"]);
        let e = read_record(&p, None).expect_err("refused");
        assert!(
            matches!(e.input_error(), Some(InputError::UnknownUnit { unit: u, .. }) if u == unit),
            "{header}: {e:?}"
        );
    }
    // A suffix that changes the column's role is part of its name.
    let p = dir.join("c.csv");
    std::fs::write(
        &p,
        "# gauge_length_mm: 20\n# species: s\n# fin: 1\n# site: A\n\
         time_s,load_N,displacement_crosshead,displacement_mm\n0,0,5,0\n1,10,6,1\n2,1,7,2\n",
    )
    .expect("write");
    let s = read_record(&p, None).expect("the crosshead column is skipped");
    assert_eq!(s.displacement_mm, vec![0.0, 1.0, 2.0]);
}

#[test]
fn statistics_over_overflowing_strains_say_not_computed_instead_of_reaching_statrs() {
    let e = welch(&[1e300, -1e300], &[0.1, 0.2]).expect_err("not computed");
    assert!(e.starts_with("not computed"), "{e}");
    let e = anova(&[&[1e300, -1e300], &[0.1, 0.2]]).expect_err("not computed");
    assert!(e.starts_with("not computed"), "{e}");
    // Ordinary values still give a p-value in [0, 1].
    let w = welch(&[0.1, 0.12, 0.11], &[0.15, 0.17, 0.16]).expect("computed");
    assert!((0.0..=1.0).contains(&w.p), "{w:?}");
}
