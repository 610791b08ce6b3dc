//! `vamp map`: a design map of a study over two of its variables, from the
//! simulation and from the linear modal analysis, with heat maps.

use super::common::{pool, progress};
use anyhow::{bail, Result};
use std::path::{Path, PathBuf};
use std::time::Instant;
use vamp::study::evaluate::{Evaluator, Record};
use vamp::study::journal::ShardBy;
use vamp::study::map::{axis_variable, modal_map, simulate_map};

/// Options of `vamp map` besides the study file and the folder.
#[derive(Debug, Clone)]
pub struct MapArgs {
    pub x: String,
    pub y: String,
    pub points: usize,
    pub at: Option<PathBuf>,
    pub threads: Option<usize>,
    pub resume: bool,
    pub quiet: bool,
}

/// Run `vamp map`.
pub fn map(study: &Path, out: &Path, args: &MapArgs) -> Result<()> {
    let (spec, mut base) = vamp::study::load(study)?;
    if args.points < 2 || args.points > 201 {
        bail!("--points = {}: give 2 to 201 points per axis", args.points);
    }
    if let Some(at) = &args.at {
        base = vamp::study::best::read_best(at)?;
    }
    let ix = axis_variable(&spec.variables, &args.x).map_err(anyhow::Error::msg)?;
    let iy = axis_variable(&spec.variables, &args.y).map_err(anyhow::Error::msg)?;
    if ix == iy {
        bail!(
            "--x and --y are both {}: give two different variables",
            args.x
        );
    }
    let n = args.points;
    let m = 4 * n - 3;
    let journal = super::cluster::open_sharded(out, args.resume, ShardBy::Key)?;
    let pool = pool(args.threads)?;
    let start = Instant::now();
    let pb = progress(n * n, args.quiet);
    pb.set_message("simulated map");
    let ev = Evaluator::new(&spec, base.clone(), Some(&journal)).with_observer(|_: &Record| {
        pb.inc(1);
    });
    let sim = pool.install(|| simulate_map(&ev, ix, iy, n, &[]));
    pb.finish_and_clear();
    if super::cluster::evaluated(&journal, out)? {
        return Ok(());
    }
    let sim_wall = start.elapsed().as_secs_f64();
    let mpb = progress(0, args.quiet);
    mpb.set_message("modal map");
    let modal = pool.install(|| modal_map(&ev, ix, iy, m, &[]));
    mpb.finish_and_clear();
    let wall = start.elapsed().as_secs_f64();
    let threads = pool.current_num_threads();
    vamp::report::map::write(
        out,
        &vamp::report::map::MapView {
            study,
            spec: &spec,
            sim: &sim,
            modal: &modal,
            n,
            m,
            at: args.at.as_deref(),
            wall,
            sim_wall,
            threads,
        },
    )?;
    crate::outln!(
        "{}: {} simulated points and {} modal analyses in {wall:.1} s on {} threads",
        spec.study.name,
        n * n,
        m * m,
        threads
    );
    crate::outln!("results in {}", out.display());
    Ok(())
}
