//! raygait: a gait feasibility optimizer for batoid pectoral fins.
//!
//! Built on the kinematic model of Russo, Blemker, Fish & Bart-Smith (2015),
//! "Biomechanical model of batoid (skates and rays) pectoral fins predicts
//! the influence of skeletal structure on fin kinematics", Bioinspir.
//! Biomim. 10 046002. The [`skeleton::Skeleton`] is the immutable model;
//! [`kinematics::Workspace`] holds one gait's results;
//! [`kinematics::evaluate`] fills it. Angles are radians inside the library,
//! degrees in files, on the command line and in reports.
#![warn(missing_docs)]

pub mod amplitude;
pub mod envelope;
pub mod envelope_plot;
pub mod error;
pub mod fastmath;
pub mod fit;
pub mod gait;
pub mod io;
pub mod irjp;
pub mod kinematics;
pub mod maxamp;
pub mod plot;
pub mod problem;
pub mod regions;
pub mod report;
pub mod rigidity;
pub mod sensitivity;
pub mod skeleton;
pub mod sobol;
pub mod sqp;
pub mod strainmap;
pub mod studies;
pub mod study_plots;
pub mod swap;
pub mod synth;
pub mod tensile;
pub mod track;
pub mod transplant;
pub mod vtk;

pub use error::{Error, InputError, PolygonFault, Result};
pub use gait::Gait;
pub use kinematics::{evaluate, EvalOptions, Stations, Workspace};
pub use skeleton::{Skeleton, SkeletonOptions};
