//! The questions as requests: every question of `raygait::request`,
//! answered from the same request type the command line and problem files
//! read. Python sends the request as JSON (its keyword arguments under
//! the request's own keys) and the objects it holds in memory (a
//! skeleton, regions, a track), which stand in for the files a request
//! would name; the answer comes back as the JSON the command prints with
//! `--json`, so `to_dict()` equals it by construction.

use crate::fin::{Regions, Skeleton};
use crate::lib;
use crate::track::Track;
use pyo3::prelude::*;
use raygait::request::envelope::query::EnvelopeQueryRequest;
use raygait::request::envelope::EnvelopeRequest;
use raygait::request::fit::FitRequest;
use raygait::request::global::{MorrisRequest, SobolRequest};
use raygait::request::hydro::HydroRequest;
use raygait::request::irjp::IrjpRequest;
use raygait::request::limits::LimitsRequest;
use raygait::request::maxamp::MaxampRequest;
use raygait::request::pareto::ParetoRequest;
use raygait::request::rigidity::RigidityRequest;
use raygait::request::sensitivity::LocalRequest;
use raygait::request::simulate::SimulateRequest;
use raygait::request::skeleton_synth::SkeletonSynthRequest;
use raygait::request::track_synth::TrackSynthRequest;
use raygait::request::{self, Place, Request};

/// The inputs in memory that stand in for a request's files.
struct Held {
    skeleton: Option<raygait::Skeleton>,
    regions: Option<raygait::model::regions::RegionSet>,
    track: Option<raygait::model::track::Track>,
    gait: Option<raygait::io::gait::GaitFile>,
}

impl Held {
    fn place(self) -> Place {
        let mut at = Place::cwd();
        if let Some(s) = self.skeleton {
            at = at.with_skeleton(s);
        }
        if let Some(r) = self.regions {
            at = at.with_regions(r);
        }
        if let Some(t) = self.track {
            at = at.with_track(t);
        }
        if let Some(g) = self.gait {
            at = at.with_gait(g);
        }
        at
    }
}

fn ask<R: Request>(json: &str, held: Held) -> raygait::Result<(String, Vec<String>)> {
    let r: R = request::from_json(json)?;
    let outcome = request::answer(&r, &held.place(), &raygait::solvers::progress::quiet)?;
    Ok((request::to_json(&outcome.answer)?, outcome.notes))
}

fn defaults<R: Request>() -> raygait::Result<String> {
    request::to_json(&R::default())
}

/// Answers the request of `kind` (`simulate`, `hydro`, ...) given as JSON;
/// returns the answer's JSON and the run's notes (`warning: ...`,
/// `wrote PATH`). `fit`, a fit's JSON report, stands in for the gait file.
#[pyfunction]
#[pyo3(signature = (kind, request, skeleton=None, regions=None, track=None, fit=None))]
fn answer(
    py: Python<'_>,
    kind: &str,
    request: &str,
    skeleton: Option<PyRef<'_, Skeleton>>,
    regions: Option<PyRef<'_, Regions>>,
    track: Option<PyRef<'_, Track>>,
    fit: Option<&str>,
) -> PyResult<(String, Vec<String>)> {
    let gait = fit
        .map(|text| raygait::io::gait::parse_gait(text, std::path::Path::new("<Fit>")))
        .transpose();
    let held = Held {
        skeleton: skeleton.map(|s| s.inner.clone()),
        regions: regions.map(|r| r.inner.clone()),
        track: track.map(|t| t.inner.clone()),
        gait: lib(gait)?,
    };
    let kind = kind.to_string();
    let request = request.to_string();
    lib(py.detach(move || match kind.as_str() {
        SimulateRequest::KIND => ask::<SimulateRequest>(&request, held),
        HydroRequest::KIND => ask::<HydroRequest>(&request, held),
        FitRequest::KIND => ask::<FitRequest>(&request, held),
        MaxampRequest::KIND => ask::<MaxampRequest>(&request, held),
        LimitsRequest::KIND => ask::<LimitsRequest>(&request, held),
        RigidityRequest::KIND => ask::<RigidityRequest>(&request, held),
        IrjpRequest::KIND => ask::<IrjpRequest>(&request, held),
        LocalRequest::KIND => ask::<LocalRequest>(&request, held),
        SobolRequest::KIND => ask::<SobolRequest>(&request, held),
        MorrisRequest::KIND => ask::<MorrisRequest>(&request, held),
        EnvelopeQueryRequest::KIND => ask::<EnvelopeQueryRequest>(&request, held),
        ParetoRequest::KIND => ask::<ParetoRequest>(&request, held),
        SkeletonSynthRequest::KIND => ask::<SkeletonSynthRequest>(&request, held),
        TrackSynthRequest::KIND => ask::<TrackSynthRequest>(&request, held),
        other => Err(unknown_kind(other)),
    }))
}

/// The default request of `kind` as JSON: every key with its default
/// (`null` where the command line has none), the one source of the
/// Python signatures' defaults.
#[pyfunction]
fn request_defaults(kind: &str) -> PyResult<String> {
    lib(match kind {
        SimulateRequest::KIND => defaults::<SimulateRequest>(),
        HydroRequest::KIND => defaults::<HydroRequest>(),
        FitRequest::KIND => defaults::<FitRequest>(),
        MaxampRequest::KIND => defaults::<MaxampRequest>(),
        LimitsRequest::KIND => defaults::<LimitsRequest>(),
        RigidityRequest::KIND => defaults::<RigidityRequest>(),
        IrjpRequest::KIND => defaults::<IrjpRequest>(),
        LocalRequest::KIND => defaults::<LocalRequest>(),
        SobolRequest::KIND => defaults::<SobolRequest>(),
        MorrisRequest::KIND => defaults::<MorrisRequest>(),
        EnvelopeRequest::KIND => defaults::<EnvelopeRequest>(),
        EnvelopeQueryRequest::KIND => defaults::<EnvelopeQueryRequest>(),
        ParetoRequest::KIND => defaults::<ParetoRequest>(),
        SkeletonSynthRequest::KIND => defaults::<SkeletonSynthRequest>(),
        TrackSynthRequest::KIND => defaults::<TrackSynthRequest>(),
        other => Err(unknown_kind(other)),
    })
}

fn unknown_kind(kind: &str) -> raygait::Error {
    raygait::Error::setting(
        "kind",
        format!(
            "`{}` is not a question raygait answers here",
            raygait::error::clip(kind)
        ),
    )
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(answer, m)?)?;
    m.add_function(wrap_pyfunction!(request_defaults, m)?)?;
    Ok(())
}
