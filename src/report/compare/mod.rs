//! The files of `vamp compare`: each variant's folder (model.toml,
//! summary.json, modes.json, its re-optimisation's evaluations.csv), the
//! figures ([`figures`]), the README ([`readme`]), comparison.json and
//! table.csv, and the lines the command prints when it is done.

pub mod figures;
pub mod readme;

use super::evaluations::write_evaluations;
use super::files;
use super::plot::{write_bar_chart, write_figure};
use crate::study::compare::{ComparisonSpec, Outcome, VariantRun};
use anyhow::{Context, Result};
use serde_json::json;
use std::path::Path;
use std::time::Instant;

/// Folder of the figures, relative to the output folder.
pub const FIGURES: &str = "figures";

/// Every file of a comparison of `spec` (read from `file`) into `out`.
/// `order` is the ranking, `ran_s` the time the variants took and `start`
/// when the command began (the README's wall time runs to the figures).
/// Returns that wall time.
#[allow(clippy::too_many_arguments)]
pub fn write(
    out: &Path,
    file: &Path,
    spec: &ComparisonSpec,
    done: &[VariantRun],
    order: &[usize],
    ran_s: f64,
    threads: usize,
    start: Instant,
) -> Result<f64> {
    for (v, d) in spec.variants.iter().zip(done) {
        let dir = out.join(&v.name);
        std::fs::create_dir_all(&dir)
            .with_context(|| format!("cannot create {}", dir.display()))?;
        if let Some((study, records)) = &d.evaluations {
            write_evaluations(&dir.join("evaluations.csv"), study, records)?;
        }
        files::write_atomic(dir.join("model.toml"), d.model.to_toml_string())?;
        if let Some(s) = &d.outcome.summary {
            files::write_json(&dir.join("summary.json"), s, None)?;
        }
        if let Some(m) = &d.modes {
            files::write_json(&dir.join("modes.json"), m, None)?;
        }
    }
    let outcomes: Vec<Outcome> = done.iter().map(|d| d.outcome.clone()).collect();
    let figures = out.join(FIGURES);
    write_figure(
        &figures,
        "time_history",
        &figures::time_history(spec, done, order),
    )?;
    write_bar_chart(&figures, "bars", &figures::bars(done, order))?;
    let wall = start.elapsed().as_secs_f64();
    let simulations: usize = done.iter().map(|d| d.simulations).sum();
    let readme = readme::readme(
        spec,
        file,
        out,
        &outcomes,
        order,
        &readme::Timing {
            wall_s: wall,
            ran_s,
            threads,
            simulations,
            per_variant: done.iter().map(|d| d.wall_s).collect(),
        },
    );
    let path = out.join("README.md");
    files::write_atomic(&path, readme)
        .with_context(|| format!("cannot write {}", path.display()))?;
    let report = json!({
        "comparison": spec,
        "ranking": order.iter().map(|&i| outcomes[i].name.clone()).collect::<Vec<_>>(),
        "variants": outcomes,
        "run": {
            "wall_time_s": wall,
            "threads": threads,
            "simulations_run": simulations,
        },
    });
    files::write_json(&out.join("comparison.json"), &report, None)?;
    write_table_csv(&out.join("table.csv"), spec, &outcomes, order)?;
    Ok(wall)
}

/// The lines `vamp compare` prints when it is done: the cost and the
/// variants in ranking order with their decay rates.
pub fn summary(
    spec: &ComparisonSpec,
    done: &[VariantRun],
    order: &[usize],
    wall: f64,
    threads: usize,
) -> Vec<String> {
    let simulations: usize = done.iter().map(|d| d.simulations).sum();
    let mut lines = vec![format!(
        "{}: {} variants, {} simulations in {:.1} s on {} threads",
        spec.comparison.name,
        done.len(),
        simulations,
        wall,
        threads
    )];
    let mut rank = 0;
    for &i in order {
        let o = &done[i].outcome;
        let place = if o.decay_rate().is_some() {
            rank += 1;
            format!("{rank:>3}.")
        } else {
            "  -.".into()
        };
        let what = match o.decay_rate() {
            Some(r) => format!(
                "decay_rate_energy {r:.4} 1/s, modal ζω {}",
                o.modal_decay_rate()
                    .map_or("n/a".into(), |m| format!("{m:.4} 1/s"))
            ),
            None => format!(
                "{}: {}",
                o.status,
                o.reason.clone().unwrap_or_else(|| "no decay rate".into())
            ),
        };
        lines.push(format!("{place} {:<24} {what}", o.name));
    }
    lines
}

/// One row per variant, in ranking order.
pub fn write_table_csv(
    path: &Path,
    spec: &ComparisonSpec,
    outcomes: &[Outcome],
    order: &[usize],
) -> Result<()> {
    let mut w = files::csv_writer(path)?;
    let vars: Vec<String> = spec
        .reoptimise
        .iter()
        .flat_map(|r| r.variables.iter().map(|v| v.key.clone()))
        .collect();
    let mut header: Vec<String> = [
        "rank",
        "variant",
        "status",
        "decay_rate_energy (1/s)",
        "decay_rate_envelope (1/s)",
        "settling_time (s)",
        "min_reach_margin (m)",
        "peak_current_a (A)",
        "first_mode_freq (Hz)",
        "first_mode_damping_ratio",
        "first_mode_zeta_omega (1/s)",
        "generator_ratio (rad/m)",
        "actuator_work (J)",
        "l2_travel_m (m)",
        "limit_time (s)",
    ]
    .map(String::from)
    .to_vec();
    header.extend(vars.iter().cloned());
    header.push("reason".into());
    w.write_record(&header)?;
    let f = |v: Option<f64>| v.map(|x| format!("{x:e}")).unwrap_or_default();
    let mut rank = 0;
    for &i in order {
        let o = &outcomes[i];
        let s = o.summary.as_ref();
        let r = if o.decay_rate().is_some() {
            rank += 1;
            rank.to_string()
        } else {
            String::new()
        };
        let mut row = vec![
            r,
            o.name.clone(),
            o.status.to_string(),
            f(s.and_then(|s| s.decay_rate_energy)),
            f(s.and_then(|s| s.decay_rate_envelope)),
            f(s.and_then(|s| s.settling_time)),
            f(s.map(|s| s.min_reach_margin)),
            f(s.map(|s| s.peak_current_a)),
            f(o.first_mode.map(|m| m.freq_hz)),
            f(o.first_mode.map(|m| m.damping_ratio)),
            f(o.modal_decay_rate()),
            f(o.generator_ratio),
            f(s.map(|s| s.actuator_work_j)),
            f(s.map(|s| s.l2_travel_m)),
            f(s.and_then(|s| s.limit_time)),
        ];
        for k in 0..vars.len() {
            row.push(f(o
                .reoptimised
                .as_ref()
                .and_then(|r| r.values.get(k))
                .map(|(_, x)| *x)));
        }
        row.push(o.reason.clone().unwrap_or_default());
        w.write_record(&row)?;
    }
    files::finish_csv(w)?;
    Ok(())
}
