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

pub mod error;
pub mod fastmath;
pub mod fit;
pub mod gait;
pub mod io;
pub mod kinematics;
pub mod plot;
pub mod problem;
pub mod regions;
pub mod report;
pub mod skeleton;
pub mod synth;
pub mod track;

pub use error::{Error, InputError, Result};
pub use gait::Gait;
pub use kinematics::{evaluate, EvalOptions, Stations, Workspace};
pub use skeleton::{Skeleton, SkeletonOptions};
