//! `name=value` and `name=lo:hi` lists: on the command line a comma list
//! (`--fix nc=0.2,ns=0.1`, repeatable), in a problem file or JSON a table
//! (`[fix]` with `nc = 0.2`). One type each, so both doors read the same
//! entries; names are checked where the entries are used.

use serde::ser::SerializeMap;
use serde::{Deserialize, Deserializer, Serializer};
use std::collections::BTreeMap;

/// One `name=value` entry.
#[derive(Debug, Clone, PartialEq)]
pub struct Assign {
    /// The input's name.
    pub name: String,
    /// Its value (degrees for angles, cycles for the phase).
    pub value: f64,
    fault: Option<String>,
}

/// One `name=lo:hi` entry.
#[derive(Debug, Clone, PartialEq)]
pub struct Bound {
    /// The input's name.
    pub name: String,
    /// Lower and upper bound.
    pub range: [f64; 2],
    fault: Option<String>,
}

impl Assign {
    /// The entry `name=value`.
    pub fn new(name: &str, value: f64) -> Assign {
        Assign {
            name: name.to_string(),
            value,
            fault: None,
        }
    }

    /// The command line's reading of one entry: a malformed one is kept
    /// with its fault, which [`Assign::check`] refuses, so that it is
    /// refused as input (exit 1) as a malformed problem-file table is.
    pub(crate) fn lenient(s: &str) -> Result<Assign, std::convert::Infallible> {
        Ok(s.parse().unwrap_or_else(|fault| Assign {
            name: s.to_string(),
            value: f64::NAN,
            fault: Some(fault),
        }))
    }

    /// Refuses a malformed entry or a value that is not finite.
    pub fn check(&self) -> crate::error::Result<()> {
        match &self.fault {
            Some(fault) => Err(crate::error::Error::setting("--fix", fault.clone())),
            None => super::pieces::finite(&self.name, self.value),
        }
    }
}

impl Bound {
    /// As [`Assign::lenient`].
    pub(crate) fn lenient(s: &str) -> Result<Bound, std::convert::Infallible> {
        Ok(s.parse().unwrap_or_else(|fault| Bound {
            name: s.to_string(),
            range: [f64::NAN; 2],
            fault: Some(fault),
        }))
    }

    /// Refuses a malformed entry or a bound that is not finite.
    pub fn check(&self) -> crate::error::Result<()> {
        match &self.fault {
            Some(fault) => Err(crate::error::Error::setting("--bounds", fault.clone())),
            None => self
                .range
                .iter()
                .try_for_each(|v| super::pieces::finite(&self.name, *v)),
        }
    }
}

impl std::str::FromStr for Assign {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let (name, v) = s
            .split_once('=')
            .ok_or_else(|| format!("`{s}`: write NAME=VALUE, e.g. nc=0.2"))?;
        let value = v
            .trim()
            .parse()
            .map_err(|_| format!("`{s}`: `{}` is not a number", v.trim()))?;
        Ok(Assign::new(name.trim(), value))
    }
}

impl std::str::FromStr for Bound {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let form = || format!("`{s}`: write NAME=LOWER:UPPER with numbers, e.g. theta_max=0:5");
        let (name, range) = s.split_once('=').ok_or_else(form)?;
        let (lo, hi) = range.split_once(':').ok_or_else(form)?;
        match (lo.trim().parse(), hi.trim().parse()) {
            (Ok(lo), Ok(hi)) => Ok(Bound {
                name: name.trim().to_string(),
                range: [lo, hi],
                fault: None,
            }),
            _ => Err(form()),
        }
    }
}

/// A name given twice in `names`, if any.
pub(crate) fn repeated<'a>(names: impl Iterator<Item = &'a str>) -> Option<&'a str> {
    let mut seen = std::collections::BTreeSet::new();
    names.into_iter().find(|n| !seen.insert(*n))
}

/// serde for `Vec<Assign>` as a table.
pub(crate) mod assign_map {
    use super::*;

    pub(crate) fn serialize<S: Serializer>(v: &[Assign], s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(v.len()))?;
        for a in v {
            m.serialize_entry(&a.name, &a.value)?;
        }
        m.end()
    }

    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<Assign>, D::Error> {
        let m = BTreeMap::<String, f64>::deserialize(d)?;
        Ok(m.into_iter()
            .map(|(name, value)| Assign::new(&name, value))
            .collect())
    }
}

/// serde for `Vec<Bound>` as a table.
pub(crate) mod bound_map {
    use super::*;

    pub(crate) fn serialize<S: Serializer>(v: &[Bound], s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(v.len()))?;
        for b in v {
            m.serialize_entry(&b.name, &b.range)?;
        }
        m.end()
    }

    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<Bound>, D::Error> {
        let m = BTreeMap::<String, [f64; 2]>::deserialize(d)?;
        Ok(m.into_iter()
            .map(|(name, range)| Bound {
                name,
                range,
                fault: None,
            })
            .collect())
    }
}

/// The [`SpaceSpec`](crate::analysis::space::SpaceSpec) of fixed inputs,
/// bounds, freed inputs and a delta ratio, names in either spelling
/// (`theta_max_deg` is `theta_max`) and each given once.
pub fn space_spec(
    fix: &[Assign],
    bounds: &[Bound],
    free: &[String],
    delta_ratio: Option<f64>,
) -> crate::error::Result<crate::analysis::space::SpaceSpec> {
    use crate::analysis::space::{Param, SpaceSpec};
    use crate::error::Error;
    let canonical = |k: &str| {
        Param::from_name(k).map_or_else(|| k.trim().to_string(), |p| p.name().to_string())
    };
    let mut spec = SpaceSpec {
        free: free.iter().map(|f| canonical(f)).collect(),
        delta_ratio,
        ..SpaceSpec::default()
    };
    for a in fix {
        if spec.fix.insert(canonical(&a.name), a.value).is_some() {
            return Err(Error::setting(
                "--fix",
                format!("`{}` is given twice", a.name),
            ));
        }
    }
    for b in bounds {
        if spec.bounds.insert(canonical(&b.name), b.range).is_some() {
            return Err(Error::setting(
                "--bounds",
                format!("`{}` is given twice", b.name),
            ));
        }
    }
    Ok(spec)
}

/// The gait space a search runs over: fixed inputs, bounds, inputs freed
/// beyond theta_max, Nc and Ns, and delta tied to theta_max (the keys and
/// flags of `maxamp`, `hydro pareto` and `envelope`; an envelope's free
/// inputs are its axes, so it takes no `free` and bounds theta_max only).
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, Deserialize, clap::Args)]
#[serde(default)]
pub struct SpaceArgs {
    /// Fixed inputs, e.g. `nc=0.2,ns=0.1` (names theta_max, nc, ns, delta,
    /// phase, or theta_max_deg, delta_deg; theta_max and delta in degrees,
    /// phase in cycles). Unless fixed or freed, delta is 0 (in an envelope,
    /// every input that is not an axis).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, value_parser = Assign::lenient)]
    #[serde(with = "assign_map")]
    pub fix: Vec<Assign>,
    /// Bounds of free inputs, e.g. `theta_max=0:5,nc=0:1.5` (names and
    /// units as --fix). Unless given: theta_max 0:10, nc 0:2.5, ns -1:1,
    /// delta -10:10 (as fit). An envelope bounds theta_max only.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, value_parser = Bound::lenient)]
    #[serde(with = "bound_map")]
    pub bounds: Vec<Bound>,
    /// Inputs to free beyond theta_max, nc, ns (e.g. `delta`); not in an
    /// envelope, whose axes are its free inputs.
    #[arg(long, value_delimiter = ',')]
    pub free: Vec<String>,
    /// Tie delta to theta_max: delta = RATIO * theta_max (a fixed up:down
    /// flap ratio (1 + RATIO)/(1 - RATIO)).
    #[arg(long, allow_hyphen_values = true)]
    pub delta_ratio: Option<f64>,
}

impl SpaceArgs {
    /// Whether any input is fixed, freed or tied (bounds aside).
    pub(crate) fn shapes_the_gait(&self) -> bool {
        !self.fix.is_empty() || !self.free.is_empty() || self.delta_ratio.is_some()
    }

    /// Refuses a malformed or non-finite entry.
    pub(crate) fn check_entries(&self) -> crate::error::Result<()> {
        self.fix.iter().try_for_each(Assign::check)?;
        self.bounds.iter().try_for_each(Bound::check)
    }

    /// Refuses a malformed or non-finite entry, and a space that cannot be
    /// built.
    pub fn validate(&self) -> crate::error::Result<()> {
        self.check_entries()?;
        self.spec()?.space().map(|_| ())
    }

    /// The space's [`SpaceSpec`](crate::analysis::space::SpaceSpec).
    pub fn spec(&self) -> crate::error::Result<crate::analysis::space::SpaceSpec> {
        space_spec(&self.fix, &self.bounds, &self.free, self.delta_ratio)
    }
}
