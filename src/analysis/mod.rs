//! The analysis layer: one user question per module, each as settings,
//! a solve, and a solution that carries its status.
//!
//! [`fit`] (gait from a tracked fin edge), [`feasibility`] (the
//! probability that a gait is feasible under gait and tissue uncertainty), [`maxamp`] (the largest feasible
//! flap), [`envelope`] (maxamp over a grid of two gait inputs),
//! [`sensitivity`] (IRJP and gait sensitivity: local, Sobol, Morris),
//! [`tensile`] (regional failure limits from tensile tests),
//! [`rigidity`] (the rigid-segment check) and [`design`] (the joint pattern
//! that maximizes a maxamp objective). [`space`] is the gait space
//! that maxamp and envelope search.
//!
//! May use: `crate::model`, `crate::geometry`, `crate::synth`,
//! `crate::solvers`, `crate::error`. Never files, figures or the CLI.

pub mod amplitude;
pub mod design;
pub mod envelope;
pub mod feasibility;
pub mod fit;
pub mod hydro;
pub mod maxamp;
pub mod report;
pub mod rigidity;
pub mod sensitivity;
pub mod space;
pub mod tensile;
