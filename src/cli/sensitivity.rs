//! `vamp sensitivity`: one sensitivity method over a study's variables,
//! around its base design or over the box; the indices, figures and a
//! README over every method run into the folder.

use super::common::{open_journal, pool, progress, RunArgs};
use anyhow::Result;
use std::fmt::Write as _;
use std::path::PathBuf;
use vamp::report;
use vamp::study::journal::ShardBy;
use vamp::study::sensitivity::run as sensitivity;

/// Options of `vamp sensitivity`.
#[derive(Debug, Clone, clap::Args)]
pub struct SensitivityArgs {
    /// The study file, e.g. studies/sensitivity-inertial.toml.
    pub study: PathBuf,
    /// Output folder for the indices (CSV, JSON), figures, README.md and
    /// journal (--resume also adds another method's results there).
    #[arg(long)]
    pub out: PathBuf,
    /// oat, local, morris or sobol (overrides sensitivity.method).
    #[arg(long)]
    pub method: Option<String>,
    /// A best.json of `vamp optimise`: its model is the base design.
    #[arg(long)]
    pub at: Option<PathBuf>,
    #[command(flatten)]
    pub run: RunArgs,
}

/// Run `vamp sensitivity`.
pub fn sensitivity(args: &SensitivityArgs) -> Result<()> {
    let (study, out) = (args.study.as_path(), args.out.as_path());
    let (spec, study_base) = vamp::study::load(study)?;
    let plan = sensitivity::plan(
        spec,
        study_base,
        study,
        args.method.as_deref(),
        args.at.as_deref(),
    )?;
    // every method but local's bisections is a fixed sample
    let journal = if plan.settings.method == vamp::study::sensitivity::Method::Local {
        open_journal(out, args.run.resume)?
    } else {
        super::cluster::open_sharded(out, args.run.resume, ShardBy::Key)?
    };
    let pool = pool(args.run.threads)?;
    let pb = progress(0, args.run.quiet);
    let mut command = format!(
        "vamp sensitivity {} --out {} --method {}",
        study.display(),
        out.display(),
        plan.settings.method.name()
    );
    if let Some(p) = &args.at {
        let _ = write!(command, " --at {}", p.display());
    }
    let study_file = study.display().to_string();
    let (mut report, records) =
        pool.install(|| sensitivity::run(&plan, &study_file, command, Some(&journal), &pb));
    pb.finish_and_clear();
    if super::cluster::evaluated(&journal, out)? {
        return Ok(());
    }
    for warning in report::sensitivity::write(out, &mut report, &plan.nominal, &records)? {
        eprintln!("{warning}");
    }
    super::common::announce(report::sensitivity::summary(&report), out)
}
