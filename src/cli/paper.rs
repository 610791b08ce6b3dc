//! `vamp paper`: run the paper's six cases, write their results, draw the
//! figures and write the README that checks the paper's claims.

use anyhow::Result;
use indicatif::{ProgressBar, ProgressStyle};
use std::path::Path;
use std::time::Instant;
use vamp::cases::CASES;
use vamp::report;
use vamp::study::paper;

/// Run the paper reproduction into `out`.
pub fn paper(out: &Path) -> Result<()> {
    let start = Instant::now();
    let bar = ProgressBar::new(CASES.len() as u64);
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} running the paper's cases [{bar:30}] {pos}/{len} {msg}",
        )
        .expect("valid progress template")
        .progress_chars("=> "),
    );
    bar.enable_steady_tick(std::time::Duration::from_millis(120));
    let bar = super::common::Bar(bar);
    let run = paper::run(&bar)?;
    bar.finish_and_clear();
    let ran = start.elapsed().as_secs_f64();
    let written = report::paper::write(out, &run)?;
    let wall = start.elapsed().as_secs_f64();
    for line in report::paper::summary(out, &run, &written, ran, wall) {
        eprintln!("{line}");
    }
    Ok(())
}
