//! Reading a request from a problem file or JSON, with every key checked.
//!
//! Requests flatten their shared pieces, and serde cannot combine
//! `flatten` with `deny_unknown_fields`; each request instead ends with a
//! flattened [`Unknown`] map that collects whatever no field took, and the
//! readers here refuse it, naming the key, its line and the keys allowed.

use super::Request;
use crate::error::{clip, toml_error, Error, InputError, Result};
use serde::de::IgnoredAny;
use std::collections::BTreeMap;
use std::path::Path;

/// The keys of a request that no field took (always empty once read by
/// [`from_toml`] or [`from_json`]).
#[derive(Debug, Clone, Default, PartialEq, serde::Deserialize)]
#[serde(transparent)]
pub struct Unknown(BTreeMap<String, IgnoredAny>);

impl Unknown {
    fn keys(&self) -> impl Iterator<Item = &str> {
        self.0.keys().map(String::as_str)
    }
}

/// Every key a request of type `R` takes, in declaration order (the
/// fields of its default value; aliases are accepted beside them).
pub fn allowed_keys<R: Request>() -> Vec<String> {
    keys_of(&R::default())
}

/// The keys `value` serializes, in declaration order: the keys a problem
/// file of its type takes (aliases are accepted beside them).
pub fn keys_of<T: serde::Serialize>(value: &T) -> Vec<String> {
    match serde_json::to_value(value) {
        Ok(serde_json::Value::Object(m)) => m.keys().cloned().collect(),
        _ => Vec::new(),
    }
}

/// A request of type `R` from problem-file TOML `text`; `file` labels
/// errors. A `kind` key, which names the request, is allowed.
pub fn from_toml<R: Request>(text: &str, file: &Path) -> Result<R> {
    R::check_pieces(text).map_err(|e| toml_error(text, file, &e))?;
    let r: R = toml::from_str(text).map_err(|e| toml_error(text, file, &e))?;
    refuse_unknown(text, file, r.unknown(), allowed_keys::<R>)?;
    Ok(r)
}

/// Refuses the first key of problem-file TOML `text` (from `file`) that
/// no field took, `unknown`, but `kind`: with its line and the keys
/// `allowed` lists.
pub fn refuse_unknown(
    text: &str,
    file: &Path,
    unknown: &Unknown,
    allowed: impl FnOnce() -> Vec<String>,
) -> Result<()> {
    let Some(key) = unknown.keys().find(|k| *k != "kind") else {
        return Ok(());
    };
    let line = text
        .lines()
        .position(|l| {
            let l = l.trim_start().trim_start_matches('[');
            l.strip_prefix(key)
                .is_some_and(|rest| rest.trim_start().starts_with(['=', ']', '.']))
        })
        .map(|i| i + 1);
    Err(Error::input(file, line, unknown_key(key, &allowed())))
}

/// A request of type `R` from a JSON object (what Python sends).
pub fn from_json<R: Request>(json: &str) -> Result<R> {
    let r: R =
        serde_json::from_str(json).map_err(|e| Error::setting(R::KIND, clip(&e.to_string())))?;
    if let Some(key) = r.unknown().keys().next() {
        let allowed = allowed_keys::<R>();
        return Err(Error::setting(key, unknown_key(key, &allowed).to_string()));
    }
    Ok(r)
}

fn unknown_key(key: &str, allowed: &[String]) -> InputError {
    InputError::UnknownKey {
        key: clip(key),
        allowed: allowed
            .iter()
            .map(|k| format!("`{k}`"))
            .collect::<Vec<_>>()
            .join(", "),
    }
}

/// Checks piece `P` alone against a problem file's text, so that a fault in
/// one of its keys keeps its line (see [`Request::check_pieces`]).
pub(crate) fn piece<P: serde::de::DeserializeOwned>(
    text: &str,
) -> std::result::Result<(), toml::de::Error> {
    toml::from_str::<P>(text).map(|_| ())
}
