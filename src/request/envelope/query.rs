//! `envelope query`: answers from a saved envelope, without simulating.
//! At a point of its two axes: the largest theta_max and amplitude there
//! (and whether a demanded gait, amplitude or value holds); without a
//! point, the region of the grid that reaches a demand (see
//! [`crate::analysis::envelope::Envelope::forward`] and
//! [`crate::analysis::envelope::Envelope::inverse`]).

use crate::analysis::envelope::{Demand, Envelope, ForwardAnswer, InverseAnswer};
use crate::analysis::maxamp::Param;
use crate::error::{Error, Result};
use crate::request::{Answer, Outcome, Place, Request, Unknown};
use crate::solvers::progress::OnProgress;
use serde::{Deserialize, Serialize, Serializer};
use std::path::PathBuf;

/// A question to a saved envelope: a point of its axes, a demand, or both.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, clap::Args)]
#[serde(default)]
pub struct EnvelopeQueryRequest {
    /// An `envelope.json` (a whole envelope: merge shard files first).
    #[arg(required = true)]
    pub envelope: Option<PathBuf>,
    /// Nc at the point (when Nc is an axis).
    #[arg(long, allow_hyphen_values = true)]
    pub nc: Option<f64>,
    /// Ns at the point (when Ns is an axis).
    #[arg(long, allow_hyphen_values = true)]
    pub ns: Option<f64>,
    /// delta (deg) at the point (when delta is an axis).
    #[arg(long, allow_hyphen_values = true)]
    pub delta: Option<f64>,
    /// A gait's theta_max (deg) to check at the point.
    #[arg(long, conflicts_with = "amplitude", allow_hyphen_values = true)]
    pub theta_max: Option<f64>,
    /// A required amplitude (mm): checked at the point, or, without a point,
    /// the region that reaches it.
    #[arg(long, conflicts_with = "value", allow_hyphen_values = true)]
    pub amplitude: Option<f64>,
    /// A required value of the envelope's objective, in its unit (thrust N,
    /// efficiency, thrust per power N/W; mm for the amplitude): checked at
    /// the point, or, without a point, the region that reaches it.
    #[arg(long, conflicts_with = "theta_max", allow_hyphen_values = true)]
    pub value: Option<f64>,
    #[arg(skip)]
    #[serde(flatten, skip_serializing)]
    pub(crate) unknown: Unknown,
}

/// What `envelope query --json` prints: the answer at a point, or the
/// region that reaches a demand.
#[derive(Debug, Clone, Serialize)]
#[serde(untagged)]
pub enum QueryAnswer {
    /// At a point (the axes' values under their names, `"nc": 0.6`).
    Point(#[serde(serialize_with = "point_json")] ForwardAnswer),
    /// The region that reaches a demand.
    Region(InverseAnswer),
}

fn point_json<S: Serializer>(a: &ForwardAnswer, s: S) -> std::result::Result<S::Ok, S::Error> {
    a.to_json_value().serialize(s)
}

impl Answer for QueryAnswer {
    fn human(&self) -> String {
        match self {
            QueryAnswer::Point(a) => a.human(),
            QueryAnswer::Region(a) => a.human(),
        }
    }
}

impl EnvelopeQueryRequest {
    /// The demand given, if any (at most one: clap and
    /// [`EnvelopeQueryRequest::validate_demand`] refuse two).
    fn demand(&self) -> Option<Demand> {
        match (self.theta_max, self.amplitude, self.value) {
            (Some(t), _, _) => Some(Demand::ThetaMax(t)),
            (None, Some(m), _) => Some(Demand::Amplitude(m)),
            (None, None, Some(v)) => Some(Demand::Value(v)),
            (None, None, None) => None,
        }
    }

    /// Refuses more than one demand.
    pub fn validate_demand(&self) -> Result<()> {
        let demands = [self.theta_max, self.amplitude, self.value];
        if demands.iter().filter(|d| d.is_some()).count() > 1 {
            return Err(Error::setting(
                "envelope query",
                "give one demand: theta_max, amplitude or value",
            ));
        }
        Ok(())
    }

    /// Answers the question from `env` (a whole envelope), `name` naming it
    /// in errors.
    pub fn ask(&self, env: &Envelope, name: &str) -> Result<QueryAnswer> {
        let c = &env.config;
        let given = [
            (Param::Nc, self.nc),
            (Param::Ns, self.ns),
            (Param::Delta, self.delta),
        ];
        let axes = [c.x.param, c.y.param];
        for (p, v) in &given {
            if v.is_some() && !axes.contains(p) {
                return Err(Error::setting(
                    p.name(),
                    format!(
                        "--{} is not an axis of {name}: its axes are {} and {}",
                        p.name(),
                        c.x.param.name(),
                        c.y.param.name()
                    ),
                ));
            }
        }
        let value = |p: Param| given.iter().find(|g| g.0 == p).and_then(|g| g.1);
        match (value(c.x.param), value(c.y.param), self.demand()) {
            (Some(x), Some(y), d) => env.forward(x, y, d).map(QueryAnswer::Point),
            (None, None, Some(d)) => env.inverse(d).map(QueryAnswer::Region),
            (None, None, None) => Err(Error::setting(
                "envelope query",
                format!(
                    "give a point (--{} and --{}) or a demand (--amplitude MM, --theta-max DEG or --value V)",
                    c.x.param.name(),
                    c.y.param.name()
                ),
            )),
            _ => Err(Error::setting(
                "envelope query",
                format!(
                    "a point needs both --{} and --{}",
                    c.x.param.name(),
                    c.y.param.name()
                ),
            )),
        }
    }
}

impl Request for EnvelopeQueryRequest {
    const KIND: &'static str = "envelope_query";
    type Answer = QueryAnswer;

    fn validate(&self) -> Result<()> {
        if self.envelope.is_none() {
            return Err(Error::setting(
                "envelope",
                "name the envelope file (an envelope.json)",
            ));
        }
        self.validate_demand()
    }

    fn run(&self, at: &Place, _progress: OnProgress<'_>) -> Result<Outcome<QueryAnswer>> {
        let given = self.envelope.as_deref().unwrap_or(std::path::Path::new(""));
        let path = at.input("envelope", given)?;
        let env = Envelope::read(&path)?;
        env.check_whole(&path)?;
        let notes = env.check_bindings(&path)?.into_iter();
        let answer = self.ask(&env, &path.display().to_string())?;
        Ok(Outcome {
            answer,
            notes: notes.map(|n| format!("warning: {n}")).collect(),
        })
    }

    fn unknown(&self) -> &Unknown {
        &self.unknown
    }
}
