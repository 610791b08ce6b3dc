//! The driver of `vamp paper`: the six cases run and analysed in parallel,
//! then the claims checked on them.

use super::case::{outcome, CaseOutcome};
use super::claims::{assess, Claim};
use crate::cases::{case, Case, CASES};
use crate::config::Model;
use crate::sim::{modal_analysis, simulate, ModalReport, Run};
use crate::study::progress::Progress;
use anyhow::{Context, Result};
use rayon::prelude::*;

/// One case run: its model, run and modal analysis.
pub struct CaseRun {
    pub case: Case,
    pub model: Model,
    pub run: Run,
    pub modes: ModalReport,
}

/// The six cases run, what the claims need from each, and the verdicts.
pub struct PaperRun {
    pub cases: Vec<CaseRun>,
    pub outcomes: Vec<CaseOutcome>,
    pub claims: Vec<Claim>,
}

/// Run the paper's six cases on the current rayon pool and check the
/// claims on them.
pub fn run(progress: &dyn Progress) -> Result<PaperRun> {
    let models: Vec<(Case, Model)> = CASES
        .iter()
        .map(|c| Ok((*c, case(c.name)?)))
        .collect::<Result<_>>()?;
    let cases: Vec<CaseRun> = models
        .into_par_iter()
        .map(|(case, model)| -> Result<CaseRun> {
            let run = simulate(&model).with_context(|| format!("case {}", case.name))?;
            let modes = modal_analysis(&model).with_context(|| format!("case {}", case.name))?;
            progress.inc(1);
            progress.set_message(format!("{} done", case.name));
            Ok(CaseRun {
                case,
                model,
                run,
                modes,
            })
        })
        .collect::<Result<_>>()?;
    let outcomes: Vec<CaseOutcome> = cases
        .iter()
        .map(|d| outcome(&d.case, &d.model, &d.run, &d.modes))
        .collect();
    let claims = assess(&outcomes);
    Ok(PaperRun {
        cases,
        outcomes,
        claims,
    })
}
