//! The tensile run: records and sites files read, analysed
//! (`crate::analysis::tensile`), and one region file per species written
//! with the figures and the optional tables. It is the work of the
//! `limits` request ([`crate::request::limits`]), named here as well.

pub use crate::request::limits::{region_path, run_limits, slug, LimitsOutcome, LimitsOutput};
