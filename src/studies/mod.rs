//! The studies layer: the problem runner and the paper's experiments.
//!
//! [`problem`] reads a problem TOML and runs it; it is the only module that
//! knows every problem kind. [`swap`] is the paper's swap study (section
//! 3.3); [`experiments`] holds the IRJP and sensitivity jobs; [`transplant`]
//! is the planform perturbation (section 3.3, figures 7 and 11);
//! [`findings`] checks every published finding under a criterion written
//! in its problem file; [`calibrate`] samples the synthetic anatomy against
//! those findings; [`coverage`] measures how often the fit's intervals
//! contain the truth; [`tensile`] is the run that reads its inputs and
//! writes its files and figures (the envelope's and the Pareto front's are
//! their requests', `crate::request`).
//!
//! May use: every layer below it (`analysis`, `io`, `plot` and their
//! dependencies). Only the CLI sits above it.

pub mod calibrate;
pub mod coverage;
pub mod experiments;
pub mod file;
pub mod findings;
pub mod problem;
pub mod swap;
pub mod tensile;
pub mod transplant;
