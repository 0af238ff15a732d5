//! The model layer: the immutable fin and one gait on it.
//!
//! Russo et al. (2015), sections 2.1-2.3 and eqs. 1-7 (`MODEL.md`). The
//! [`skeleton::Skeleton`] is built once and validated; a
//! [`kinematics::Workspace`] holds one gait's joint positions, strains and
//! derivatives; [`regions`] turns peak strains into a verdict under regional
//! tissue limits; [`track`] holds the fin-edge displacements video gives.
//!
//! May use: `crate::error` and `crate::solvers`. Nothing above it.

pub mod chain;
pub mod failure_law;
pub mod gait;
pub mod kinematics;
pub mod limits;
pub mod regions;
pub mod skeleton;
pub mod track;
pub mod units;

mod fastmath;
