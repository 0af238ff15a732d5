//! The types and functions a user of the library needs, in one import:
//! `use raygait::prelude::*;`. See the crate root for a walk through them.

pub use crate::analysis::fit::{fit_track, fit_track_with, Constraint, FitOutcome, FitSettings};
pub use crate::analysis::maxamp::{
    maximize, GaitSpace, MaxAmpResult, MaxAmpSettings, Model as MaxAmpModel, Param, Target,
};
pub use crate::error::{Error, Result};
pub use crate::io::skeleton::read_skeleton;
pub use crate::io::track::read_track;
pub use crate::model::gait::{Gait, GaitDeg};
pub use crate::model::kinematics::{evaluate, EvalOptions, Stations, Workspace};
pub use crate::model::regions::{Limits, RegionSet, Verdict};
pub use crate::model::skeleton::{Skeleton, SkeletonOptions};
pub use crate::model::track::Track;
pub use crate::model::units::{Deg, Rad};

// What the requests of [`crate::request`] return and hold, from the layers
// beneath them.
pub use crate::analysis::envelope::{Axis, Demand, Envelope, ForwardAnswer, InverseAnswer};
pub use crate::analysis::feasibility::{feasible_probability, Feasibility, GaitUncertainty};
pub use crate::analysis::fit::{CiMethod, Loss};
pub use crate::analysis::hydro::{estimate as hydro_estimate, FlowConditions, HydroEstimate};
pub use crate::analysis::maxamp::{MaxAmpReport, Objective, ParetoFront};
pub use crate::analysis::report::SimulateSummary;
pub use crate::analysis::rigidity::{Align, RigidityReport};
pub use crate::analysis::sensitivity::sobol::{MorrisResult, SobolResult};
pub use crate::analysis::sensitivity::{LocalReport, MapObjective, Output};
pub use crate::analysis::tensile::{Analysis as TensileAnalysis, LimitsReport};
pub use crate::plot::strainmap::ColorBy;
pub use crate::synth::skeleton::{Planform, SynthParams};
