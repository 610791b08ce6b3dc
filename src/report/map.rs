//! The files of `vamp map`: map.csv, modal.csv, map.json, the heat maps
//! and the README.

use super::files::{csv_writer, finish_csv, write_atomic, write_json};
use super::heatmap::{write_heatmaps, Grid, HeatMap};
use super::optimise::num;
use crate::study::map::{Axis, ModalMap, SimMap};
use crate::study::score::unit;
use crate::study::spec::SCORES;
use crate::study::StudySpec;
use anyhow::Result;
use serde_json::json;
use std::fmt::Write;
use std::path::Path;

/// What a design map found and how it was asked for.
pub struct MapView<'a> {
    pub study: &'a Path,
    pub spec: &'a StudySpec,
    pub sim: &'a SimMap,
    pub modal: &'a ModalMap,
    /// Grid points per axis of the simulated and of the modal map.
    pub n: usize,
    pub m: usize,
    /// The best.json whose design the other variables are at, if any.
    pub at: Option<&'a Path>,
    pub wall: f64,
    pub sim_wall: f64,
    pub threads: usize,
}

/// Axis coordinates as drawn: log10 for a log-scaled variable.
fn drawn(a: &Axis) -> (Vec<f64>, String) {
    if a.log {
        (
            a.values.iter().map(|v| v.log10()).collect(),
            format!("log10 {}", a.key),
        )
    } else {
        (a.values.clone(), a.key.clone())
    }
}

/// Every file of a design map into `out`.
pub fn write(out: &Path, view: &MapView) -> Result<()> {
    let MapView {
        study,
        spec,
        sim,
        modal,
        n,
        m,
        at,
        wall,
        sim_wall,
        threads,
    } = *view;
    let score = &spec.objective.score;
    // the grids: the objective score where the run is ok, each constraint score
    let grid = |name: &str| -> Vec<Vec<Option<f64>>> {
        sim.cells
            .iter()
            .map(|row| {
                row.iter()
                    .map(|e| {
                        e.status
                            .is_ok()
                            .then(|| e.scores.get(name).copied().flatten())
                            .flatten()
                    })
                    .collect()
            })
            .collect()
    };
    let objective = grid(score);
    // the best feasible grid point
    let better = |a: f64, b: f64| spec.objective.sense.better(a, b);
    let mut best: Option<(usize, usize, f64)> = None;
    for (j, row) in sim.cells.iter().enumerate() {
        for (i, e) in row.iter().enumerate() {
            if let Some(v) = e.objective {
                if best.is_none_or(|b| better(v, b.2)) {
                    best = Some((i, j, v));
                }
            }
        }
    }
    // CSV of the simulated grid
    let mut w = csv_writer(out.join("map.csv"))?;
    let mut header = vec![
        sim.x.key.clone(),
        sim.y.key.clone(),
        "status".into(),
        "feasible".into(),
    ];
    header.push(format!("objective: {score} ({})", unit(score)));
    header.extend(SCORES.iter().map(|(s, u)| format!("{s} ({u})")));
    // why a point is infeasible or failed, as the journal records it
    header.push("reason".into());
    w.write_record(&header)?;
    for (j, row) in sim.cells.iter().enumerate() {
        for (i, e) in row.iter().enumerate() {
            let mut r = vec![
                format!("{:e}", sim.x.values[i]),
                format!("{:e}", sim.y.values[j]),
                e.status.to_string(),
                e.feasible.to_string(),
                e.objective.map(|v| format!("{v:e}")).unwrap_or_default(),
            ];
            r.extend(SCORES.iter().map(|(s, _)| {
                e.scores
                    .get(*s)
                    .copied()
                    .flatten()
                    .map(|v| format!("{v:e}"))
                    .unwrap_or_default()
            }));
            r.push(e.reason.clone().unwrap_or_default());
            w.write_record(&r)?;
        }
    }
    finish_csv(w)?;
    let mut w = csv_writer(out.join("modal.csv"))?;
    w.write_record([
        modal.x.key.as_str(),
        modal.y.key.as_str(),
        "first_mode_decay_rate (1/s)",
    ])?;
    for (j, row) in modal.rate.iter().enumerate() {
        for (i, v) in row.iter().enumerate() {
            w.write_record([
                format!("{:e}", modal.x.values[i]),
                format!("{:e}", modal.y.values[j]),
                v.map(|v| format!("{v:e}")).unwrap_or_default(),
            ])?;
        }
    }
    finish_csv(w)?;
    let constraint_grids: Vec<serde_json::Value> = spec
        .constraints
        .iter()
        .map(|c| json!({"score": c.score, "min": c.min, "max": c.max, "grid": grid(&c.score)}))
        .collect();
    write_json(
        &out.join("map.json"),
        &json!({
            "study": spec.study.name,
            "x": sim.x,
            "y": sim.y,
            "objective": { "score": score, "grid": objective },
            "constraints": constraint_grids,
            "feasible": sim.cells.iter().map(|r| r.iter().map(|e| e.feasible).collect::<Vec<_>>()).collect::<Vec<_>>(),
            "best": best.map(|(i, j, v)| json!({ sim.x.key.clone(): sim.x.values[i], sim.y.key.clone(): sim.y.values[j], "objective": v })),
            "modal": modal,
            "wall_time_s": wall,
            "simulated_wall_time_s": sim_wall,
            "threads": threads,
        }),
        Some(spec.study.seed),
    )?;
    // figures
    let (xs, xl) = drawn(&sim.x);
    let (ys, yl) = drawn(&sim.y);
    let (mxs, _) = drawn(&modal.x);
    let (mys, _) = drawn(&modal.y);
    let marker: Vec<(f64, f64, String)> = best
        .map(|(i, j, _)| vec![(xs[i], ys[j], "best feasible grid point".to_string())])
        .unwrap_or_default();
    let bound = |c: &crate::study::spec::Constraint| -> Option<(Grid, f64, String)> {
        let level = c.max.or(c.min)?;
        Some((
            grid(&c.score),
            level,
            format!("{} = {level} {}", c.score, unit(&c.score)),
        ))
    };
    let mut maps = vec![HeatMap {
        title: format!("{score} ({}), simulated", unit(score)),
        x_label: xl.clone(),
        y_label: yl.clone(),
        x: xs.clone(),
        y: ys.clone(),
        z: objective.clone(),
        contours: 8,
        boundary: spec
            .constraints
            .iter()
            .rev()
            .find_map(|c| (c.score != "min_reach_margin").then(|| bound(c)).flatten())
            .or_else(|| spec.constraints.first().and_then(bound)),
        markers: marker.clone(),
    }];
    maps.push(HeatMap {
        title: "first coupled mode's decay rate zeta omega (1/s), linear modal analysis".into(),
        x_label: xl.clone(),
        y_label: yl.clone(),
        x: mxs,
        y: mys,
        z: modal.rate.clone(),
        contours: 8,
        boundary: None,
        markers: marker.clone(),
    });
    write_heatmaps(out, "map", &maps)?;
    for c in &spec.constraints {
        write_heatmaps(
            out,
            &format!("map_{}", c.score),
            &[HeatMap {
                title: format!("{} ({}), simulated", c.score, unit(&c.score)),
                x_label: xl.clone(),
                y_label: yl.clone(),
                x: xs.clone(),
                y: ys.clone(),
                z: grid(&c.score),
                contours: 6,
                boundary: bound(c),
                markers: marker.clone(),
            }],
        )?;
    }
    // README
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# {}: design map over {} and {}\n",
        spec.study.name, sim.x.key, sim.y.key
    );
    let _ = writeln!(
        s,
        "Generated by `vamp map {} --x {} --y {} --points {n} --out {}`{}: {} simulated designs ({}x{}) and {} modal analyses ({}x{}), wall time {:.1} s on {} threads; the other variables at the {}.\n",
        study.display(),
        sim.x.key,
        sim.y.key,
        out.display(),
        at.as_ref().map(|p| format!(" --at {}", p.display())).unwrap_or_default(),
        n * n,
        n,
        n,
        m * m,
        m,
        m,
        wall,
        threads,
        if at.is_some() { "design of the given best.json" } else { "study's base design" }
    );
    match best {
        Some((i, j, v)) => {
            let _ = writeln!(
                s,
                "Best feasible grid point: {} = {}, {} = {}: {score} = {} {} (the objective of the study, with its constraints).\n",
                sim.x.key,
                num(Some(sim.x.values[i])),
                sim.y.key,
                num(Some(sim.y.values[j])),
                num(Some(v)),
                unit(score)
            );
        }
        None => {
            let _ = writeln!(s, "No grid point is feasible.\n");
        }
    }
    let _ = writeln!(
        s,
        "![map](map.png)\n\nTop: the simulated {score}, grey where the run failed; red: the boundary of a rating constraint. \
         Bottom: the decay rate zeta omega of the first coupled mode of the linearised system (MODEL.md section 7), \
         which the simulated energy decay rate follows where the response is one mode and the dyad stays near its rest pose.\n"
    );
    for c in &spec.constraints {
        let _ = writeln!(s, "![{}](map_{}.png)\n", c.score, c.score);
    }
    let _ = writeln!(s, "Files: `map.csv` (every grid point with every score, and the reason where it is infeasible or failed), `modal.csv`, `map.json` (the grids, the best point).\n");
    write_atomic(out.join("README.md"), s)?;
    Ok(())
}
