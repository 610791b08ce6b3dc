//! `vamp sensitivity`: one sensitivity method over a study's variables,
//! around its base design or over the box; the indices, figures and a
//! README over every method run into the folder.

use super::common::{open_journal, pool, progress};
use anyhow::Result;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use vamp::report;
use vamp::study::journal::ShardBy;
use vamp::study::sensitivity::run as sensitivity;

/// Options of `vamp sensitivity` besides the study file and the folder.
#[derive(Debug, Clone, Default)]
pub struct SensitivityArgs {
    /// Overrides `sensitivity.method`.
    pub method: Option<String>,
    /// A `best.json` of `vamp optimise`: its model is the base design.
    pub at: Option<PathBuf>,
    pub threads: Option<usize>,
    pub resume: bool,
    pub quiet: bool,
}

/// Run `vamp sensitivity`.
pub fn sensitivity(study: &Path, out: &Path, args: &SensitivityArgs) -> Result<()> {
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
        open_journal(out, args.resume)?
    } else {
        super::cluster::open_sharded(out, args.resume, ShardBy::Key)?
    };
    let pool = pool(args.threads)?;
    let pb = progress(0, args.quiet);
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
    for line in report::sensitivity::summary(&report) {
        crate::outln!("{line}");
    }
    crate::outln!("results in {}", out.display());
    Ok(())
}
