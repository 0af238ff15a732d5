//! The report of one gait on one fin as one HTML page: the fin in 3-D, the
//! fit (when the gait came from a track), the verdict in words with its two
//! numbers, the headroom, the flow, the strain map with a per-region table,
//! and the provenance. The request layer (`request::report`) computes every
//! number; this module only lays them out.

use super::fin3d::{FinScene, SceneGait};
use super::{escape, inline_svg, page, script_json, table, viewer};
use crate::analysis::feasibility::Feasibility;
use crate::analysis::fit::FitReport;
use crate::analysis::hydro::{FlowConditions, HydroEstimate};
use crate::analysis::report::{SimulateSummary, VerdictLine};
use crate::error::Result;
use crate::model::regions::Verdict;
use serde::Serialize;
use std::fmt::Write as _;

static SCRIPT: &str = include_str!("../../../assets/report/report.js");

/// The fit part: its figure (SVG text) and report.
#[derive(Debug, Clone)]
pub struct FitPart {
    /// The model-against-track figure with its 95% band.
    pub svg: String,
    /// The fit's report (its intervals and errors).
    pub report: FitReport,
}

/// One largest flap: at the limits' level, or at a confidence.
#[derive(Debug, Clone, Serialize)]
pub struct Largest {
    /// Its theta_max (deg).
    pub theta_max_deg: f64,
    /// Its peak-to-peak amplitude at the target (mm).
    pub amplitude_mm: f64,
    /// At the limits' level, the region that binds it, if one does; at a
    /// confidence, the region most likely to fail first there.
    pub binding_region: Option<String>,
    /// At a confidence, the probability that every region holds there.
    pub feasible_probability: Option<f64>,
}

/// The headroom part.
#[derive(Debug, Clone, Serialize)]
pub struct HeadroomPart {
    /// The given gait's amplitude at the target (mm).
    pub given_amplitude_mm: f64,
    /// The largest feasible flap at the limits' level.
    pub at_level: Largest,
    /// The confidence P and the largest flap that holds with at least P.
    pub at_confidence: Option<(f64, Largest)>,
}

/// One input file of the report.
#[derive(Debug, Clone, Serialize)]
pub struct Input {
    /// What it is (`skeleton`, `regions`, `track`, `gait`).
    pub role: String,
    /// The path as given (or what stood in for it).
    pub path: String,
    /// FNV-1a 64 of its bytes (hex); `None` for an input held in memory.
    pub checksum: Option<String>,
}

/// Everything the report shows.
#[derive(Debug, Clone)]
pub struct ReportContent {
    /// The title.
    pub title: String,
    /// Where the gait came from, in words.
    pub source: String,
    /// The fin for the 3-D view.
    pub scene: FinScene,
    /// The gait it moves with.
    pub gait: SceneGait,
    /// The simulation's summary.
    pub summary: SimulateSummary,
    /// The verdict at level k.
    pub verdict: Verdict,
    /// The probability that every region holds.
    pub feasibility: Feasibility,
    /// The verdict line and its numbers.
    pub verdict_line: VerdictLine,
    /// The fit, when the gait came from a track.
    pub fit: Option<FitPart>,
    /// The headroom.
    pub headroom: HeadroomPart,
    /// The flow and its estimate, when flow conditions were given.
    pub hydro: Option<(FlowConditions, HydroEstimate)>,
    /// The strain map (SVG text).
    pub strain_map_svg: String,
    /// The inputs.
    pub inputs: Vec<Input>,
    /// The command that remakes the report.
    pub command: String,
}

/// The data the page's script reads.
#[derive(Serialize)]
struct Data<'a> {
    scene: &'a FinScene,
    gait: &'a SceneGait,
    verdict_line: &'a str,
    feasible_probability: f64,
}

fn pct(v: f64) -> String {
    format!("{:.2}%", 100.0 * v)
}

fn prob(v: f64) -> String {
    format!("{v:.4}")
}

fn verdict_section(c: &ReportContent) -> String {
    let v = &c.verdict;
    let line = &c.verdict_line;
    let class = if v.feasible {
        ""
    } else {
        " class=\"not-feasible\""
    };
    let mut out = format!(
        "<section id=\"verdict\">\n<h2>The verdict</h2>\n<p id=\"verdict-line\"{class}>{}</p>\n<ul>\n",
        escape(&line.verdict_line)
    );
    let over: Vec<&str> = v
        .regions
        .iter()
        .filter(|r| r.links_over > 0)
        .map(|r| r.name.as_str())
        .collect();
    let level = if over.is_empty() {
        format!(
            "<strong>{}</strong> is the level-k verdict (k = {}): every region's peak strain over the cycle is at or \
             below its limit at that level.{}",
            if v.feasible { "FEASIBLE" } else { "NOT FEASIBLE" },
            v.level,
            if v.level == 0.0 {
                " A region exactly at its mean limit would still fail in half of all fins, so this is a \
                 statement about the limits, not a promise that the fin holds."
            } else {
                ""
            }
        )
    } else {
        format!(
            "<strong>NOT FEASIBLE</strong> is the level-k verdict (k = {}): the peak strain of region{} {} passes \
             its limit at that level ({} of the fin area over its limit).",
            v.level,
            if over.len() == 1 { "" } else { "s" },
            escape(&over.join(", ")),
            pct(v.exceed_area_fraction)
        )
    };
    let _ = writeln!(out, "<li>{level}</li>");
    let gait = if c.feasibility.sampled_dimensions > 0 {
        "and the gait drawn from its fitted uncertainty"
    } else {
        "the gait taken as exact"
    };
    let _ = writeln!(
        out,
        "<li><strong>{}</strong> is the probability that every region holds at once, each region's failure strain \
         drawn from its measured law ({gait}). It answers a different question from the verdict: how often a fin \
         like this one would survive this gait. The two agree in kind when the probability is near 1 (feasible) \
         or near 0 (not feasible); between them the probability says how close the call is.</li>",
        prob(line.feasible_probability)
    );
    match (&line.fails_first_region, line.fails_first_probability) {
        (Some(r), Some(p)) => {
            let _ = writeln!(
                out,
                "<li><strong>{}</strong> is the region most likely to fail first, with probability {}: where the \
                 fin would tear first if it tore.</li>",
                escape(r),
                prob(p)
            );
        }
        _ => out.push_str("<li>No region failed in any tissue draw.</li>\n"),
    }
    out.push_str("</ul>\n</section>\n");
    out
}

fn headroom_section(c: &ReportContent) -> String {
    let h = &c.headroom;
    let binds = |l: &Largest| match &l.binding_region {
        Some(r) => format!("region <strong>{}</strong> binds", escape(r)),
        None => "no region binds (a bound of the search does)".into(),
    };
    let change = |mm: f64| {
        let c = 100.0 * (mm / h.given_amplitude_mm - 1.0);
        format!(
            "{:.1}% {} this gait",
            c.abs(),
            if c >= 0.0 { "above" } else { "below" }
        )
    };
    let mut out = format!(
        "<section id=\"headroom\">\n<h2>The headroom</h2>\n<p>This gait flaps the tip {:.2} mm peak to peak. At the \
         same Nc, Ns, phase and up:down ratio, the largest flap within the limits (k = {}) is <strong>{:.2} mm</strong> \
         (theta_max {:.4} deg), {}; {}.</p>\n",
        h.given_amplitude_mm,
        c.verdict.level,
        h.at_level.amplitude_mm,
        h.at_level.theta_max_deg,
        change(h.at_level.amplitude_mm),
        binds(&h.at_level)
    );
    if let Some((p, l)) = &h.at_confidence {
        let first = match &l.binding_region {
            Some(r) => format!(
                "; there region <strong>{}</strong> is the most likely to fail first",
                escape(r)
            ),
            None => String::new(),
        };
        let _ = writeln!(
            out,
            "<p>With confidence P = {p}, the largest flap whose probability that every region holds is at least P \
             (failure strains drawn from their laws) is <strong>{:.2} mm</strong> (theta_max {:.4} deg), {}{first}.</p>",
            l.amplitude_mm,
            l.theta_max_deg,
            change(l.amplitude_mm),
        );
    }
    out.push_str("</section>\n");
    out
}

fn fit_section(f: &FitPart) -> String {
    let s = &f.report.fit;
    let ci = &s.ci95;
    let row = |name: &str, unit: &str, v: f64, i: Option<[f64; 2]>| {
        let (lo, hi) = i.map_or(("-".into(), "-".into()), |[a, b]| {
            (format!("{a:.4}"), format!("{b:.4}"))
        });
        vec![escape(name), format!("{v:.4}"), lo, hi, escape(unit)]
    };
    let rows = vec![
        row("theta_max", "deg", s.theta_max_deg, ci.theta_max_deg),
        row("Nc", "", s.nc, ci.nc),
        row("Ns", "", s.ns, ci.ns),
        row("delta", "deg", s.delta_deg, ci.delta_deg),
        row("phase", "cycles", s.phase, ci.phase),
        row("period", "s", s.period_s, ci.period_s),
    ];
    format!(
        "<section id=\"fit\">\n<h2>The fit</h2>\n<figure>{}</figure>\n\
         <p>Status {}, RMS error {:.3} mm, nrmse {:.2}% of the data's peak-to-peak (error / amplitude {:.2}%). \
         The 95% intervals ({}) cover the track's noise, not a difference between the fin in the track and the \
         skeleton.</p>\n{}</section>\n",
        inline_svg(&f.svg),
        escape(&format!("{:?}", s.status).to_lowercase()),
        s.rmse_mm,
        100.0 * s.nrmse,
        100.0 * s.error_by_amplitude,
        escape(&format!("{:?}", s.ci_method).to_lowercase()),
        table(
            "intervals",
            &["input", "estimate", "95% low", "95% high", "unit"],
            &rows
        )
    )
}

fn flow_section(flow: &FlowConditions, e: &HydroEstimate) -> String {
    let rows = vec![
        vec!["speed U".into(), format!("{:.3}", flow.speed), "m/s".into()],
        vec![
            "frequency f".into(),
            format!("{:.3}", flow.frequency),
            "Hz".into(),
        ],
        vec!["thrust".into(), format!("{:.4}", e.thrust_n), "N".into()],
        vec!["power".into(), format!("{:.4}", e.power_w), "W".into()],
        vec![
            "Froude efficiency".into(),
            e.efficiency
                .map_or("undefined (no net thrust)".into(), |v| format!("{v:.3}")),
            String::new(),
        ],
        vec![
            "Strouhal number".into(),
            format!("{:.3}", e.strouhal),
            String::new(),
        ],
    ];
    format!(
        "<section id=\"flow\">\n<h2>The flow</h2>\n<p>First-order strip theory (Theodorsen and Garrick) at the given \
         speed and frequency; see docs/hydro.md for what it leaves out.</p>\n{}</section>\n",
        table("flow-table", &["quantity", "value", "unit"], &rows)
    )
}

fn strain_section(c: &ReportContent) -> String {
    let rows: Vec<Vec<String>> = c
        .verdict
        .regions
        .iter()
        .zip(&c.feasibility.regions)
        .map(|(v, f)| {
            vec![
                escape(&v.name),
                pct(v.limit),
                v.peak_strain.map_or("-".into(), pct),
                v.margin.map_or("-".into(), pct),
                format!("{} of {}", v.links_over, v.links),
                prob(f.holds_probability),
                prob(f.fails_first_probability),
            ]
        })
        .collect();
    format!(
        "<section id=\"strain\">\n<h2>Strain map and regions</h2>\n<p>Peak strain {} (link radial {}-{}, joint {}); \
         margin amplitude {:.2} mm peak to peak.</p>\n<figure>{}</figure>\n{}</section>\n",
        pct(c.summary.peak_strain),
        c.summary.peak_radial,
        c.summary.peak_radial + 1,
        c.summary.peak_joint,
        c.summary.margin_amplitude_mm,
        inline_svg(&c.strain_map_svg),
        table(
            "regions",
            &[
                "region",
                "limit",
                "peak strain",
                "margin",
                "links over",
                "P(holds)",
                "P(fails first)"
            ],
            &rows
        )
    )
}

fn provenance_section(c: &ReportContent) -> String {
    let rows: Vec<Vec<String>> = c
        .inputs
        .iter()
        .map(|i| {
            vec![
                escape(&i.role),
                format!("<code>{}</code>", escape(&i.path)),
                i.checksum
                    .as_deref()
                    .map_or("held in memory".into(), |s| format!("<code>{s}</code>")),
            ]
        })
        .collect();
    format!(
        "<section id=\"provenance\">\n<h2>Provenance</h2>\n{}<p>raygait {}, three.js {} (vendored, MIT licence). \
         Checksums are FNV-1a 64 of each file's bytes.</p>\n<p>Remake this report with:</p>\n\
         <p class=\"cmd\" id=\"command\">{}</p>\n</section>\n",
        table("inputs", &["input", "file", "FNV-1a 64"], &rows),
        env!("CARGO_PKG_VERSION"),
        super::THREE_VERSION,
        escape(&c.command)
    )
}

/// The report page (see the module doc).
pub fn report_page(c: &ReportContent) -> Result<String> {
    let mut body = format!(
        "<h1>{}</h1>\n<p class=\"lead\">{}</p>\n<section id=\"fin\">\n<h2>The fin in 3-D</h2>\n{}</section>\n",
        escape(&c.title),
        escape(&c.source),
        viewer(!c.scene.regions.is_empty())
    );
    body.push_str(&verdict_section(c));
    body.push_str(&headroom_section(c));
    if let Some(f) = &c.fit {
        body.push_str(&fit_section(f));
    }
    if let Some((flow, e)) = &c.hydro {
        body.push_str(&flow_section(flow, e));
    }
    body.push_str(&strain_section(c));
    body.push_str(&provenance_section(c));
    let data = script_json(&Data {
        scene: &c.scene,
        gait: &c.gait,
        verdict_line: &c.verdict_line.verdict_line,
        feasible_probability: c.verdict_line.feasible_probability,
    })?;
    page(&c.title, &body, &data, SCRIPT)
}
