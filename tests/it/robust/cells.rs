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
