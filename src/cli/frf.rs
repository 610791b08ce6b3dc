//! `vamp frf`: the frequency response of a design, simulated from rest
//! under a harmonic force over a band, beside the linear response.

use super::common::{pool, progress, RunArgs, StudyArgs};
use anyhow::Result;
use std::time::Instant;
use vamp::study::evaluate::{Evaluator, Record};
use vamp::study::frf;
use vamp::study::journal::ShardBy;

/// Run `vamp frf`.
pub fn frf(args: &StudyArgs) -> Result<()> {
    let (study, out) = (args.study.as_path(), args.out.as_path());
    let RunArgs {
        threads,
        resume,
        quiet,
    } = args.run;
    let (fs, spec, base) = frf::load(study)?;
    let freqs = fs.frequencies();
    let journal = super::cluster::open_sharded(out, resume, ShardBy::Key)?;
    let pool = pool(threads)?;
    let start = Instant::now();
    let pb = progress(freqs.len(), quiet);
    let ev = Evaluator::new(&spec, base.clone(), Some(&journal)).with_observer(|_: &Record| {
        pb.inc(1);
    });
    let points = pool.install(|| frf::run(&ev, &freqs));
    pb.finish_and_clear();
    if super::cluster::evaluated(&journal, out)? {
        return Ok(());
    }
    let wall = start.elapsed().as_secs_f64();
    let threads = pool.current_num_threads();
    vamp::report::frf::write(out, study, &fs, &spec, &points, wall, threads)?;
    let line = format!(
        "{}: {} frequencies in {wall:.1} s on {threads} threads",
        spec.study.name,
        points.len(),
    );
    super::common::announce([line], out)
}
