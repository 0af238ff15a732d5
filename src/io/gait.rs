//! The gait file: what `raygait fit --json` writes, or any JSON or TOML
//! object with the gait keys, read back as a gait (degrees, as in every
//! file) and, when the file carries one, the covariance of its inputs.
//!
//! The keys are `theta_max_deg`, `nc`, `ns`, `delta_deg` and optionally
//! `phase` (cycles), with `theta_max` and `delta` as equal spellings, at the
//! top level (where `fit --json` prints them) or under a `fit` or `gait`
//! table. A file that could be read two ways is refused rather than read
//! one of them silently: both spellings of one input, a key given twice, or
//! gait keys at the top level beside a `fit` or `gait` table that has them.

use crate::analysis::fit::GaitCovariance;
use crate::error::{Error, InputError, Result};
use crate::model::gait::GaitDeg;
use serde::de::{Deserializer, MapAccess, SeqAccess, Visitor};
use serde_json::{Map, Value};
use std::path::Path;

/// A gait read from a file.
#[derive(Debug, Clone, PartialEq)]
pub struct GaitFile {
    /// The gait (degrees, cycles).
    pub gait: GaitDeg,
    /// The covariance of (theta_max, nc, ns, delta, phase), in radians and
    /// cycles inside, when the file has `gait_covariance` (as `fit --json`
    /// writes it); `None` means the gait is exact.
    pub covariance: Option<Vec<Vec<f64>>>,
    /// Warnings of reading it, as `warning: ...` lines: a fit whose
    /// `status` is not `converged`.
    pub warnings: Vec<String>,
}

impl GaitFile {
    /// An exact gait (no covariance, no warnings), checked against the
    /// model's domain.
    pub fn exact(gait: GaitDeg) -> Result<GaitFile> {
        gait.validate()?;
        Ok(GaitFile {
            gait,
            covariance: None,
            warnings: Vec::new(),
        })
    }
}

/// The two spellings of each gait input, the file's own first.
const KEYS: [(&str, Option<&str>); 5] = [
    ("theta_max_deg", Some("theta_max")),
    ("nc", None),
    ("ns", None),
    ("delta_deg", Some("delta")),
    ("phase", None),
];

/// Reads the gait file at `path`.
pub(crate) fn read_gait(path: &Path) -> Result<GaitFile> {
    let text = crate::io::read_text(path)?;
    parse_gait(&text, path)
}

/// Parses gait file text; `path` labels errors.
pub fn parse_gait(text: &str, path: &Path) -> Result<GaitFile> {
    let doc = document(text, path)?;
    let fault = |reason: String| Error::input(path, None, InputError::other(None, reason));
    let has_gait = |v: &Value| {
        KEYS.iter()
            .any(|(a, b)| has(v, a) || b.is_some_and(|b| has(v, b)))
    };
    let tables: Vec<&str> = ["fit", "gait"]
        .into_iter()
        .filter(|t| doc.get(*t).is_some_and(&has_gait))
        .collect();
    let obj = match (has_gait(&doc), tables.as_slice()) {
        (true, []) => &doc,
        (false, [t]) => &doc[*t],
        (false, []) => {
            return Err(fault(
                "no gait keys (`theta_max_deg`, `nc`, `ns`, `delta_deg`) at the top level or under `fit` or `gait`".into(),
            ))
        }
        (true, [t, ..]) => {
            return Err(fault(format!(
                "gait keys at the top level and under `{t}`: keep one of them"
            )))
        }
        (false, _) => {
            return Err(fault(
                "gait keys under both `fit` and `gait`: keep one of them".into(),
            ))
        }
    };
    let mut v = [0.0; 5];
    for (slot, (name, alias)) in v.iter_mut().zip(KEYS) {
        let found = match alias.map(|a| (obj.get(name), obj.get(a), a)) {
            Some((Some(_), Some(_), a)) => {
                return Err(fault(format!(
                    "both `{name}` and `{a}` are given: they are one input, keep one"
                )))
            }
            Some((None, Some(x), a)) => Some((a, x)),
            _ => obj.get(name).map(|x| (name, x)),
        };
        *slot = match found {
            Some((key, x)) => number(x).ok_or_else(|| {
                fault(format!(
                    "gait key `{key}` is `{}`, not a finite number",
                    crate::error::clip(&x.to_string())
                ))
            })?,
            None if name == "phase" => 0.0,
            None => return Err(fault(format!("gait key `{name}` is missing"))),
        };
    }
    let gait = GaitDeg {
        theta_max_deg: v[0],
        nc: v[1],
        ns: v[2],
        delta_deg: v[3],
        phase: v[4],
    };
    gait.validate().map_err(|e| match e {
        Error::Setting { item, reason } => fault(format!("gait key `{item}` is {reason}")),
        e => e,
    })?;
    let covariance = match doc.get("gait_covariance").filter(|m| !m.is_null()) {
        Some(m) => Some(covariance(m, path)?),
        None => None,
    };
    Ok(GaitFile {
        gait,
        covariance,
        warnings: status_warning(obj, path).into_iter().collect(),
    })
}

/// The warning of a fit that did not converge: its `status` (beside the
/// gait keys, where `fit --json` prints it) is other than `converged`.
fn status_warning(obj: &Value, path: &Path) -> Option<String> {
    let status = obj.get("status")?;
    (status.as_str() != Some("converged")).then(|| {
        format!(
            "warning: {}: the fit's status is `{}`, not `converged`: its gait and covariance may not describe the track",
            path.display(),
            crate::error::clip(status.as_str().map_or(&status.to_string(), |s| s))
        )
    })
}

fn has(v: &Value, key: &str) -> bool {
    v.get(key).is_some()
}

fn number(v: &Value) -> Option<f64> {
    v.as_f64().filter(|x| x.is_finite())
}

/// The `gait_covariance` object, 5 x 5 and finite, its rows and columns
/// in the order its `names` give (each gait input once, in either
/// spelling), in the order of [`KEYS`] and radians inside.
fn covariance(m: &Value, path: &Path) -> Result<Vec<Vec<f64>>> {
    let fault = |reason: String| {
        Error::input(
            path,
            None,
            InputError::other(Some("gait_covariance".into()), reason),
        )
    };
    let shape = || {
        fault("must be {\"names\": [5 names], \"matrix\": [5 rows of 5 finite numbers]} (theta_max_deg, nc, ns, delta_deg, phase)".into())
    };
    let cov: GaitCovariance = serde_json::from_value(m.clone()).map_err(|_| shape())?;
    let square = cov.matrix.len() == 5 && cov.matrix.iter().all(|row| row.len() == 5);
    if !square || cov.matrix.iter().flatten().any(|x| !x.is_finite()) {
        return Err(shape());
    }
    let slot = |name: &str| {
        KEYS.iter()
            .position(|(a, b)| *a == name || *b == Some(name))
    };
    let slots: Vec<usize> = cov.names.iter().filter_map(|n| slot(n)).collect();
    let each_once = slots.len() == KEYS.len() && (0..KEYS.len()).all(|k| slots.contains(&k));
    if cov.names.len() != KEYS.len() || !each_once {
        return Err(fault(format!(
            "`names` is [{}]: it must name theta_max_deg, nc, ns, delta_deg and phase once each, in the order of the matrix's rows",
            crate::error::clip(&cov.names.join(", "))
        )));
    }
    let mut matrix = vec![vec![0.0; 5]; 5];
    for (a, sa) in slots.iter().enumerate() {
        for (b, sb) in slots.iter().enumerate() {
            matrix[*sa][*sb] = cov.matrix[a][b];
        }
    }
    let ordered = GaitCovariance {
        names: KEYS.iter().map(|(a, _)| a.to_string()).collect(),
        matrix,
    };
    Ok(ordered.internal())
}

/// The file's object: JSON when it starts with `{`, else TOML (which
/// refuses a repeated key itself). A JSON key repeated in any object is
/// refused: serde_json would keep the last silently.
fn document(text: &str, path: &Path) -> Result<Value> {
    if text.trim_start().starts_with('{') {
        let mut de = serde_json::Deserializer::from_str(text);
        let doc = Strict::deserialize(&mut de)
            .and_then(|s| de.end().map(|()| s.0))
            .map_err(|e| {
                Error::input(
                    path,
                    Some(e.line()),
                    InputError::other(None, format!("not a valid JSON gait file: {e}")),
                )
            })?;
        Ok(doc)
    } else {
        let doc: toml::Value =
            toml::from_str(text).map_err(|e| crate::error::toml_error(text, path, &e))?;
        if let Some((key, v)) = non_finite(&doc, "") {
            let line = text
                .lines()
                .position(|l| {
                    let last = key.rsplit('.').next().unwrap_or(&key);
                    let value = l
                        .trim_start()
                        .strip_prefix(last)
                        .and_then(|r| r.split_once('='));
                    value.is_some_and(|(_, v)| v.contains("nan") || v.contains("inf"))
                })
                .map(|i| i + 1);
            let reason = format!("`{key}` is {v}, not a finite number");
            return Err(Error::input(path, line, InputError::other(None, reason)));
        }
        serde_json::to_value(doc)
            .map_err(|e| Error::input(path, None, InputError::other(None, e.to_string())))
    }
}

/// The first float of `v` that is not finite, with its dotted key (under
/// `at`): TOML has `nan` and `inf`, which JSON values cannot hold.
fn non_finite(v: &toml::Value, at: &str) -> Option<(String, f64)> {
    let join = |k: &str| {
        if at.is_empty() {
            k.to_string()
        } else {
            format!("{at}.{k}")
        }
    };
    match v {
        toml::Value::Float(x) if !x.is_finite() => Some((at.to_string(), *x)),
        toml::Value::Table(t) => t.iter().find_map(|(k, v)| non_finite(v, &join(k))),
        toml::Value::Array(a) => a.iter().find_map(|v| non_finite(v, at)),
        _ => None,
    }
}

/// A JSON value read with every object's keys unique.
struct Strict(Value);

impl Strict {
    fn deserialize<'de, D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        d.deserialize_any(StrictVisitor).map(Strict)
    }
}

impl<'de> serde::Deserialize<'de> for Strict {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        Strict::deserialize(d)
    }
}

struct StrictVisitor;

impl<'de> Visitor<'de> for StrictVisitor {
    type Value = Value;

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a JSON value")
    }

    fn visit_bool<E>(self, v: bool) -> std::result::Result<Value, E> {
        Ok(Value::Bool(v))
    }

    fn visit_i64<E>(self, v: i64) -> std::result::Result<Value, E> {
        Ok(Value::from(v))
    }

    fn visit_u64<E>(self, v: u64) -> std::result::Result<Value, E> {
        Ok(Value::from(v))
    }

    fn visit_f64<E>(self, v: f64) -> std::result::Result<Value, E> {
        Ok(Value::from(v))
    }

    fn visit_str<E>(self, v: &str) -> std::result::Result<Value, E> {
        Ok(Value::String(v.to_string()))
    }

    fn visit_unit<E>(self) -> std::result::Result<Value, E> {
        Ok(Value::Null)
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> std::result::Result<Value, A::Error> {
        let mut out = Vec::new();
        while let Some(Strict(v)) = seq.next_element()? {
            out.push(v);
        }
        Ok(Value::Array(out))
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> std::result::Result<Value, A::Error> {
        let mut out = Map::new();
        while let Some(key) = map.next_key::<String>()? {
            let Strict(v) = map.next_value()?;
            if out.contains_key(&key) {
                return Err(serde::de::Error::custom(format!(
                    "key `{}` is given twice: keep one",
                    crate::error::clip(&key)
                )));
            }
            out.insert(key, v);
        }
        Ok(Value::Object(out))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<GaitFile> {
        parse_gait(text, Path::new("g.json"))
    }

    fn message(text: &str) -> String {
        parse(text).expect_err("refused").to_string()
    }

    #[test]
    fn reads_the_top_level_a_table_and_both_spellings() {
        let g = parse(r#"{"theta_max_deg": 1.5, "nc": 0.2, "ns": 0.1, "delta_deg": 0.5}"#)
            .expect("top level");
        assert_eq!(
            g.gait,
            GaitDeg {
                theta_max_deg: 1.5,
                nc: 0.2,
                ns: 0.1,
                delta_deg: 0.5,
                phase: 0.0
            }
        );
        assert!(g.covariance.is_none());
        let t = parse_gait(
            "[gait]\ntheta_max = 2\nnc = 0.3\nns = 0\ndelta = 0.25\nphase = 0.1\n",
            Path::new("g.toml"),
        )
        .expect("toml table");
        assert_eq!(
            (t.gait.theta_max_deg, t.gait.delta_deg, t.gait.phase),
            (2.0, 0.25, 0.1)
        );
    }

    #[test]
    fn refuses_what_could_be_read_two_ways() {
        let both = message(r#"{"theta_max_deg": 1, "theta_max": 1, "nc": 0, "ns": 0, "delta": 0}"#);
        assert!(
            both.contains("both `theta_max_deg` and `theta_max`"),
            "{both}"
        );
        let twice = message(r#"{"theta_max_deg": 1, "nc": 0, "nc": 0.2, "ns": 0, "delta": 0}"#);
        assert!(twice.contains("key `nc` is given twice"), "{twice}");
        let mixed = message(
            r#"{"theta_max_deg": 1, "nc": 0, "ns": 0, "delta": 0, "gait": {"theta_max": 2, "nc": 0, "ns": 0, "delta": 0}}"#,
        );
        assert!(mixed.contains("top level and under `gait`"), "{mixed}");
        let toml_twice = parse_gait("nc = 1\nnc = 2\n", Path::new("g.toml"))
            .expect_err("toml duplicate")
            .to_string();
        assert!(toml_twice.contains("g.toml"), "{toml_twice}");
    }

    #[test]
    fn refuses_missing_and_non_numeric_keys() {
        assert!(
            message(r#"{"theta_max_deg": 1, "nc": 0, "ns": 0}"#).contains("`delta_deg` is missing")
        );
        assert!(
            message(r#"{"theta_max_deg": "x", "nc": 0, "ns": 0, "delta": 0}"#)
                .contains("not a finite number")
        );
        assert!(message(r#"{"other": 1}"#).contains("no gait keys"));
    }

    #[test]
    fn reads_the_covariance_in_radians_and_refuses_a_bad_shape() {
        let mut m = vec![vec![0.0; 5]; 5];
        m[0][0] = 4.0;
        let cov = serde_json::json!({"names": ["theta_max_deg", "nc", "ns", "delta_deg", "phase"], "matrix": m});
        let text = serde_json::json!({"theta_max_deg": 1, "nc": 0, "ns": 0, "delta_deg": 0, "gait_covariance": cov}).to_string();
        let g = parse(&text).expect("with covariance");
        let c = g.covariance.expect("covariance");
        assert!((c[0][0] - 4.0 * (std::f64::consts::PI / 180.0).powi(2)).abs() < 1e-15);
        let bad = text.replace("[4.0,0.0,0.0,0.0,0.0]", "[4.0,0.0]");
        assert!(message(&bad).contains("gait_covariance"), "{bad}");
    }
}
