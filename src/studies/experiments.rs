//! What the studies share: their JSON and their samples per cycle. The IRJP
//! studies themselves are requests: local sensitivity, Sobol and Morris in
//! [`crate::request::sensitivity`] and [`crate::request::global`] (the
//! local study and the amplitude oracle are re-exported here, where they
//! lived), the planform perturbation in [`crate::studies::transplant`].

use crate::error::{Error, Result};
use serde::Serialize;

pub use crate::request::sensitivity::{default_oracle, run_local};

pub(crate) fn json<T: Serialize>(v: &T) -> Result<String> {
    serde_json::to_string_pretty(v).map_err(|e| Error::setting("json", e.to_string()))
}

/// Samples per cycle when a problem gives none.
pub(crate) fn default_steps() -> usize {
    100
}
