//! Envelope files and checkpoints are checked for meaning, not only for
//! form (issue 12, section 4): a shard is never queried as if it were the
//! whole envelope, and a cell that parses (and passes its checksum) but
//! cannot be right is refused, with its place, before any new work.

use crate::common::{raygait, shipped, temp_dir};
use raygait::analysis::envelope::{Demand, Envelope, Shard};
use raygait::error::InputError;
use std::path::{Path, PathBuf};

fn shipped_envelope() -> Envelope {
    Envelope::read(&shipped("tests/data/envelope_v1/envelope.json")).expect("shipped envelope")
}

/// Shard `index`/`count` of the shipped envelope, written to `dir`.
fn shard_file(dir: &Path, index: usize, count: usize) -> PathBuf {
    let mut env = shipped_envelope();
    let shard = Shard { index, count };
    env.shard = Some(shard);
    env.cells.retain(|c| shard.owns(c.k));
    let p = dir.join(raygait::io::envelope::shard_file_name(shard));
    std::fs::write(&p, env.to_json().expect("json")).expect("write");
    p
}

#[test]
fn a_shard_file_is_refused_by_query_naming_merge_not_counted_as_infeasible() {
    let dir = temp_dir("shard-query");
    let p = shard_file(&dir, 1, 2);
    let shard = Envelope::read(&p).expect("a shard file is a valid file");
    let point = shard.forward(0.5, 0.5, Some(Demand::Amplitude(3.0)));
    assert!(
        matches!(
            point.as_ref().map_err(|e| e.input_error()),
            Err(Some(InputError::ShardQuery { index: 1, count: 2 }))
        ),
        "{point:?}"
    );
    assert!(shard.inverse(Demand::Amplitude(3.0)).is_err());
    // The whole envelope answers the same question.
    let whole = shipped_envelope().forward(0.5, 0.5, Some(Demand::Amplitude(3.0)));
    assert_eq!(whole.expect("whole").feasible, Some(true));
    let f = p.display().to_string();
    for args in [
        vec!["envelope", "query", &f, "--nc", "0.5", "--ns", "0.5"],
        vec!["envelope", "query", &f, "--amplitude", "3", "--json"],
    ] {
        let (code, out, err) = raygait(&args, None);
        assert_eq!(code, 1, "{out}{err}");
        assert!(out.is_empty(), "no answer printed: {out}");
        assert!(
            err.contains(&format!("{f}: is shard 1/2")) && err.contains("envelope merge"),
            "{err}"
        );
    }
}

/// The arguments that remake tests/data/envelope_v1 (cwd: the repository).
fn v1_args(out: &Path) -> Vec<String> {
    [
        "envelope",
        "--skeleton",
        "data/skeletons/cownose.csv",
        "--regions",
        "data/regions/cownose.toml",
        "--x",
        "nc:0:1:3",
        "--y",
        "ns:0:1:2",
        "--fix",
        "delta=0.5",
        "--out",
        &out.display().to_string(),
    ]
    .map(String::from)
    .to_vec()
}

fn checked(text: &str) -> String {
    format!("{text}\t{:016x}\n", raygait::io::fnv1a64(text.as_bytes()))
}

/// A checkpoint of the shipped envelope's run holding all its cells, the
/// one at `edit` (0-based) changed by `change` on its JSON object.
fn checkpoint(env: &Envelope, edit: usize, change: &dyn Fn(&mut serde_json::Value)) -> String {
    let header = format!(
        "raygait-envelope-checkpoint 1 {} {} whole",
        env.fingerprint,
        env.cells.len()
    );
    let mut text = checked(&header);
    for (n, cell) in env.cells.iter().enumerate() {
        let mut v = serde_json::to_value(cell).expect("cell");
        if n == edit {
            change(&mut v);
        }
        text.push_str(&checked(&v.to_string()));
    }
    text
}

/// The run of tests/data/envelope_v1, on the first-wave files it was made on.
fn run_v1(out: &Path) -> (i32, String, String) {
    let args = v1_args(out);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let files = crate::common::first_wave_cownose("ckpt-first-wave");
    raygait(&args, Some(&files))
}

/// One edit of a checkpoint record.
type Edit = Box<dyn Fn(&mut serde_json::Value)>;

#[test]
fn a_checkpoint_cell_that_passes_its_checksum_but_cannot_be_right_is_refused_at_its_line() {
    let dir = temp_dir("ckpt-meaning");
    let env = shipped_envelope();
    // The crafted checkpoint, unedited, resumes every cell and remakes the
    // shipped envelope byte for byte: the crafting is right.
    let out = dir.join("good");
    std::fs::create_dir_all(&out).expect("dir");
    std::fs::write(out.join("envelope.ckpt"), checkpoint(&env, 0, &|_| ())).expect("write");
    let (code, stdout, err) = run_v1(&out);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("0 computed, 6 resumed"), "{stdout}");
    assert_eq!(
        std::fs::read(out.join("envelope.json")).expect("json"),
        std::fs::read(shipped("tests/data/envelope_v1/envelope.json")).expect("shipped")
    );
    let other_region = if env.cells[3].binding_region.as_deref() == Some("P1") {
        "P2"
    } else {
        "P1"
    };
    let set = |key: &'static str, value: serde_json::Value| {
        move |v: &mut serde_json::Value| v[key] = value.clone()
    };
    let cases: Vec<(&str, Edit, &str)> = vec![
        (
            "off-grid",
            Box::new(set("x", 0.25.into())),
            "not on the grid",
        ),
        (
            "theta",
            Box::new(set("theta_max_deg", 50.0.into())),
            "`theta_max_deg` = 50 deg is outside [0, 10] deg",
        ),
        (
            "amplitude",
            Box::new(set("amplitude_mm", (-1.0).into())),
            "`amplitude_mm` = -1 is negative",
        ),
        (
            "status",
            Box::new(set("status", "infeasible".into())),
            "exactly when the status is solved",
        ),
        (
            "limit",
            Box::new(set("limit", "bound".into())),
            "given exactly when the limit is strain or infeasible",
        ),
        (
            "link",
            Box::new(set(
                "binding_link",
                serde_json::json!({"radial": 99, "joint": 3}),
            )),
            "radial 99, joint 3 is not a link of the skeleton",
        ),
        (
            "region",
            Box::new(set("binding_region", other_region.into())),
            "is not the region of its link",
        ),
        (
            "escape",
            Box::new(set("binding_region", "\u{1b}[31mred".into())),
            "\\u{1b}[31mred",
        ),
    ];
    for (name, change, says) in cases {
        let out = dir.join(name);
        std::fs::create_dir_all(&out).expect("dir");
        let ckpt = out.join("envelope.ckpt");
        let text = checkpoint(&env, 3, &*change);
        std::fs::write(&ckpt, &text).expect("write");
        let (code, stdout, err) = run_v1(&out);
        assert_eq!(code, 1, "{name}: {stdout}{err}");
        assert!(
            err.contains(&format!("{}:5: checkpoint: cell 3: ", ckpt.display()))
                || err.contains(&format!("{}:5: cell 3: ", ckpt.display())),
            "{name}: the record's line and cell: {err}"
        );
        assert!(err.contains(says), "{name}: {err}");
        assert!(!err.contains('\u{1b}'), "{name}: escaped: {err:?}");
        assert_eq!(
            std::fs::read_to_string(&ckpt).expect("kept"),
            text,
            "{name}: refused before any new work"
        );
        assert!(!out.join("envelope.json").exists(), "{name}");
    }
}

#[test]
fn an_envelope_cell_that_cannot_be_right_is_refused_with_its_place() {
    let dir = temp_dir("env-meaning");
    let text =
        std::fs::read_to_string(shipped("tests/data/envelope_v1/envelope.json")).expect("shipped");
    let edit = |change: &dyn Fn(&mut serde_json::Value)| {
        let mut v: serde_json::Value = serde_json::from_str(&text).expect("json");
        change(&mut v["cells"][4]);
        let p = dir.join("e.json");
        std::fs::write(&p, serde_json::to_string_pretty(&v).expect("json")).expect("write");
        p
    };
    let p = edit(&|_| ());
    Envelope::read(&p).expect("the unedited rewrite reads");
    for (change, says) in [
        (
            &(|c: &mut serde_json::Value| c["theta_at_max_amplitude_deg"] = 11.0.into())
                as &dyn Fn(&mut serde_json::Value),
            "`theta_at_max_amplitude_deg` = 11 deg is outside",
        ),
        (
            &|c: &mut serde_json::Value| c["binding_link"] = serde_json::Value::Null,
            "binding link and region",
        ),
        (
            &|c: &mut serde_json::Value| c["limit"] = "infeasible".into(),
            "does not go with status `solved`",
        ),
    ] {
        let p = edit(change);
        let e = Envelope::read(&p).expect_err("refused");
        assert!(
            matches!(
                e.input_error(),
                Some(InputError::BadCell {
                    index: Some(4),
                    k: 4,
                    ..
                })
            ),
            "{e:?}"
        );
        let msg = e.to_string();
        assert!(msg.contains("cells[4], cell 4: "), "{msg}");
        assert!(msg.contains(says), "{msg}");
        let (code, _, err) = raygait(
            &[
                "envelope",
                "query",
                &p.display().to_string(),
                "--amplitude",
                "3",
            ],
            None,
        );
        assert_eq!(code, 1, "{err}");
        assert!(err.contains(says), "{err}");
    }
}

/// Issue 29, item 9: a forged amplitude in envelope.json (one no skeleton
/// could make, or above the cell's own largest amplitude) is refused with
/// its place, by the reader every command uses.
#[test]
fn a_forged_amplitude_in_an_envelope_file_is_refused_with_its_cell() {
    let dir = temp_dir("cells-forged-amplitude");
    let text =
        std::fs::read_to_string(shipped("tests/data/envelope_v1/envelope.json")).expect("shipped");
    let v: serde_json::Value = serde_json::from_str(&text).expect("json");
    let shipped_max = v["cells"][2]["max_amplitude_mm"].as_f64().expect("max");
    let cases: [(&str, f64, f64, &str); 3] = [
        ("huge", 1e300, 1e300, "`max_amplitude_mm` = 1e300 mm"),
        ("above", shipped_max * 1.01, shipped_max, "`amplitude_mm`"),
        ("at", shipped_max, shipped_max, ""),
    ];
    for (name, amp, max, says) in cases {
        let mut forged = v.clone();
        forged["cells"][2]["amplitude_mm"] = amp.into();
        forged["cells"][2]["max_amplitude_mm"] = max.into();
        let p = dir.join(format!("{name}.json"));
        std::fs::write(&p, forged.to_string()).expect("write");
        let read = Envelope::read(&p);
        if says.is_empty() {
            read.expect("an amplitude equal to the largest is what the writer makes");
            continue;
        }
        let e = read.expect_err("forged");
        let msg = e.to_string();
        assert!(
            matches!(
                e.input_error(),
                Some(InputError::BadCell { index: Some(2), .. })
            ),
            "{e:?}"
        );
        assert!(msg.contains(says), "{msg}");
        let f = p.display().to_string();
        let (code, out, err) = raygait(&["envelope", "query", &f, "--nc", "0", "--ns", "0"], None);
        assert_eq!((code, out.as_str()), (1, ""), "{err}");
        assert!(err.contains(&f) && err.contains(says), "{err}");
    }
}

/// Issue 29, item 9: a binding link the skeleton does not have, or a
/// binding region that is not its link's, is refused by `envelope query`
/// (and Python's `Envelope.load`) when the envelope's skeleton and region
/// file are at hand; when they are not, the query answers and says the
/// links were not checked.
#[test]
fn a_forged_binding_link_or_region_is_refused_when_the_skeleton_is_at_hand() {
    let dir = temp_dir("cells-forged-link");
    let (sk, rg) = (
        dir.join("fin.csv").display().to_string(),
        dir.join("fin.toml").display().to_string(),
    );
    std::fs::copy(shipped("data/skeletons/cownose.csv"), &sk).expect("copy");
    std::fs::copy(shipped("data/regions/cownose.toml"), &rg).expect("copy");
    let out = dir.join("env").display().to_string();
    let sweep = [
        "envelope",
        "--skeleton",
        &sk,
        "--regions",
        &rg,
        "--out",
        &out,
        "--x",
        "nc:0:1:3",
        "--y",
        "ns:0:1:2",
        "--fix",
        "delta=0.5",
    ];
    let (code, _, err) = raygait(&sweep, None);
    assert_eq!(code, 0, "{err}");
    let made = dir.join("env/envelope.json");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&made).expect("read")).expect("json");
    let k = (0..6)
        .find(|&k| v["cells"][k]["limit"] == "strain")
        .expect("a cell bound by strain");
    let region = v["cells"][k]["binding_region"].as_str().expect("region");
    let query = |p: &Path| {
        let f = p.display().to_string();
        raygait(&["envelope", "query", &f, "--nc", "0", "--ns", "0"], None)
    };
    let (code, _, err) = query(&made);
    assert_eq!(code, 0, "{err}");
    assert!(!err.contains("not checked"), "{err}");
    let forged: [(&str, serde_json::Value, String); 2] = [
        (
            "link",
            serde_json::json!({"binding_link": {"radial": 999, "joint": 999}}),
            "binding link radial 999, joint 999 is not a link of the skeleton".into(),
        ),
        (
            "region",
            serde_json::json!({"binding_region": "ZZ"}),
            format!("binding region `ZZ` is not the region of its link (`{region}`)"),
        ),
    ];
    for (name, patch, says) in forged {
        let mut f = v.clone();
        for (key, value) in patch.as_object().expect("patch") {
            f["cells"][k][key] = value.clone();
        }
        let p = dir.join(format!("{name}.json"));
        std::fs::write(&p, f.to_string()).expect("write");
        let (code, out, err) = query(&p);
        assert_eq!((code, out.as_str()), (1, ""), "{name}: {err}");
        assert!(
            err.contains(&says) && err.contains(&format!("cells[{k}]")),
            "{err}"
        );
    }
    // Without the skeleton the query answers, and says what it could not check.
    std::fs::remove_file(&sk).expect("remove");
    let (code, out, err) = query(&dir.join("link.json"));
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("largest theta_max"), "{out}");
    assert!(
        err.contains("binding links")
            && err.contains("were not checked")
            && err.contains("fin.csv"),
        "{err}"
    );
}
