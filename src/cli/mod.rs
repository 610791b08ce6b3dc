//! The command line: argument parsing and the edge where models are read
//! from files and results written to disk.

pub mod cluster;
pub mod common;
pub mod compare;
pub mod frf;
pub mod map;
pub mod optimise;
pub mod output;
pub mod paper;
pub mod sensitivity;
pub mod slurm;
pub mod thresholds;

use anyhow::{Context, Result};
use clap::{Args, Parser, Subcommand};
use common::StudyArgs;
use std::path::{Path, PathBuf};
use vamp::cases::{case, CASES};
use vamp::config::Model;

/// vamp: a beam damped by a DC generator through a near-singular dyad.
#[derive(Debug, Parser)]
#[command(name = "vamp", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
    /// Run only shard K of N of a sampled study (sensitivity oat/morris/sobol,
    /// map, frf, optimise with nelder-mead, compare with [reoptimise],
    /// thresholds); then `vamp merge DIR`.
    #[arg(long, global = true, value_name = "K/N")]
    pub shard: Option<String>,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run one model and write its time series and summary.
    Simulate {
        #[command(flatten)]
        model: ModelArgs,
        /// Folder for timeseries.csv and summary.json.
        #[arg(long)]
        out: PathBuf,
    },
    /// Linear modal analysis about the rest state.
    Modes {
        #[command(flatten)]
        model: ModelArgs,
        /// Print JSON instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// List the built-in cases.
    Cases,
    /// Optimise a design: an outer optimiser over a study's variables.
    Optimise(optimise::OptimiseArgs),
    /// A design map: a study's objective and constraint scores on a grid of
    /// two of its variables, beside the first coupled mode's decay rate.
    Map(map::MapArgs),
    /// The frequency response of a design: the steady amplitude under a
    /// harmonic force over a band, simulated from rest, beside the linear one
    /// (e.g. studies/frf-inertia-free-resistor.toml).
    Frf(StudyArgs),
    /// Tune the controller threshold of each mechanism (bracketing search,
    /// fine sweep, robust optimum, plateau) and again under other assumptions
    /// (e.g. studies/paper-thresholds.toml).
    Thresholds(StudyArgs),
    /// Search the assumed parameters for a set under which the tuned
    /// thresholds and the claims come out as the paper reports them
    /// (e.g. studies/paper-calibration.toml).
    Calibrate(StudyArgs),
    /// Compare named variants of a design (each optionally re-optimised);
    /// write a table, figures and a README that ranks them (e.g.
    /// studies/geometries.toml).
    Compare(StudyArgs),
    /// Sensitivity of a study's scores to its variables: one-at-a-time
    /// sweeps, local elasticities, Morris effects or Sobol indices.
    Sensitivity(sensitivity::SensitivityArgs),
    /// Run the paper's six cases; write their results, figures and a README
    /// that checks the paper's claims.
    Paper {
        /// Output folder, e.g. results/paper.
        #[arg(long)]
        out: PathBuf,
    },
    /// Merge the shards of a study run with --shard K/N in DIR: check that
    /// every evaluation is there exactly once, then write the study's reports.
    Merge {
        /// The --out folder of the shards.
        dir: PathBuf,
        /// Worker threads for the follow-up work (default: all cores).
        #[arg(long, value_parser = common::thread_count)]
        threads: Option<usize>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
    },
    /// Write a Slurm job array that runs a sampled study as N shards, and a
    /// merge job after it (afterok); with --submit, submit both.
    Slurm(slurm::SlurmArgs),
}

/// Where a model comes from: a built-in case, a model file, overrides.
#[derive(Debug, Args)]
pub struct ModelArgs {
    /// A built-in case (see `vamp cases`); without it, MODEL.md's defaults.
    #[arg(long)]
    pub case: Option<String>,
    /// A model TOML file, applied on top of the case.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Override one key, e.g. --set generator.resistance=open (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
}

impl ModelArgs {
    /// The model these arguments describe, validated.
    pub fn load(&self) -> Result<Model> {
        let base = match &self.case {
            Some(name) => case(name)?,
            None => Model::default(),
        };
        let model = match &self.config {
            Some(path) => vamp::study::spec::overlay_file(&base, path)?,
            None => base,
        };
        let model = model.with_overrides(&self.sets)?;
        model.validate()?;
        Ok(model)
    }
}

impl Command {
    /// The output folder the command writes into, if it writes one.
    pub fn out(&self) -> Option<&Path> {
        match self {
            Command::Simulate { out, .. } | Command::Paper { out } => Some(out),
            Command::Optimise(a) => Some(&a.out),
            Command::Map(a) => Some(&a.out),
            Command::Sensitivity(a) => Some(&a.out),
            Command::Frf(a)
            | Command::Thresholds(a)
            | Command::Calibrate(a)
            | Command::Compare(a) => Some(&a.out),
            Command::Modes { .. } | Command::Cases | Command::Merge { .. } | Command::Slurm(_) => {
                None
            }
        }
    }
}

/// Run the command line. A command that writes into `--out` holds the
/// folder's lock ([`vamp::report::files::OutLock`]; a shard only its own
/// part) until it returns, so two vamps never write into one folder at once.
pub fn run(cli: Cli) -> Result<()> {
    if let Some(s) = &cli.shard {
        if !matches!(
            cli.command,
            Command::Sensitivity(_)
                | Command::Map(_)
                | Command::Frf(_)
                | Command::Optimise(_)
                | Command::Thresholds(_)
                | Command::Calibrate(_)
                | Command::Compare(_)
        ) {
            anyhow::bail!("--shard applies to the study commands only, not to this one");
        }
        cluster::set_shard(s)?;
    }
    let _lock = cli.command.out().map(cluster::lock).transpose()?;
    match cli.command {
        Command::Merge {
            dir,
            threads,
            quiet,
        } => {
            let argv = cluster::merge(&dir, threads, quiet)?;
            let cli = Cli::try_parse_from(&argv)
                .with_context(|| format!("the shards' command `{}`", argv.join(" ")))?;
            run(cli)
        }
        Command::Slurm(a) => slurm::slurm(&a),
        Command::Simulate { model, out } => {
            let m = model.load()?;
            let run = vamp::sim::simulate(&m)?;
            vamp::report::run::write_run(&out, &m, &run)?;
            eprintln!("{}", vamp::report::run::summary_line(&out, &run));
            Ok(())
        }
        Command::Modes { model, json } => {
            let m = model.load()?;
            let rep = vamp::sim::modal_analysis(&m)?;
            if json {
                crate::outln!("{}", vamp::report::run::modes_json(&rep)?);
            } else {
                output::say(&vamp::report::run::modes_table(&rep))?;
            }
            Ok(())
        }
        Command::Paper { out } => paper::paper(&out),
        Command::Thresholds(a) => thresholds::thresholds(&a),
        Command::Calibrate(a) => thresholds::calibrate(&a),
        Command::Optimise(a) => optimise::optimise(&a),
        Command::Frf(a) => frf::frf(&a),
        Command::Map(a) => map::map(&a),
        Command::Compare(a) => compare::compare(&a),
        Command::Sensitivity(a) => sensitivity::sensitivity(&a),
        Command::Cases => {
            for c in CASES {
                crate::outln!("{:<24} {}", c.name, c.about);
            }
            Ok(())
        }
    }
}
