//! Skeleton input: each malformed-input class gives its own error.

use crate::common::shipped;
use raygait::error::InputError;
use raygait::io::skeleton::read_skeleton;
use raygait::model::skeleton::SkeletonOptions;

fn refuse(name: &str) -> (InputError, String) {
    let p = shipped(&format!("tests/data/bad/{name}"));
    match read_skeleton(&p, SkeletonOptions::default()) {
        Ok(_) => panic!("{name} was accepted"),
        Err(e) => {
            let msg = e.to_string();
            assert!(msg.contains(name), "message names the file: {msg}");
            (e.input_error().cloned().expect("an input error"), msg)
        }
    }
}

#[test]
fn empty_file_is_refused_as_empty() {
    assert!(matches!(refuse("empty.csv").0, InputError::Empty { .. }));
    assert!(matches!(
        refuse("header_only.csv").0,
        InputError::Empty { .. }
    ));
}

#[test]
fn binary_garbage_is_refused_as_not_text() {
    assert_eq!(refuse("binary.csv").0, InputError::NotText);
}

#[test]
fn missing_or_misspelled_header_is_refused_with_its_line() {
    let (e, msg) = refuse("missing_header.csv");
    assert!(matches!(e, InputError::BadHeader { .. }));
    assert!(msg.contains("missing_header.csv:1:"), "{msg}");
    let (e, _) = refuse("misspelled_header.csv");
    assert!(matches!(e, InputError::BadHeader { ref found, .. } if found == "radial,joint,x,y"));
}

#[test]
fn extra_column_is_refused_with_counts() {
    let (e, msg) = refuse("extra_column.csv");
    assert_eq!(
        e,
        InputError::FieldCount {
            expected: 5,
            found: 6
        }
    );
    assert!(msg.contains(":2:"), "{msg}");
}

#[test]
fn text_in_a_numeric_field_is_refused() {
    let (e, _) = refuse("text_in_number.csv");
    assert_eq!(
        e,
        InputError::NotNumeric {
            column: "x".into(),
            value: "abc".into()
        }
    );
    assert!(matches!(
        refuse("negative_joint.csv").0,
        InputError::NotIndex { .. }
    ));
}

#[test]
fn nan_inf_and_overflow_are_refused_as_non_finite() {
    for f in ["nan.csv", "inf.csv", "overflow.csv"] {
        assert!(
            matches!(refuse(f).0, InputError::NonFinite { ref column, .. } if column == "x"),
            "{f}"
        );
    }
}

#[test]
fn duplicate_joint_names_both_lines() {
    let (e, msg) = refuse("duplicate_row.csv");
    assert_eq!(
        e,
        InputError::DuplicateJoint {
            radial: 1,
            joint: 1,
            first_line: 3
        }
    );
    assert!(msg.contains(":4:"), "{msg}");
}

#[test]
fn numbering_gaps_are_refused() {
    assert_eq!(
        refuse("joint_gap.csv").0,
        InputError::JointGap {
            radial: 1,
            missing: 1
        }
    );
    assert_eq!(
        refuse("radial_gap.csv").0,
        InputError::RadialGap { missing: 2 }
    );
}

#[test]
fn too_few_radials_or_joints_are_refused() {
    assert_eq!(
        refuse("single_radial.csv").0,
        InputError::TooFewRadials { radials: 1 }
    );
    assert_eq!(
        refuse("one_joint_radial.csv").0,
        InputError::TooFewJoints {
            radial: 1,
            joints: 1
        }
    );
}

#[test]
fn coincident_joints_and_zero_links_are_refused() {
    assert_eq!(
        refuse("coincident_joints.csv").0,
        InputError::ZeroSegment {
            radial: 1,
            segment: 1,
            a: 0,
            b: 1
        }
    );
    assert_eq!(
        refuse("zero_link.csv").0,
        InputError::ZeroLink {
            radial: 1,
            next: 2,
            joint: 1
        }
    );
}

#[test]
fn non_flat_rest_pose_is_refused_above_tolerance_and_warned_below() {
    let (e, msg) = refuse("not_flat.csv");
    assert!(
        matches!(
            e,
            InputError::NotFlat {
                radial: 1,
                joint: 1,
                ..
            }
        ),
        "{e:?}"
    );
    assert!(msg.contains("--max-rest-z"), "says how to fix it: {msg}");
    let p = shipped("tests/data/bad/not_flat.csv");
    let (skel, warnings) = read_skeleton(
        &p,
        SkeletonOptions {
            max_rest_z: Some(50.0),
            ..SkeletonOptions::default()
        },
    )
    .expect("accepted with a looser tolerance");
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(warnings[0].contains("flattened"));
    assert_eq!(skel.rest_joint(1, 1).z, 0.0);
    assert_eq!(skel.max_rest_z(), 40.0);
}

#[test]
fn rows_in_any_order_give_the_same_skeleton() {
    let text = std::fs::read_to_string(shipped("data/skeletons/atlantic.csv")).expect("read");
    let mut lines: Vec<&str> = text.lines().filter(|l| !l.starts_with('#')).collect();
    let header = lines.remove(0);
    lines.reverse();
    let shuffled = format!("{header}\n{}\n", lines.join("\n"));
    let rows = raygait::io::skeleton::parse_joint_table(shuffled.as_bytes(), "x.csv".as_ref())
        .expect("parse");
    let (a, _) =
        raygait::Skeleton::from_rows(&rows, "x.csv".as_ref(), Default::default()).expect("valid");
    assert_eq!(a, crate::common::skeleton("atlantic"));
}
