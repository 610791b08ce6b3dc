//! Design maps: a study's objective and constraint scores on a grid of two
//! of its numeric variables, the others at the base (or at a given design),
//! from the simulation; and beside it, on a finer grid, the decay rate
//! `zeta omega` of the first coupled mode from the linear modal analysis
//! (one eigen-analysis per point), which explains the simulated map.
//!
//! Grid point `(i, j)` is request `j * n + i` of stream 0, so the records,
//! the journal and the outputs do not depend on the thread count; a resume
//! answers every finished point from the journal.

use super::evaluate::{Evaluation, Evaluator};
use super::space::{Level, Point};
use super::spec::Variable;
use crate::sim::modal_analysis;
use rayon::prelude::*;
use serde::Serialize;

/// One axis of a map.
#[derive(Debug, Clone, Serialize)]
pub struct Axis {
    pub key: String,
    /// Grid values, physical units.
    pub values: Vec<f64>,
    pub log: bool,
}

/// A simulated map.
#[derive(Debug, Clone)]
pub struct SimMap {
    pub x: Axis,
    pub y: Axis,
    /// `cells[j][i]` at `(x[i], y[j])`.
    pub cells: Vec<Vec<Evaluation>>,
}

/// The modal map: `zeta omega` (1/s) of the first oscillatory damped mode.
#[derive(Debug, Clone, Serialize)]
pub struct ModalMap {
    pub x: Axis,
    pub y: Axis,
    /// `rate[j][i]`, null where the analysis fails.
    pub rate: Vec<Vec<Option<f64>>>,
}

/// The index of a study variable that a map can sweep.
pub fn axis_variable(vars: &[Variable], key: &str) -> Result<usize, String> {
    let i = vars.iter().position(|v| v.key == key).ok_or_else(|| {
        let names: Vec<&str> = vars
            .iter()
            .filter(|v| v.has_range())
            .map(|v| v.key.as_str())
            .collect();
        format!(
            "--x/--y {key}: not a variable of this study; its numeric variables are {}",
            names.join(", ")
        )
    })?;
    if !vars[i].has_range() || vars[i].integer {
        return Err(format!(
            "--x/--y {key}: a map sweeps a real-valued variable with min and max"
        ));
    }
    Ok(i)
}

fn axis(v: &Variable, n: usize) -> Axis {
    Axis {
        key: v.key.clone(),
        values: (0..n).map(|k| v.value(k as f64 / (n - 1) as f64)).collect(),
        log: v.log,
    }
}

/// The design at grid point (i, j): the two swept variables, the others inactive.
fn point(nv: usize, ix: usize, iy: usize, x: f64, y: f64) -> Point {
    let mut p = Point {
        values: vec![0.0; nv],
        levels: vec![Level::Inactive; nv],
    };
    p.values[ix] = x;
    p.values[iy] = y;
    p.levels[ix] = Level::Number;
    p.levels[iy] = Level::Number;
    p
}

/// Simulate the map on an `n x n` grid; `extra` sets the other variables
/// (a design from best.json), applied under the swept ones.
pub fn simulate_map(
    ev: &Evaluator<'_>,
    ix: usize,
    iy: usize,
    n: usize,
    extra: &[String],
) -> SimMap {
    let vars = &ev.space.variables;
    let (x, y) = (axis(&vars[ix], n), axis(&vars[iy], n));
    let flat: Vec<Evaluation> = (0..n * n)
        .into_par_iter()
        .map(|k| {
            let (i, j) = (k % n, k / n);
            let p = point(vars.len(), ix, iy, x.values[i], y.values[j]);
            ev.evaluate_with(0, k, &p, extra)
        })
        .collect();
    let cells = flat.chunks(n).map(|c| c.to_vec()).collect();
    SimMap { x, y, cells }
}

/// The modal map on an `m x m` grid of the same variables.
pub fn modal_map(ev: &Evaluator<'_>, ix: usize, iy: usize, m: usize, extra: &[String]) -> ModalMap {
    let vars = &ev.space.variables;
    let (x, y) = (axis(&vars[ix], m), axis(&vars[iy], m));
    let flat: Vec<Option<f64>> = (0..m * m)
        .into_par_iter()
        .map(|k| {
            let (i, j) = (k % m, k / m);
            let p = point(vars.len(), ix, iy, x.values[i], y.values[j]);
            let model = ev.model_with(&p, extra).ok()?;
            first_mode_rate(&model)
        })
        .collect();
    let rate = flat.chunks(m).map(|c| c.to_vec()).collect();
    ModalMap { x, y, rate }
}

/// `zeta omega` of the lowest oscillatory mode of the damped linear model, 1/s.
pub fn first_mode_rate(model: &crate::Model) -> Option<f64> {
    let r = modal_analysis(model).ok()?;
    let d = r.damped.first()?;
    Some(d.damping_ratio * 2.0 * std::f64::consts::PI * d.freq_hz)
}
