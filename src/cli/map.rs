//! `vamp map`: a design map of a study over two of its variables, from the
//! simulation and from the linear modal analysis, with heat maps.

use super::common::{pool, progress, RunArgs};
use anyhow::Result;
use std::path::PathBuf;
use std::time::Instant;
use vamp::study::evaluate::{Evaluator, Record};
use vamp::study::journal::ShardBy;
use vamp::study::map::{self, modal_map, simulate_map};

/// Options of `vamp map`.
#[derive(Debug, Clone, clap::Args)]
pub struct MapArgs {
    /// The study file, e.g. studies/optimise-inertial.toml.
    pub study: PathBuf,
    /// The variable on the horizontal axis.
    #[arg(long)]
    pub x: String,
    /// The variable on the vertical axis.
    #[arg(long)]
    pub y: String,
    /// Output folder for map.csv, modal.csv, map.json, figures and README.md.
    #[arg(long)]
    pub out: PathBuf,
    /// Grid points per axis of the simulated map (the modal map has 4x - 3).
    #[arg(long, default_value_t = 21)]
    pub points: usize,
    /// A best.json of `vamp optimise`: the other variables at its design.
    #[arg(long)]
    pub at: Option<PathBuf>,
    #[command(flatten)]
    pub run: RunArgs,
}

/// Run `vamp map`.
pub fn map(args: &MapArgs) -> Result<()> {
    let (study, out) = (args.study.as_path(), args.out.as_path());
    let (spec, mut base) = vamp::study::load(study)?;
    map::check_points(args.points)?;
    if let Some(at) = &args.at {
        base = vamp::study::best::read_best(at)?;
    }
    let (ix, iy) = map::axes(&spec.variables, &args.x, &args.y)?;
    let n = args.points;
    let m = 4 * n - 3;
    let journal = super::cluster::open_sharded(out, args.run.resume, ShardBy::Key)?;
    let pool = pool(args.run.threads)?;
    let start = Instant::now();
    let pb = progress(n * n, args.run.quiet);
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
    let mpb = progress(0, args.run.quiet);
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
    let line = format!(
        "{}: {} simulated points and {} modal analyses in {wall:.1} s on {} threads",
        spec.study.name,
        n * n,
        m * m,
        threads
    );
    super::common::announce([line], out)
}
