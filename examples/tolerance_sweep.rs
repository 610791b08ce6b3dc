//! Which part of the accuracy contract binds the step: the paper cases at a
//! ladder of `solver.tolerance` values, each against a reference run at
//! 1e-10, with the audit refinement turned off.
//!
//! `cargo run --release --example tolerance_sweep -- [CASE ...] [KEY=VALUE ...]`
//!
//! Without a case it sweeps all six. Any `KEY=VALUE` overrides a model key
//! in every run, the reference included (for example
//! `solver.reduction="modal"`). Per tolerance it prints the steps, the
//! energy audit (a fraction of E(0); MODEL.md's bound is 1e-6) and the
//! largest `|w_a - w_a,ref|` on the output grid as a fraction of
//! `max |w_a,ref|` (MODEL.md's bound is 1e-4), with `*` beside a figure
//! that misses its bound.

#[macro_use]
mod common;

use vamp::sim::run::AUDIT_BOUND;
use vamp::sim::{simulate_with, RunOptions};

/// The tolerances swept, loosest last.
const TOLERANCES: [f64; 5] = [1.0e-7, 3.0e-7, 1.0e-6, 3.0e-6, 1.0e-5];
/// The reference run's tolerance (1e-11 moves `w_a` by under 5e-9 of its
/// peak against it on the paper cases).
const REFERENCE: f64 = 1.0e-10;
/// MODEL.md section 6: the largest change of `w_a` a converged run allows,
/// a fraction of `max |w_a|`.
const W_BOUND: f64 = 1.0e-4;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    common::finish(run())
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (sets, mut names): (Vec<&String>, Vec<&String>) =
        args.iter().partition(|a| a.contains('='));
    let all: Vec<String> = vamp::cases::CASES
        .iter()
        .map(|c| c.name.to_string())
        .collect();
    if names.is_empty() {
        names = all.iter().collect();
    }
    say_part!("| case |");
    for tol in TOLERANCES {
        say_part!(" {tol:.0e}: steps | audit | w_a error |");
    }
    say!();
    say!("|---|{}", "---|---|---|".repeat(TOLERANCES.len()));
    for name in names {
        let base = vamp::cases::case(name)?.with_overrides(&sets)?;
        let at = |tol: f64| {
            base.with_overrides(&[
                format!("solver.tolerance={tol:e}"),
                "solver.audit_refinements=0".to_string(),
            ])
        };
        let reference = simulate_with(&at(REFERENCE)?, RunOptions::default())?;
        let w_ref = &reference.series.w_attach;
        let peak = w_ref.iter().fold(0.0_f64, |m, w| m.max(w.abs()));
        say_part!("| {name} |");
        for tol in TOLERANCES {
            let run = simulate_with(&at(tol)?, RunOptions::default())?;
            let s = &run.summary;
            let gap = run
                .series
                .w_attach
                .iter()
                .zip(w_ref)
                .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()))
                / peak;
            let mark = |v: f64, bound: f64| if v < bound { "" } else { " *" };
            say_part!(
                " {} | {:.2e}{} | {:.1e}{} |",
                s.steps,
                s.energy_audit_residual,
                mark(s.energy_audit_residual, AUDIT_BOUND),
                gap,
                mark(gap, W_BOUND)
            );
        }
        say!();
    }
    Ok(())
}
