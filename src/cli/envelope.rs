//! `raygait envelope`: sweeps and `envelope query` (the requests of
//! `raygait::request::envelope`), and `envelope merge`.

use clap::{Args, Subcommand};
use raygait::request::envelope::query::EnvelopeQueryRequest;
use raygait::request::envelope::report::EnvelopeReportRequest;
use raygait::request::envelope::sweep::write_outputs;
use raygait::request::envelope::{best_line, EnvelopeRequest};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct EnvelopeArgs {
    #[command(subcommand)]
    cmd: Option<EnvelopeCmd>,
    #[command(flatten)]
    sweep: SweepArgs,
}

#[derive(Subcommand)]
enum EnvelopeCmd {
    /// Join the shard files of one envelope (from `--shard i/n` runs) into
    /// the whole envelope and its outputs.
    Merge(MergeArgs),
    /// Answer from a saved envelope, without simulating: the largest
    /// theta_max and amplitude at a point (and whether a gait is feasible),
    /// or, without a point, the region that reaches a demand.
    Query(QueryArgs),
    /// A saved envelope as a self-contained HTML page: a heat map to hover
    /// and click, and the fin moving in 3-D with the clicked cell's gait
    /// (DIR/report.html).
    Report(ReportArgs),
}

/// A sweep: the envelope request, written to `out/envelope` unless
/// `--out` names another folder.
#[derive(Args)]
#[command(mut_arg("regions", |a| a.required(true)))]
#[command(mut_arg("out", |a| a.default_value("out/envelope").help("Output folder")))]
struct SweepArgs {
    #[command(flatten)]
    request: EnvelopeRequest,
    /// Print the envelope (what envelope.json holds) as one JSON object
    /// instead of the summary.
    #[arg(long)]
    json: bool,
}

#[derive(Args)]
struct MergeArgs {
    /// The shard files (`envelope.shard-I-of-N.json`).
    #[arg(required = true)]
    files: Vec<PathBuf>,
    /// Output folder.
    #[arg(long, default_value = "out/envelope")]
    out: PathBuf,
}

#[derive(Args)]
struct QueryArgs {
    #[command(flatten)]
    request: EnvelopeQueryRequest,
    /// Print one JSON object.
    #[arg(long)]
    json: bool,
}

#[derive(Args)]
#[command(mut_arg("out", |a| a.required(true).help("Write DIR/report.html")))]
struct ReportArgs {
    #[command(flatten)]
    request: EnvelopeReportRequest,
    /// Print one JSON object.
    #[arg(long)]
    json: bool,
}

/// Runs `envelope` and its subcommands.
pub fn run(a: EnvelopeArgs) -> anyhow::Result<ExitCode> {
    match a.cmd {
        Some(EnvelopeCmd::Merge(m)) => merge(m),
        Some(EnvelopeCmd::Query(q)) => query(q),
        Some(EnvelopeCmd::Report(r)) => super::answer(&r.request, r.json),
        None => sweep(a.sweep),
    }
}

fn sweep(a: SweepArgs) -> anyhow::Result<ExitCode> {
    super::answer_counting(&a.request, a.json, "cells")
}

fn merge(a: MergeArgs) -> anyhow::Result<ExitCode> {
    let env = raygait::io::envelope::merge(&a.files)?;
    let written = write_outputs(&env, &a.out)?;
    println!(
        "merged {} shard files: {} cells",
        a.files.len(),
        env.cells.len()
    );
    println!("{}", best_line(&env));
    for p in &written {
        super::wrote(p);
    }
    Ok(ExitCode::SUCCESS)
}

fn query(a: QueryArgs) -> anyhow::Result<ExitCode> {
    super::answer(&a.request, a.json)
}
