//! The solvers layer: numerics that know nothing of fins.
//!
//! The trust-region SQP with clarabel subproblems ([`sqp`]), one-dimensional
//! bracketing ([`bracket`]: Brent, golden section), the radix-2 FFT
//! ([`fft`]), a small
//! Levenberg–Marquardt ([`lm`]), the seeded random streams every
//! sampler draws from, and the progress counter long runs report through
//! ([`progress`]).
//!
//! May use: `crate::error` only.

pub mod bracket;
pub mod fft;
pub mod lm;
pub mod progress;
pub mod rng;
pub mod sqp;
