//! Track input (tidy and DeepLabCut), masking, malformed tracks, and the
//! synthetic track generator.

use crate::common::{raygait, root, shipped, skeleton, temp_dir};
use raygait::error::InputError;
use raygait::io::track::{parse_dlc, parse_tidy, read_track, read_track_with};
use raygait::model::track::{DlcConfig, DlcOptions};
use raygait::synth::track::{synth_track, TrackSynth, DEFAULT_STATIONS};
use raygait::Gait;
use std::collections::BTreeMap;
use std::path::Path;

fn refuse(name: &str, dlc: Option<&DlcOptions>) -> (InputError, String) {
    let p = shipped(&format!("tests/data/bad/{name}"));
    match read_track(&p, dlc) {
        Ok(_) => panic!("{name} was accepted"),
        Err(e) => {
            let msg = e.to_string();
            assert!(msg.contains(name), "message names the file: {msg}");
            (e.input_error().cloned().expect("an input error"), msg)
        }
    }
}

fn dlc(map: &[(&str, f64)]) -> DlcConfig {
    DlcConfig {
        fps: Some(10.0),
        px_per_mm: Some(2.0),
        zero_px: Some(400.0),
        stations: map.iter().map(|(k, v)| (k.to_string(), *v)).collect(),
        ..DlcConfig::default()
    }
}

#[test]
fn tidy_track_masks_empty_and_nan_z_and_orders_stations() {
    let text = "# a comment\nt,station,z\n0,0.5,1\n0,0.25,2\n0.1,0.5,\n0.1,0.25,3\n0.2,0.5,NaN\n0.2,0.25,4\n0.3,0.5,5\n";
    let t = parse_tidy(text, Path::new("mem.csv")).expect("valid track");
    assert_eq!(t.stations, vec![0.25, 0.5]);
    assert_eq!(t.times, vec![0.0, 0.1, 0.2, 0.3]);
    assert_eq!(t.masked, vec![0, 2]);
    assert_eq!(t.usable(), vec![3, 2]);
    assert!(!t.has_likelihood);
    let z: Vec<(usize, usize, f64)> = t
        .samples
        .iter()
        .map(|s| (s.frame, s.station, s.z_mm))
        .collect();
    assert_eq!(
        z,
        vec![
            (0, 0, 2.0),
            (0, 1, 1.0),
            (1, 0, 3.0),
            (2, 0, 4.0),
            (3, 1, 5.0)
        ]
    );
    assert_eq!(t.peak_to_peak(), 4.0);
}

#[test]
fn tidy_likelihood_column_is_read_and_nan_likelihood_masks() {
    let text = "t,station,z,likelihood\n0,0.5,1,0.9\n0.1,0.5,2,\n0.2,0.5,3,0.4\n";
    let t = parse_tidy(text, Path::new("mem.csv")).expect("valid track");
    assert!(t.has_likelihood);
    assert_eq!(t.masked, vec![1]);
    let l: Vec<f64> = t.samples.iter().map(|s| s.likelihood).collect();
    assert_eq!(l, vec![0.9, 0.4]);
    let bad = parse_tidy("t,station,z,likelihood\n0,0.5,1,1.5\n", Path::new("m.csv"))
        .expect_err("likelihood above 1");
    assert!(matches!(
        bad.input_error(),
        Some(InputError::OutOfRange { item, .. }) if item == "likelihood"
    ));
}

#[test]
fn malformed_tidy_tracks_each_give_their_own_error() {
    let (e, msg) = refuse("track_missing_header.csv", None);
    assert!(matches!(e, InputError::BadHeader { .. }), "{e:?}");
    assert!(msg.contains("track_missing_header.csv:1:"), "{msg}");
    let (e, _) = refuse("track_misspelled_header.csv", None);
    assert!(matches!(e, InputError::BadHeader { ref found, .. } if found == "t,station,zz"));
    let (e, msg) = refuse("track_text_in_z.csv", None);
    assert_eq!(
        e,
        InputError::NotNumeric {
            column: "z".into(),
            value: "abc".into()
        }
    );
    assert!(msg.contains(":5:"), "line of the bad row: {msg}");
    let (e, msg) = refuse("track_time_order.csv", None);
    assert_eq!(
        e,
        InputError::TimeOrder {
            station: 0.25,
            t: 0.05,
            previous: 0.1,
            previous_line: 3
        }
    );
    assert!(msg.contains(":4:"), "{msg}");
    let (e, _) = refuse("track_duplicate_t.csv", None);
    assert_eq!(
        e,
        InputError::DuplicateSample {
            station: 0.25,
            t: 0.1,
            first_line: 3
        }
    );
    let (e, msg) = refuse("track_station_range.csv", None);
    assert_eq!(e, InputError::StationOutOfRange { value: 1.5 });
    assert!(msg.contains(":3:"), "{msg}");
    let (e, msg) = refuse("track_all_masked.csv", None);
    assert_eq!(
        e,
        InputError::NoUsableSamples {
            station: "0.5".into()
        }
    );
    assert!(msg.contains("station 0.5"), "names the station: {msg}");
    let (e, _) = refuse("track_field_count.csv", None);
    assert_eq!(
        e,
        InputError::FieldCount {
            expected: 3,
            found: 4
        }
    );
    let (e, _) = refuse("track_empty.csv", None);
    assert!(matches!(e, InputError::Empty { .. }));
    let (e, _) = refuse("track_inf_z.csv", None);
    assert!(matches!(e, InputError::NonFinite { ref column, .. } if column == "z"));
    let (e, _) = refuse("track_nan_t.csv", None);
    assert!(matches!(e, InputError::NonFinite { ref column, .. } if column == "t"));
}

#[test]
fn malformed_deeplabcut_tracks_each_give_their_own_error() {
    let o = dlc(&[("edge1", 0.5)]).resolve().expect("options");
    let (e, _) = refuse("track_dlc_depth2.csv", Some(&o));
    assert_eq!(e, InputError::DlcHeaderDepth { found: 2 });
    let (e, _) = refuse("track_dlc_depth5.csv", Some(&o));
    assert_eq!(e, InputError::DlcHeaderDepth { found: 5 });
    let (e, _) = refuse("track_dlc_coords.csv", Some(&o));
    assert_eq!(
        e,
        InputError::DlcCoords {
            column: 3,
            found: "likelihood".into(),
            expected: "y".into()
        }
    );
    let (e, msg) = refuse("track_dlc_frame_order.csv", Some(&o));
    assert_eq!(
        e,
        InputError::FrameOrder {
            frame: 1,
            previous: 2
        }
    );
    assert!(msg.contains(":6:"), "{msg}");
    let (e, _) = refuse("track_dlc_individuals.csv", Some(&o));
    assert!(
        matches!(e, InputError::DlcIndividual { asked: None, ref available }
            if available == &["ray1", "ray2"]),
        "{e:?}"
    );
    assert!(e.to_string().contains("ray1, ray2"), "{e}");
    let o2 = dlc(&[("edge1", 0.25), ("edge7", 0.5)])
        .resolve()
        .expect("options");
    let (e, _) = refuse("track_dlc_missing_part.csv", Some(&o2));
    assert_eq!(
        e,
        InputError::DlcMissingBodypart {
            bodypart: "edge7".into(),
            available: "edge1, edge2".into()
        }
    );
    let p = shipped("tests/data/bad/track_dlc_missing_part.csv");
    let e = read_track(&p, None).expect_err("a DeepLabCut file needs its map");
    assert!(e.to_string().contains("DeepLabCut"), "{e}");
}

#[test]
fn deeplabcut_options_are_checked_before_reading() {
    let mut c = dlc(&[("a", 0.2), ("b", 0.2)]);
    let e = c.resolve().expect_err("two parts on one station");
    assert!(e.to_string().contains("`a` and `b`"), "{e}");
    c.stations = BTreeMap::from([("a".to_string(), 0.2)]);
    c.reference = Some("body".into());
    assert!(
        c.resolve().is_err(),
        "both a reference and a fixed rest plane"
    );
    c.zero_px = None;
    c.fps = None;
    let e = c.resolve().expect_err("no fps");
    assert!(e.to_string().contains("--fps"), "{e}");
}

#[test]
fn deeplabcut_three_rows_masks_low_likelihood_and_keeps_frame_gaps() {
    // Frame 3 is missing; edge2 at frame 1 is below the cutoff; edge1 at
    // frame 4 is NaN. z = -(y - 400) / 2 with the default -y axis.
    let text = "scorer,S,S,S,S,S,S,S,S,S\n\
                bodyparts,edge1,edge1,edge1,edge2,edge2,edge2,eye,eye,eye\n\
                coords,x,y,likelihood,x,y,likelihood,x,y,likelihood\n\
                0,1,390,0.99,2,410,0.98,0,0,1\n\
                1,1,380,0.99,2,300,0.10,0,0,1\n\
                2,1,400,0.95,2,404,0.97,0,0,1\n\
                4,1,NaN,0.99,2,420,0.90,0,0,1\n";
    let o = dlc(&[("edge1", 0.25), ("edge2", 0.75)])
        .resolve()
        .expect("options");
    let t = parse_dlc(text, Path::new("d.csv"), &o).expect("valid");
    assert_eq!(t.times, vec![0.0, 0.1, 0.2, 0.4]);
    assert_eq!(t.masked, vec![1, 1]);
    let z: Vec<(usize, usize, f64)> = t
        .samples
        .iter()
        .map(|s| (s.frame, s.station, s.z_mm))
        .collect();
    assert_eq!(
        z,
        vec![
            (0, 0, 5.0),
            (0, 1, -5.0),
            (1, 0, 10.0),
            (2, 0, 0.0),
            (2, 1, -2.0),
            (3, 1, -10.0)
        ]
    );
    assert!(t.has_likelihood);
    assert_eq!(t.samples[1].likelihood, 0.98);
    assert!(
        t.warnings.iter().any(|w| w.contains("`eye`")),
        "an unmapped body part is reported: {:?}",
        t.warnings
    );
}

#[test]
fn deeplabcut_four_rows_reads_the_chosen_individual_against_a_reference() {
    // Two animals and a shared (`single`) body marker; x is the vertical
    // axis here, z up = +x, measured from the `base` marker of each frame.
    let text = "scorer,S,S,S,S,S,S,S,S,S\n\
                individuals,ray1,ray1,ray1,ray2,ray2,ray2,single,single,single\n\
                bodyparts,edge,edge,edge,edge,edge,edge,base,base,base\n\
                coords,x,y,likelihood,x,y,likelihood,x,y,likelihood\n\
                0,100,0,0.9,50,0,0.9,40,0,0.9\n\
                1,100,0,0.9,60,0,0.9,40,0,0.2\n\
                2,100,0,0.9,70,0,0.9,44,0,0.9\n";
    let mut c = dlc(&[("edge", 0.5)]);
    c.zero_px = None;
    c.reference = Some("base".into());
    c.vertical = Some("x".parse().expect("axis"));
    let e = parse_dlc(text, Path::new("m.csv"), &c.resolve().expect("options"))
        .expect_err("two animals, none chosen");
    assert!(matches!(
        e.input_error(),
        Some(InputError::DlcIndividual { asked: None, .. })
    ));
    c.individual = Some("ray2".into());
    let t = parse_dlc(text, Path::new("m.csv"), &c.resolve().expect("options")).expect("valid");
    let z: Vec<f64> = t.samples.iter().map(|s| s.z_mm).collect();
    assert_eq!(z, vec![5.0, 13.0], "frame 1 is masked by its reference");
    assert_eq!(t.masked, vec![1]);
}

#[test]
fn shipped_deeplabcut_example_reads_back_its_synthetic_track() {
    let config = DlcConfig::read(&shipped("data/tracks/dlc_example.toml")).expect("sidecar");
    let o = config.resolve().expect("options");
    let t = read_track(&shipped("data/tracks/dlc_example.csv"), Some(&o)).expect("example");
    assert_eq!(t.stations, DEFAULT_STATIONS.to_vec());
    assert_eq!(t.times.len(), 60);
    assert!(t.masked_total() > 0, "the example has dropouts");
    // The same synthetic track, made in memory: the tracked z must match
    // it to the pixel rounding (0.0005 px = 0.25 um), on the first-wave
    // skeleton it was made on.
    let skel = skeleton("legacy_cownose");
    let p = TrackSynth {
        gait: Gait::from_degrees(1.45, 0.2, 0.2, 0.5, 0.25),
        period_s: 1.0,
        stations: DEFAULT_STATIONS.to_vec(),
        frames: 60,
        cycles: 2.0,
        noise: 0.02,
        seed: 3,
    };
    let s = synth_track(&skel, &p).expect("synth");
    for smp in &t.samples {
        let want = s.z_mm[smp.frame * 6 + smp.station];
        assert!(
            (smp.z_mm - want).abs() < 1e-3,
            "frame {} station {}: {} vs {want}",
            smp.frame,
            smp.station,
            smp.z_mm
        );
        assert!(smp.likelihood >= 0.6);
    }
}

#[test]
fn synthetic_noise_has_the_stated_size_and_the_seed_fixes_it() {
    let skel = skeleton("atlantic");
    let mut p = TrackSynth {
        gait: Gait::from_degrees(2.2, 1.2, 0.0, 2.0, 0.1),
        period_s: 0.5,
        stations: DEFAULT_STATIONS.to_vec(),
        frames: 400,
        cycles: 4.0,
        noise: 0.03,
        seed: 9,
    };
    let a = synth_track(&skel, &p).expect("synth");
    let (lo, hi) = a
        .clean_mm
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &z| {
            (l.min(z), h.max(z))
        });
    assert!((a.noise_sd_mm - 0.03 * (hi - lo)).abs() < 1e-12);
    let n = a.z_mm.len() as f64;
    let sd = (a
        .z_mm
        .iter()
        .zip(&a.clean_mm)
        .map(|(z, c)| (z - c).powi(2))
        .sum::<f64>()
        / n)
        .sqrt();
    assert!(
        (sd / a.noise_sd_mm - 1.0).abs() < 0.05,
        "{sd} vs {}",
        a.noise_sd_mm
    );
    assert_eq!(
        a,
        synth_track(&skel, &p).expect("again"),
        "same seed, same track"
    );
    p.seed = 10;
    assert_ne!(a.z_mm, synth_track(&skel, &p).expect("other seed").z_mm);
    assert!((a.fps - 200.0).abs() < 1e-12);
}

#[test]
fn shipped_tracks_remake_byte_for_byte_from_their_headers() {
    let dir = temp_dir("track-remake");
    std::fs::create_dir_all(dir.join("data/skeletons")).expect("dir");
    // The tracks were made on the first-wave skeletons.
    for sk in ["legacy_cownose", "legacy_atlantic"] {
        std::fs::copy(
            root().join(format!("data/skeletons/{sk}.csv")),
            dir.join(format!("data/skeletons/{sk}.csv")),
        )
        .expect("copy skeleton");
    }
    for (file, extra) in [
        ("cownose.csv", None),
        ("atlantic.csv", None),
        ("dlc_example.csv", Some("dlc_example.toml")),
    ] {
        let text = std::fs::read_to_string(shipped(&format!("data/tracks/{file}"))).expect("track");
        assert!(text.contains("SYNTHETIC"), "{file} says it is synthetic");
        let line = text
            .lines()
            .find_map(|l| l.strip_prefix("# Remake byte for byte with: raygait "))
            .expect("remake command");
        let args: Vec<&str> = line.split_whitespace().collect();
        let (code, _, err) = raygait(&args, Some(&dir));
        assert_eq!(code, 0, "{file}: {err}");
        let made = std::fs::read(dir.join(format!("data/tracks/{file}"))).expect("made");
        assert!(made == text.as_bytes(), "{file} differs from its remake");
        if let Some(side) = extra {
            let want = std::fs::read(shipped(&format!("data/tracks/{side}"))).expect("sidecar");
            let got = std::fs::read(dir.join(format!("data/tracks/{side}"))).expect("made sidecar");
            assert!(want == got, "{side} differs from its remake");
        }
    }
}

#[test]
fn track_info_reports_masked_samples_and_bad_tracks_exit_1() {
    let (code, out, err) = raygait(
        &[
            "track",
            "info",
            "--track",
            "data/tracks/dlc_example.csv",
            "--dlc-config",
            "data/tracks/dlc_example.toml",
        ],
        None,
    );
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("6 stations, 60 frames"), "{out}");
    let (code, _, err) = raygait(
        &[
            "track",
            "info",
            "--track",
            "tests/data/bad/track_all_masked.csv",
        ],
        None,
    );
    assert_eq!(code, 1);
    assert!(
        err.contains("track_all_masked.csv") && err.contains("station 0.5"),
        "{err}"
    );
}

#[test]
fn every_missing_deeplabcut_setting_is_named_in_one_message_with_a_sidecar_to_paste() {
    let p = shipped("data/tracks/dlc_example.csv");
    let text = std::fs::read_to_string(&p).expect("shipped");
    // The body parts, read here from the `bodyparts` row by hand.
    let row = text
        .lines()
        .find(|l| l.starts_with("bodyparts,"))
        .expect("a bodyparts row");
    let mut parts: Vec<&str> = row.split(',').skip(1).collect();
    parts.dedup();
    let e = read_track_with(&p, None).expect_err("no settings given");
    let msg = e.to_string();
    assert!(msg.contains("dlc_example.csv"), "{msg}");
    assert!(
        msg.contains("needs fps, px_per_mm, reference, stations:"),
        "{msg}"
    );
    let (_, sidecar) = msg
        .split_once("A sidecar to fill in:\n")
        .expect("a template");
    let cfg: DlcConfig = toml::from_str(sidecar).expect("the template is TOML");
    let listed: Vec<&str> = cfg.stations.keys().map(String::as_str).collect();
    let mut sorted = parts.clone();
    sorted.sort_unstable();
    assert_eq!(listed, sorted, "one station line per body part");
    assert!(cfg.missing().is_empty(), "pasted, it reads: {cfg:?}");
    // A setting already given is kept in the template, not asked for.
    let given = DlcConfig {
        fps: Some(30.0),
        ..DlcConfig::default()
    };
    let msg = read_track_with(&p, Some(&given))
        .expect_err("three still missing")
        .to_string();
    assert!(
        msg.contains("needs px_per_mm, reference, stations:"),
        "{msg}"
    );
    assert!(msg.contains("\nfps = 30.0\n"), "{msg}");
    // The command line reports them at once too.
    let (code, _, err) = raygait(
        &[
            "track",
            "info",
            "--track",
            &p.display().to_string(),
            "--fps",
            "30",
        ],
        None,
    );
    assert_eq!(code, 1, "{err}");
    assert_eq!(err.matches("error:").count(), 1, "{err}");
    assert!(
        err.contains("needs px_per_mm, reference, stations:"),
        "{err}"
    );
}

#[test]
fn an_hdf5_track_is_refused_naming_the_python_package_and_save_as_csv() {
    let dir = temp_dir("hdf5");
    let h5 = dir.join("videoDLC_resnet50.h5");
    // The HDF5 format signature, then bytes that are not UTF-8.
    let mut bytes = b"\x89HDF\r\n\x1a\n".to_vec();
    bytes.extend([0u8, 0xff, 0xfe, 0x00]);
    std::fs::write(&h5, bytes).expect("write");
    let e = read_track_with(&h5, None).expect_err("HDF5 is not read");
    assert_eq!(e.input_error(), Some(&InputError::Hdf5));
    let (code, _, err) = raygait(
        &[
            "fit",
            "--skeleton",
            &shipped("data/skeletons/cownose.csv").display().to_string(),
            "--track",
            &h5.display().to_string(),
        ],
        Some(&dir),
    );
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("raygait[dlc]"), "{err}");
    assert!(err.contains("save_as_csv=True"), "{err}");
    assert!(!err.contains("UTF-8"), "{err}");
}

#[test]
fn a_missing_track_prints_its_os_error_once() {
    let dir = temp_dir("missing-track");
    let (code, _, err) = raygait(
        &[
            "fit",
            "--skeleton",
            &shipped("data/skeletons/cownose.csv").display().to_string(),
            "--track",
            "nosuch.csv",
        ],
        Some(&dir),
    );
    assert_eq!(code, 1, "{err}");
    // ENOENT's text as the OS gives it: "No such file or directory (os error 2)".
    let text = std::io::Error::from_raw_os_error(2).to_string();
    assert_eq!(err.matches(&text).count(), 1, "{err}");
}

#[test]
fn a_track_folder_is_fitted_video_by_video_and_a_broken_one_is_a_row_with_its_error() {
    let dir = temp_dir("track-dir");
    let videos = dir.join("videos");
    std::fs::create_dir_all(&videos).expect("folder");
    let tidy = shipped("data/tracks/cownose.csv");
    std::fs::copy(&tidy, videos.join("a.csv")).expect("copy");
    std::fs::write(videos.join("b.csv"), "t,station,z\n0,0.5,oops\n").expect("broken");
    std::fs::write(videos.join("c.h5"), b"\x89HDF\r\n\x1a\n\0").expect("h5");
    let (code, out, err) = raygait(
        &[
            "fit",
            "--skeleton",
            &shipped("data/skeletons/cownose.csv").display().to_string(),
            "--period",
            "1",
            "--track-dir",
            "videos",
            "--out",
            "fits",
        ],
        Some(&dir),
    );
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("3 videos: 1 converged, 2 could not be fitted"),
        "{out}"
    );
    let csv = std::fs::read_to_string(dir.join("fits/fits.csv")).expect("fits.csv");
    let mut reader = csv::Reader::from_reader(csv.as_bytes());
    let header: Vec<String> = reader
        .headers()
        .expect("header")
        .iter()
        .map(String::from)
        .collect();
    for col in [
        "file",
        "status",
        "error",
        "theta_max_deg",
        "nc",
        "ns",
        "delta_deg",
        "phase",
        "nrmse",
    ] {
        assert!(header.iter().any(|h| h == col), "{col} in {header:?}");
    }
    let rows: Vec<csv::StringRecord> = reader.records().map(|r| r.expect("row")).collect();
    let col = |name: &str| header.iter().position(|h| h == name).expect("column");
    assert_eq!(rows.len(), 3);
    assert_eq!(&rows[0][col("file")], "a.csv");
    assert_eq!(&rows[0][col("error")], "");
    assert!(rows[1][col("error")].contains("oops"), "{:?}", &rows[1]);
    assert!(
        rows[2][col("error")].contains("save_as_csv=True"),
        "{:?}",
        &rows[2]
    );
    // The batch's row is the single fit's answer.
    let (code, one, err) = raygait(
        &[
            "fit",
            "--skeleton",
            &shipped("data/skeletons/cownose.csv").display().to_string(),
            "--period",
            "1",
            "--track",
            "videos/a.csv",
            "--json",
        ],
        Some(&dir),
    );
    assert_eq!(code, 0, "{err}");
    let one: serde_json::Value = serde_json::from_str(&one).expect("json");
    for name in ["theta_max_deg", "nc", "nrmse"] {
        let got: f64 = rows[0][col(name)].parse().expect("a number");
        assert_eq!(got, one[name].as_f64().expect("number"), "{name}");
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("fits/fits.json")).expect("json"))
            .expect("valid");
    assert_eq!(json.as_array().map(Vec::len), Some(3));
}
