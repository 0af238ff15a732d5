//! The request layer: one request type per user question, the one
//! description that every door reads.
//!
//! A request is a plain serde struct (the keys of a problem file, the JSON
//! that Python sends) that also derives clap's `Args`, so the command line's
//! flags, their defaults and their help are the request's own fields
//! (`#[command(flatten)]` in `cli/`). Each request has one
//! [`Request::validate`], the only place its values are checked, and one
//! [`Request::run`], whose typed answer serializes to the command's
//! `--json` object. The CLI, `raygait run FILE` and Python therefore give
//! the same answer from the same inputs by construction.
//!
//! Shared pieces are types of their own, flattened into every request
//! that takes them: the fin ([`Fin`]), the limits ([`LimitsSpec`]), the
//! gait ([`GaitSpec`]), the flow ([`FlowSpec`]), the report folder
//! ([`Report`]) and a grid axis ([`GridAxis`]). Paths resolve against a
//! [`Place`]: the working folder on the command line and in Python, the
//! problem file's folder in a problem.
//!
//! May use: every layer beneath it (`io`, `plot`, `analysis` and below).
//! `studies` and the CLI sit above it.

mod axis;
mod keys;
mod lists;
mod pieces;
mod place;

pub mod design;
pub mod fit;
pub mod fit_batch;
pub mod global;
pub mod hydro;
pub mod irjp;
pub mod limits;
pub mod maxamp;
pub mod report;
pub mod rigidity;
pub mod sensitivity;
pub mod simulate;
pub mod skeleton_synth;
pub mod track_synth;

pub mod envelope;
pub mod pareto;

pub use keys::{allowed_keys, from_json, from_toml, keys_of, refuse_unknown, Unknown};
pub use lists::{space_spec, Assign, Bound, SpaceArgs};
pub use pieces::{
    parse_pair, DlcSpec, Fin, FlowSpec, GaitRef, GaitSpec, LimitsSpec, PathOrFlag, Report,
};
pub use place::Place;

pub use axis::GridAxis;

use crate::error::Result;
use crate::solvers::progress::OnProgress;
use serde::{de::DeserializeOwned, Serialize};

/// One user question: its inputs as one serde (and clap) struct.
pub trait Request: Serialize + DeserializeOwned + Default + Clone {
    /// The problem-file `kind` (also the command's name).
    const KIND: &'static str;
    /// What [`Request::run`] answers; its JSON is the command's `--json`.
    type Answer: Answer;

    /// Checks every value of the request: the one place they are checked.
    fn validate(&self) -> Result<()>;

    /// Reads the inputs named in the request (relative to `at`), answers
    /// the question and writes the outputs it asks for. Report lines for
    /// the user (`warning: ...`, `wrote PATH`) come back as notes.
    fn run(&self, at: &Place, progress: OnProgress<'_>) -> Result<Outcome<Self::Answer>>;

    /// The request's own pieces, each checked alone against a problem
    /// file's text so a fault in a flattened piece keeps its line (serde
    /// loses the position inside `flatten`).
    fn check_pieces(_text: &str) -> std::result::Result<(), toml::de::Error> {
        Ok(())
    }

    /// The keys no field took (refused by the readers).
    fn unknown(&self) -> &keys::Unknown;
}

/// The answer to a request.
pub trait Answer: Serialize {
    /// The human summary the command prints.
    fn human(&self) -> String;

    /// Whether the work succeeded in the sense of `--strict` (a solver
    /// that converged, a fit within its limits); answers without a solver
    /// always succeed.
    fn succeeded(&self) -> bool {
        true
    }
}

/// An answer with its report lines.
#[derive(Debug, Clone)]
pub struct Outcome<A> {
    /// The answer.
    pub answer: A,
    /// Lines for the user, in order: `warning: ...`, `note: ...` and
    /// `wrote PATH`.
    pub notes: Vec<String>,
}

/// Validates `request`, then runs it: what every door calls.
pub fn answer<R: Request>(
    request: &R,
    at: &Place,
    progress: OnProgress<'_>,
) -> Result<Outcome<R::Answer>> {
    request.validate()?;
    request.run(at, progress)
}

/// `value` as pretty JSON (the form every `--json` prints).
pub fn to_json<T: Serialize>(value: &T) -> Result<String> {
    serde_json::to_string_pretty(value)
        .map_err(|e| crate::error::Error::setting("json", e.to_string()))
}
