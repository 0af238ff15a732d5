//! Errors a person can act on (issue 12, section 6): byte-order marks
//! accepted, absurd track heights refused at their line, echoed input
//! clipped and escaped, thin regions and file-shaped folders named for what
//! they are.

use crate::common::{fresh_sandbox, raygait, raygait_in, shipped, temp_dir};
use raygait::error::{InputError, PolygonFault};
use raygait::io::skeleton::read_skeleton;
use raygait::io::track::read_track;
use raygait::model::regions::RegionSet;
use raygait::model::skeleton::SkeletonOptions;
use std::path::Path;

fn with_bom(dir: &Path, name: &str, from: &Path) -> std::path::PathBuf {
    let mut bytes = raygait::io::BOM.to_vec();
    bytes.extend(std::fs::read(from).expect("shipped file"));
    let p = dir.join(name);
    std::fs::write(&p, bytes).expect("write");
    p
}

#[test]
fn a_byte_order_mark_is_accepted_in_skeletons_tracks_and_regions() {
    let dir = temp_dir("bom");
    let opts = SkeletonOptions::default();
    let sk = shipped("data/skeletons/cownose.csv");
    let (plain, _) = read_skeleton(&sk, opts).expect("plain");
    let (bom, _) = read_skeleton(&with_bom(&dir, "s.csv", &sk), opts).expect("with a BOM");
    assert_eq!(plain.links().len(), bom.links().len());
    assert_eq!(plain.span(), bom.span());
    let tr = shipped("data/tracks/cownose.csv");
    let plain = read_track(&tr, None).expect("plain");
    let bom = read_track(&with_bom(&dir, "t.csv", &tr), None).expect("with a BOM");
    assert_eq!(plain.samples, bom.samples);
    let rg = shipped("data/regions/cownose.toml");
    let plain = RegionSet::read(&rg).expect("plain");
    let bom = RegionSet::read(&with_bom(&dir, "r.toml", &rg)).expect("with a BOM");
    assert_eq!(plain.regions, bom.regions);
}

#[test]
fn a_track_height_of_1e308_or_inf_is_refused_at_its_line() {
    let dir = temp_dir("track-z");
    for z in ["1e308", "inf", "-2e5"] {
        let p = dir.join("t.csv");
        std::fs::write(
            &p,
            format!("t,station,z\n0,0.5,1\n0.1,0.5,{z}\n0.2,0.5,2\n"),
        )
        .expect("write");
        let e = read_track(&p, None).expect_err("refused");
        assert!(
            e.to_string().starts_with(&format!("{}:3:", p.display())),
            "{e}"
        );
        let (code, _, err) = raygait(
            &["track", "info", "--track", &p.display().to_string()],
            None,
        );
        assert_eq!(code, 1, "track info refuses {z} too: {err}");
    }
}

#[test]
fn a_huge_bad_field_is_echoed_clipped() {
    let dir = temp_dir("clip");
    let huge = "9".repeat(400) + &"x".repeat(5_000_000);
    let p = dir.join("s.csv");
    std::fs::write(&p, format!("radial,joint,x,y,z\n1,0,{huge},0,0\n")).expect("write");
    let e = read_skeleton(&p, SkeletonOptions::default()).expect_err("refused");
    assert!(
        e.to_string().len() < 400,
        "{} characters",
        e.to_string().len()
    );
    let inf = "1".repeat(400) + "e999";
    std::fs::write(&p, format!("radial,joint,x,y,z\n1,0,{inf},0,0\n")).expect("write");
    let msg = read_skeleton(&p, SkeletonOptions::default())
        .expect_err("refused")
        .to_string();
    assert!(msg.contains("(404 characters)"), "{msg}");
    assert!(msg.len() < 400, "{msg}");
    let t = dir.join("p.toml");
    std::fs::write(&t, format!("kind = \"simulate\"\nsteps = \"{huge}\"\n")).expect("write");
    let msg = raygait::studies::problem::load_problem(&t)
        .expect_err("refused")
        .to_string();
    assert!(msg.len() < 600, "{} characters", msg.len());
}

fn region_file(dir: &Path, name: &str, polygon: &str) -> std::path::PathBuf {
    let p = dir.join("r.toml");
    let text = format!(
        "[[region]]\nname = \"{name}\"\npolygon = {polygon}\nmean = 0.1\nsd = 0.01\nn = 3\n"
    );
    std::fs::write(&p, text).expect("write");
    p
}

#[test]
fn a_region_name_with_control_characters_is_refused_escaped() {
    let dir = temp_dir("region-name");
    let p = region_file(&dir, "\\u001b[31mred", "[[0, 0], [1, 0], [1, 1]]");
    let e = RegionSet::read(&p).expect_err("refused");
    let msg = e.to_string();
    assert!(
        matches!(e.input_error(), Some(InputError::RegionName { .. })),
        "{e:?}"
    );
    assert!(
        !msg.contains('\u{1b}'),
        "no raw escape reaches the terminal: {msg:?}"
    );
    assert!(msg.contains("\\u{1b}[31mred"), "{msg}");
    assert!(msg.starts_with(&format!("{}:2:", p.display())), "{msg}");
}

#[test]
fn a_very_thin_region_is_called_thin_not_a_repeated_vertex() {
    let dir = temp_dir("thin");
    let p = region_file(&dir, "sliver", "[[0, 0], [1, 0], [1, 1e-13], [0, 1e-13]]");
    let e = RegionSet::read(&p).expect_err("refused");
    match e.input_error() {
        Some(InputError::DegeneratePolygon {
            fault:
                PolygonFault::TooClose {
                    vertex,
                    to,
                    distance,
                },
            ..
        }) => {
            assert_eq!((*vertex, *to), (4, 1));
            assert!((distance - 1e-13).abs() < 1e-20, "{distance}");
        }
        other => panic!("too thin, not {other:?}"),
    }
    assert!(!e.to_string().contains("repeats"), "{e}");
    // A vertex listed twice is still a repeat.
    let p = region_file(&dir, "twice", "[[0, 0], [1, 0], [1, 0], [0, 1]]");
    let e = RegionSet::read(&p).expect_err("refused");
    assert!(e.to_string().contains("vertex 3 repeats vertex 2"), "{e}");
}

#[test]
fn an_output_folder_that_is_a_file_is_named_once_without_os_error_17() {
    let dir = temp_dir("out-is-file");
    std::fs::write(dir.join("out"), "a file").expect("write");
    let sk = shipped("data/skeletons/cownose.csv");
    let problem = dir.join("p.toml");
    std::fs::write(
        &problem,
        format!(
            "kind = \"simulate\"\nskeleton = \"{}\"\nsteps = 4\noutput_dir = \"out\"\n\n\
             [gait]\ntheta_max_deg = 1\nnc = 0\nns = 0\ndelta_deg = 0\n",
            sk.display()
        ),
    )
    .expect("problem");
    let (code, _, err) = raygait(&["run", &problem.display().to_string()], None);
    assert_eq!(code, 1, "{err}");
    assert!(!err.contains("os error 17"), "{err}");
    assert_eq!(err.matches("is a file, not a folder").count(), 1, "{err}");
    assert_eq!(
        std::fs::read_to_string(dir.join("out")).expect("kept"),
        "a file"
    );
}

#[test]
fn a_closed_stdout_ends_the_command_quietly_without_a_panic() {
    use std::process::Stdio;
    for args in [
        &[
            "hydro",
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
            "--speed",
            "0.5",
            "--frequency",
            "1",
        ][..],
        &[
            "maxamp",
            "--skeleton",
            "data/skeletons/cownose.csv",
            "--regions",
            "data/regions/cownose.toml",
            "--nc",
            "0.2",
            "--ns",
            "0.2",
            "--delta",
            "0.5",
        ][..],
    ] {
        let cwd = fresh_sandbox();
        let mut child = raygait_in(&cwd)
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("spawn");
        // The reader goes away before the command has printed anything.
        drop(child.stdout.take());
        let out = child.wait_with_output().expect("wait");
        let _ = std::fs::remove_dir_all(&cwd);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!err.contains("panicked"), "{}: {err}", args[0]);
        assert!(
            !matches!(out.status.code(), Some(101) | Some(134)),
            "{}: {:?}",
            args[0],
            out.status
        );
    }
}

#[test]
fn a_problem_run_prints_its_warnings_on_stderr_not_stdout() {
    let dir = temp_dir("run-warnings");
    let problem = dir.join("p.toml");
    std::fs::write(
        &problem,
        format!(
            "kind = \"simulate\"\nskeleton = \"{}\"\nmax_rest_z = 50\nsteps = 4\noutput_dir = \"out\"\n\n\
             [gait]\ntheta_max_deg = 1\nnc = 0\nns = 0\ndelta_deg = 0\n",
            shipped("tests/data/bad/not_flat.csv").display()
        ),
    )
    .expect("problem");
    let (code, out, err) = raygait(&["run", &problem.display().to_string()], None);
    assert_eq!(code, 0, "{out}{err}");
    assert!(
        err.contains("warning: ") && err.contains("flattened"),
        "{err}"
    );
    assert!(!out.contains("flattened"), "a message on stdout: {out}");
}

#[test]
fn a_left_fin_with_negative_x_is_told_to_mirror_not_given_span_0_mm() {
    let dir = temp_dir("negative-x");
    let p = dir.join("left.csv");
    // Numbered from the root outward, but on the far side of the midline.
    std::fs::write(
        &p,
        "radial,joint,x,y,z\n1,0,-30,0,0\n1,1,-20,0,0\n1,2,-10,0,0\n\
         2,0,-30,10,0\n2,1,-20,10,0\n2,2,-10,10,0\n",
    )
    .expect("write");
    let e = read_skeleton(&p, SkeletonOptions::default()).expect_err("refused");
    assert!(
        matches!(e.input_error(), Some(InputError::NoSpan { x_max }) if *x_max == -10.0),
        "{e:?}"
    );
    let msg = e.to_string();
    assert!(msg.starts_with(&format!("{}:4:", p.display())), "{msg}");
    assert!(msg.contains("mirror") && !msg.contains("span 0"), "{msg}");
    // Mirrored the other way (root at the midline, joints at -x), the
    // message is the same, not "joint 1 is nearer the body".
    std::fs::write(
        &p,
        "radial,joint,x,y,z\n1,0,0,0,0\n1,1,-10,0,0\n2,0,0,10,0\n2,1,-10,10,0\n",
    )
    .expect("write");
    let (code, _, err) = raygait(
        &["skeleton", "info", "--skeleton", &p.display().to_string()],
        None,
    );
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("mirror a left fin"), "{err}");
    assert!(!err.contains("nearer the body"), "{err}");
    std::fs::write(
        &p,
        "radial,joint,x,y,z\n1,0,0,5,0\n1,1,10,5,0\n2,0,0,5,0\n2,1,20,5,0\n",
    )
    .expect("write");
    let e = read_skeleton(&p, SkeletonOptions::default()).expect_err("refused");
    assert!(
        matches!(e.input_error(), Some(InputError::NoChord { y }) if *y == 5.0),
        "{e:?}"
    );
}

#[test]
fn a_byte_order_mark_is_accepted_in_a_deeplabcut_csv() {
    let dir = temp_dir("bom-dlc");
    let csv = with_bom(&dir, "dlc.csv", &shipped("data/tracks/dlc_example.csv"));
    let config = shipped("data/tracks/dlc_example.toml");
    let info = |track: &Path| {
        raygait(
            &[
                "track",
                "info",
                "--track",
                &track.display().to_string(),
                "--dlc-config",
                &config.display().to_string(),
            ],
            None,
        )
    };
    let (code, plain, err) = info(&shipped("data/tracks/dlc_example.csv"));
    assert_eq!(code, 0, "{err}");
    let (code, bom, err) = info(&csv);
    assert_eq!(code, 0, "a BOM is accepted: {err}");
    let body = |s: &str| s.split_once(": ").map(|(_, b)| b.to_string());
    assert_eq!(body(&plain), body(&bom), "the same track read");
    assert!(bom.contains("6 stations, 60 frames"), "{bom}");
}

/// Issue 29, item 12: a folder named where a problem needs a file is said
/// to be a folder, not reported missing.
#[test]
fn a_folder_named_as_a_problem_file_input_is_called_a_folder() {
    let dir = temp_dir("messages-folder-input");
    std::fs::create_dir_all(dir.join("skel.csv")).expect("folder");
    let p = dir.join("p.toml");
    std::fs::write(
        &p,
        "kind = \"simulate\"\nskeleton = \"skel.csv\"\n\n[gait]\ntheta_max_deg = 1\nnc = 0\nns = 0\ndelta_deg = 0\n",
    )
    .expect("problem");
    let (code, _, err) = raygait(&["run", p.to_str().expect("path")], None);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("p.toml")
            && err.contains("skel.csv")
            && err.contains("is a folder, not a file"),
        "{err}"
    );
    assert!(!err.contains("no such file"), "{err}");
}

/// Issue 29, item 12: `irjp --slide` on a radial of one segment says it
/// has no joint that can move, not `only joints 1..0 move`.
#[test]
fn a_slide_on_a_radial_with_no_movable_joint_says_so() {
    let dir = temp_dir("messages-slide-one-segment");
    let sk = dir.join("two.csv");
    std::fs::write(
        &sk,
        "radial,joint,x,y,z\n1,0,0,0,0\n1,1,100,0,0\n2,0,0,10,0\n2,1,100,10,0\n",
    )
    .expect("skeleton");
    let out = dir.join("i.csv");
    let args = [
        "irjp",
        "--skeleton",
        sk.to_str().expect("path"),
        "--slide",
        "1:1:0.5",
        "--out-file",
        out.to_str().expect("path"),
    ];
    let (code, _, err) = raygait(&args, None);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("radial 1 has 1 segment: no joint of it can move"),
        "{err}"
    );
    assert!(!err.contains("1..0"), "{err}");
    assert!(!out.exists());
}
