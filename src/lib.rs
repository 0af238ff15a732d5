//! raygait: a gait feasibility optimizer for batoid pectoral fins.
//!
//! Built on the kinematic model of Russo, Blemker, Fish & Bart-Smith (2015),
//! "Biomechanical model of batoid (skates and rays) pectoral fins predicts
//! the influence of skeletal structure on fin kinematics", Bioinspir.
//! Biomim. 10 046002. The [`model::skeleton::Skeleton`] is the immutable
//! model; [`model::kinematics::Workspace`] holds one gait's results;
//! [`model::kinematics::evaluate`] fills it. Angles are radians inside the
//! library, degrees in files, on the command line and in reports.
//!
//! The folders are layers; each imports only from the layers beneath it:
//!
//! | layer | job |
//! |---|---|
//! | `solvers` | numerics that know nothing of fins |
//! | [`model`] | the fin, one gait, its strain and the verdict |
//! | `geometry`, `synth` | new skeletons from old; synthetic data |
//! | `analysis` | one user question per module |
//! | `io`, `plot` | file formats and the atomic writer; figures |
//! | [`request`] | one request type per question, read by every door |
//! | `studies` | the problem runner and the paper's experiments |
//!
//! What a user calls is public and documented here: the [`model`] (the fin,
//! one gait, its strain, the verdict), the [`request`] types (one per
//! question, as the command line, problem files and Python read them, with
//! their answers), the [`error`] types and the [`prelude`], which re-exports
//! the functions and result types of the layers beneath. The other layers
//! are the implementation: hidden from these pages, reachable only for this
//! repository's binary, Python bindings, benchmarks, fuzz targets and tests,
//! and free to change.
//!
//! # A walk through the library
//!
//! [`prelude`] holds what a user needs. On the shipped (synthetic) cownose
//! skeleton: simulate the paper's Table 1 gait, judge it against the
//! regional strain limits, find the largest feasible flap with the same
//! wave numbers, and fit a gait to a fin-edge track.
//!
//! ```
//! use raygait::prelude::*;
//! let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
//!
//! // The fin: a joint table (synthetic; its header says how it was made).
//! let (skel, _warnings) = read_skeleton(
//!     &root.join("data/skeletons/cownose.csv"),
//!     SkeletonOptions::default(),
//! )?;
//!
//! // One gait, in degrees at the edge: Table 1 of Russo et al. (2015).
//! let gait = Gait::from(GaitDeg {
//!     theta_max_deg: 1.45,
//!     nc: 0.2,
//!     ns: 0.2,
//!     delta_deg: 0.5,
//!     phase: 0.0,
//! });
//! let mut ws = Workspace::uniform(&skel, 100, EvalOptions::default())?;
//! evaluate(&skel, &mut ws, &gait)?;
//! let peak = ws.max_peak_strain();
//! assert!(peak > 0.0 && peak < 0.2, "peak strain {peak}");
//!
//! // The verdict: every link against its region's limit (mean - k*SD, k = 0).
//! let regions = RegionSet::read(&root.join("data/regions/cownose.toml"))?;
//! let limits = Limits::new(&skel, &regions, 0.0)?;
//! let verdict = Verdict::new(&skel, &ws, &limits);
//! assert!(verdict.feasible);
//!
//! // maxamp: the largest feasible theta_max with the gait's Nc, Ns, delta.
//! let space = GaitSpace::builder()
//!     .fix(Param::Nc, 0.2)
//!     .fix(Param::Ns, 0.2)
//!     .fix(Param::Delta, Deg(0.5))
//!     .free(Param::ThetaMax, Deg(0.0)..=Deg(10.0))
//!     .build()?;
//! let model = MaxAmpModel::new(&skel, &limits, Target::Tip)?;
//! let best = maximize(&model, &space, &MaxAmpSettings::default())?;
//! // The Table 1 gait is feasible, so the largest feasible one is larger.
//! assert!(best.gait.theta_max > gait.theta_max);
//! assert!(best.binding_link.is_some());
//!
//! // fit: the gait behind a fin-edge track (synthetic, made from the Table 1
//! // gait; see its header), within the strain limits.
//! let track = read_track(&root.join("data/tracks/cownose.csv"), None)?;
//! let mut settings = FitSettings::default();
//! settings.fix.period_s = Some(1.0);
//! let fit = fit_track(&skel, &track, Some(Constraint { limits: &limits }), &settings)?;
//! assert!((fit.gait.theta_max.to_degrees() - 1.45).abs() < 0.05);
//! assert!((fit.gait.nc - 0.2).abs() < 0.05);
//! # Ok::<(), raygait::Error>(())
//! ```
#![warn(missing_docs)]

pub mod error;
pub mod model;
pub mod prelude;
pub mod request;

// The implementation layers (see the crate doc): public only so that the
// binary, the Python bindings, the benchmarks, the fuzz targets and the
// tests of this repository can reach them.
#[doc(hidden)]
pub mod analysis;
#[doc(hidden)]
pub mod geometry;
#[doc(hidden)]
pub mod io;
#[doc(hidden)]
pub mod plot;
#[doc(hidden)]
pub mod solvers;
#[doc(hidden)]
pub mod studies;
#[doc(hidden)]
pub mod synth;

pub use error::{Error, InputError, PolygonFault, Result};
pub use model::gait::Gait;
pub use model::kinematics::{evaluate, EvalOptions, Stations, Workspace};
pub use model::skeleton::{Skeleton, SkeletonOptions};
