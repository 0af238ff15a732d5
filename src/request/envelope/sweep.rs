//! The envelope run: a study read from its files, computed with a
//! checkpoint (resumed when a run is stopped), whole or as one shard of an
//! array job, and its outputs written with the heatmap.
//!
//! Cells run in parallel and each finished cell is appended, whole and with
//! its own checksum, to the checkpoint file (`crate::io::envelope`); a run
//! that is stopped resumes from it, skipping finished cells. Outputs are
//! written atomically when every cell is done; the checkpoint is then
//! removed.

use crate::analysis::envelope::{Cell, Envelope, EnvelopeSetup, Shard, Study};
use crate::error::{Error, Result};
use crate::io::envelope::{checkpoint_name, read_checkpoint, shard_file_name, Checkpoint};
use crate::io::skeleton::read_skeleton;
use crate::io::{fnv1a64, OutputSet};
use crate::model::regions::RegionSet;
use crate::model::skeleton::SkeletonOptions;
use crate::solvers::progress::{Counter, OnProgress};
use std::path::{Path, PathBuf};

impl Study {
    /// Reads the files of `setup` (paths relative to `base`) and checks
    /// every setting.
    pub fn new(setup: &EnvelopeSetup, base: &Path) -> Result<Study> {
        let path = |p: &Path| {
            if p.is_absolute() {
                p.to_path_buf()
            } else {
                base.join(p)
            }
        };
        let skel_path = path(&setup.skeleton);
        let reg_path = path(&setup.regions);
        let skel_bytes = crate::io::read(&skel_path)?;
        let reg_bytes = crate::io::read(&reg_path)?;
        let (skel, warnings) = read_skeleton(
            &skel_path,
            SkeletonOptions {
                max_rest_z: setup.max_rest_z,
                ..SkeletonOptions::default()
            },
        )?;
        let set = RegionSet::read(&reg_path)?;
        let checksums = [fnv1a64(&skel_bytes), fnv1a64(&reg_bytes)];
        Study::from_loaded(setup, skel, warnings, set, checksums)
    }
}

/// The outcome of [`run`].
#[derive(Debug)]
pub struct RunOutcome {
    /// The envelope (whole, or the shard's cells).
    pub envelope: Envelope,
    /// Cells taken from the checkpoint.
    pub resumed: usize,
    /// Cells computed in this run.
    pub computed: usize,
    /// Files written.
    pub written: Vec<PathBuf>,
    /// Notes for the user (a dropped torn record).
    pub notes: Vec<String>,
}

/// A caller's check after each finished cell: an error stops the sweep
/// there (the checkpoint keeps the cells done, so a rerun resumes).
pub type GoOn<'a> = &'a (dyn Fn() -> Result<()> + Sync);

/// Computes the envelope of `study` (or one shard) into `out_dir`,
/// resuming from its checkpoint. `progress(done, total)` is called as
/// cells finish, then `go_on()`. A whole envelope writes `envelope.json`, `envelope.csv`,
/// `envelope.svg` and `envelope.png`; a shard writes its
/// `envelope.shard-I-of-N.json`.
pub fn run(
    study: &Study,
    out_dir: &Path,
    shard: Option<Shard>,
    threads: usize,
    progress: OnProgress<'_>,
    go_on: GoOn<'_>,
) -> Result<RunOutcome> {
    let config = &study.config;
    let fingerprint = config.fingerprint();
    let total = config.cells();
    let mine: Vec<usize> = (0..total)
        .filter(|&k| shard.is_none_or(|s| s.owns(k)))
        .collect();
    // A run that cannot start is refused before it makes the checkpoint,
    // so it leaves nothing behind.
    study.ready(threads)?;
    // Held from the start, so a second run into the folder is refused
    // before it touches the checkpoint, which lives in the folder itself.
    let out = OutputSet::open(out_dir)?;
    let made_folder = !out.target().is_dir();
    crate::io::create_folder(out_dir)?;
    let ckpt = out_dir.join(checkpoint_name(shard));
    let existed = std::fs::symlink_metadata(&ckpt).is_ok();
    let resumed = read_checkpoint(&ckpt, study, shard)?;
    let mut notes = out.warnings().to_vec();
    if resumed.torn_tail {
        notes.push(format!(
            "{}: the last record was cut short (interrupted write); it is recomputed",
            ckpt.display()
        ));
    }
    let file = Checkpoint::open(&ckpt, &resumed, &fingerprint, total, shard)?;
    let todo: Vec<usize> = mine
        .iter()
        .copied()
        .filter(|k| !resumed.cells.contains_key(k))
        .collect();
    let counter = Counter::resume(mine.len() - todo.len(), mine.len(), progress);
    let appended = std::sync::atomic::AtomicUsize::new(0);
    let record = |cell: &Cell| -> Result<()> {
        file.append(cell)?;
        appended.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        counter.tick();
        go_on()
    };
    let fresh = match study.compute(&todo, threads, &record) {
        Ok(fresh) => fresh,
        Err(e) => {
            // A checkpoint this run made and put no cell in would only
            // stand in the way of the next run.
            if !existed && appended.into_inner() == 0 {
                drop(file);
                let _ = std::fs::remove_file(&ckpt);
                if made_folder {
                    // Only an empty folder: removes nothing of anyone's.
                    let _ = std::fs::remove_dir(out_dir);
                }
            }
            return Err(e);
        }
    };
    file.sync()?;
    let computed = fresh.len();
    let mut all = resumed.cells;
    let resumed_n = all.len();
    for c in fresh {
        all.insert(c.k, c);
    }
    let envelope = Envelope::new(config.clone(), shard, all.into_values().collect());
    envelope.validate(&ckpt)?;
    match shard {
        Some(s) => out.write(shard_file_name(s), envelope.to_json()?.as_bytes())?,
        None => stage_outputs(&envelope, &out)?,
    }
    let written = out.commit()?;
    std::fs::remove_file(&ckpt).map_err(|e| Error::io(&ckpt, e))?;
    Ok(RunOutcome {
        envelope,
        resumed: resumed_n,
        computed,
        written,
        notes,
    })
}

/// Writes a whole envelope's `envelope.json`, `envelope.csv` and heatmap
/// (`envelope.svg`, `envelope.png`) into `out_dir`, as one set
/// ([`OutputSet`]: all four files new, or none).
pub fn write_outputs(env: &Envelope, out_dir: &Path) -> Result<Vec<PathBuf>> {
    let out = OutputSet::open(out_dir)?;
    stage_outputs(env, &out)?;
    out.commit()
}

fn stage_outputs(env: &Envelope, out: &OutputSet) -> Result<()> {
    out.write("envelope.json", env.to_json()?.as_bytes())?;
    out.write("envelope.csv", env.to_csv().as_bytes())?;
    crate::plot::save(
        &crate::plot::envelope::Heatmap::new(env),
        &out.path("envelope"),
        crate::plot::envelope::SIZE,
    )?;
    Ok(())
}
