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

/// Why a map cannot be drawn over the axes or the grid it is asked for.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum AxisError {
    /// A grid with too few or too many points per axis.
    #[error("--points = {0}: give 2 to 201 points per axis")]
    Points(usize),
    /// A key that is no variable of the study.
    #[error("--x/--y {key}: not a variable of this study; its numeric variables are {}", numeric.join(", "))]
    NotAVariable { key: String, numeric: Vec<String> },
    /// A variable without a real range (a choice, or an integer).
    #[error("--x/--y {key}: a map sweeps a real-valued variable with min and max")]
    NotReal { key: String },
    /// The same variable on both axes.
    #[error("--x and --y are both {key}: give two different variables")]
    Same { key: String },
}

/// The points per axis of a simulated map: 2 to 201.
pub fn check_points(n: usize) -> Result<(), AxisError> {
    if (2..=201).contains(&n) {
        Ok(())
    } else {
        Err(AxisError::Points(n))
    }
}

/// The index of a study variable that a map can sweep.
pub fn axis_variable(vars: &[Variable], key: &str) -> Result<usize, AxisError> {
    let i = vars
        .iter()
        .position(|v| v.key == key)
        .ok_or_else(|| AxisError::NotAVariable {
            key: key.to_string(),
            numeric: vars
                .iter()
                .filter(|v| v.has_range())
                .map(|v| v.key.clone())
                .collect(),
        })?;
    if !vars[i].has_range() || vars[i].integer {
        return Err(AxisError::NotReal {
            key: key.to_string(),
        });
    }
    Ok(i)
}

/// The indices of the two study variables on a map's axes `x` and `y`.
pub fn axes(vars: &[Variable], x: &str, y: &str) -> Result<(usize, usize), AxisError> {
    let ix = axis_variable(vars, x)?;
    let iy = axis_variable(vars, y)?;
    if ix == iy {
        return Err(AxisError::Same { key: x.to_string() });
    }
    Ok((ix, iy))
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

#[cfg(test)]
mod tests {
    use super::*;

    fn vars() -> Vec<Variable> {
        let mut node = Variable::numeric("mechanism.attach_node", 2.0, 8.0, false);
        node.integer = true;
        let mut elbow = Variable::numeric("mechanism.elbow", f64::NAN, f64::NAN, false);
        elbow.choices = Some(vec!["left".into(), "right".into()]);
        vec![
            Variable::numeric("generator.resistance", 1.0, 100.0, true),
            elbow,
            Variable::numeric("mechanism.l2", 0.2, 0.22, false),
            node,
        ]
    }

    #[test]
    fn a_map_sweeps_two_different_real_variables_and_names_the_others() {
        let v = vars();
        assert_eq!(axes(&v, "mechanism.l2", "generator.resistance"), Ok((2, 0)));
        let e = axes(&v, "beam.length", "mechanism.l2").unwrap_err();
        assert_eq!(
            e.to_string(),
            "--x/--y beam.length: not a variable of this study; its numeric variables are generator.resistance, mechanism.l2, mechanism.attach_node"
        );
        for key in ["mechanism.elbow", "mechanism.attach_node"] {
            assert_eq!(
                axes(&v, "mechanism.l2", key),
                Err(AxisError::NotReal { key: key.into() })
            );
        }
        assert_eq!(
            axes(&v, "mechanism.l2", "mechanism.l2")
                .unwrap_err()
                .to_string(),
            "--x and --y are both mechanism.l2: give two different variables"
        );
    }

    #[test]
    fn a_map_has_2_to_201_points_per_axis() {
        assert_eq!(check_points(2), Ok(()));
        assert_eq!(check_points(201), Ok(()));
        assert_eq!(check_points(1), Err(AxisError::Points(1)));
        assert_eq!(
            check_points(202).unwrap_err().to_string(),
            "--points = 202: give 2 to 201 points per axis"
        );
    }
}
