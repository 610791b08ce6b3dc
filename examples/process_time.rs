//! The whole `vamp simulate` process against the same simulation in
//! process: each paper case run as a fresh process, its wall time beside
//! that of `vamp::sim::simulate` on the same case in this process (the
//! ratio is of the two), and beside the run's own `wall_time_s` from
//! `summary.json` (the run inside the fresh process).
//!
//! `cargo build --release && cargo run --release --example process_time -- [DIR] [REPEATS]`
//!
//! `VAMP=PATH` times another vamp binary (an older build, say) against the
//! same in-process runs of this one.
//!
//! DIR (default: a fresh folder under the system's temporary one, removed
//! at the end whether the timing finished or not) receives the runs'
//! outputs, so it decides the file system the process writes to (each file
//! is synced before it is renamed into place). Each case runs
//! REPEATS times (default 9), the cases in turn; the table gives medians,
//! and the first line the median of `vamp --version`, the cost of starting
//! a process on this machine.

#[macro_use]
mod common;

use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::time::Instant;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let given = args.next().map(PathBuf::from);
    if given.as_ref().is_some_and(|d| d.as_os_str().is_empty()) {
        return Err("DIR is empty: give a folder for the runs' outputs".into());
    }
    let dir = given.clone().unwrap_or_else(|| {
        std::env::temp_dir().join(format!("vamp-process-time-{}", std::process::id()))
    });
    let timing = measure(&dir, args);
    // a folder of its own choosing goes, whether the timing finished or not
    if given.is_none() && dir.exists() {
        std::fs::remove_dir_all(&dir)?;
    }
    common::finish(timing)
}

/// Time every case `REPEATS` times (the rest of the arguments) with outputs
/// under `dir`, and print the table.
fn measure(
    dir: &std::path::Path,
    mut args: impl Iterator<Item = String>,
) -> Result<(), Box<dyn std::error::Error>> {
    let repeats: usize = match args.next() {
        Some(r) => r
            .parse()
            .map_err(|_| format!("REPEATS `{r}` is not a count"))?,
        None => 9,
    };
    if repeats == 0 {
        return Err("REPEATS must be at least 1".into());
    }
    // the vamp binary that $VAMP names, or the one beside this example's
    // folder (target/release/vamp)
    let vamp = match std::env::var_os("VAMP") {
        Some(v) => PathBuf::from(v),
        None => std::env::current_exe()?
            .parent()
            .and_then(|examples| examples.parent())
            .map(|release| release.join("vamp"))
            .ok_or("cannot find this example's folder")?,
    };
    if !vamp.exists() {
        return Err(format!(
            "no vamp binary at {}: run `cargo build --release` first, or name one in $VAMP",
            vamp.display()
        )
        .into());
    }
    let timed = |args: &[&str]| -> Result<f64, Box<dyn std::error::Error>> {
        let start = Instant::now();
        let status = Command::new(&vamp)
            .args(args)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .status()?;
        let wall = start.elapsed().as_secs_f64();
        if !status.success() {
            return Err(format!("vamp {} failed: {status}", args.join(" ")).into());
        }
        Ok(wall)
    };
    let start_up: Vec<f64> = (0..repeats)
        .map(|_| timed(&["--version"]))
        .collect::<Result<_, _>>()?;
    say!(
        "process start (vamp --version): {:.2} ms; outputs in {}",
        median(start_up) * 1e3,
        dir.display()
    );
    say!("| case | whole process, ms | in-process, ms | ratio | the run inside the process, ms |");
    say!("|---|---|---|---|---|");
    let cases: Vec<(&str, vamp::config::Model)> = vamp::cases::CASES
        .iter()
        .map(|c| Ok((c.name, vamp::cases::case(c.name)?)))
        .collect::<Result<_, vamp::config::ConfigError>>()?;
    // per case: the whole process, the same run in this process, and the
    // run's own wall time inside the fresh process
    let mut rows: Vec<[Vec<f64>; 3]> = vec![Default::default(); cases.len()];
    for _ in 0..repeats {
        for ((name, model), [whole, alone, inside]) in cases.iter().zip(rows.iter_mut()) {
            let out = dir.join(name);
            let out_s = out.to_string_lossy();
            whole.push(timed(&["simulate", "--case", name, "--out", &out_s])?);
            let summary: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(out.join("summary.json"))?)?;
            inside.push(
                summary["wall_time_s"]
                    .as_f64()
                    .ok_or("summary.json has no wall_time_s")?,
            );
            let start = Instant::now();
            vamp::sim::simulate(model)?;
            alone.push(start.elapsed().as_secs_f64());
        }
    }
    for ((name, _), [whole, alone, inside]) in cases.iter().zip(rows) {
        let ratio = median(whole.iter().zip(&alone).map(|(w, i)| w / i).collect());
        say!(
            "| {name} | {:.1} | {:.1} | {ratio:.2} | {:.1} |",
            median(whole) * 1e3,
            median(alone) * 1e3,
            median(inside) * 1e3
        );
    }
    Ok(())
}
