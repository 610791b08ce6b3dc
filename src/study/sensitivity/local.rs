//! Local sensitivities at the base design: normalised derivatives
//! (elasticities) `e = d ln f / d ln p = (p / f) df/dp` by finite
//! differences, with an error estimate from two step sizes, and jump
//! detection where a controller decision flips inside the step.
//!
//! **Step choice.** The step is set in unit coordinates, as a fraction `h`
//! (`step`, default 0.01) of each variable's range: of its log range for a
//! log-scaled variable. The study's bounds say what range of a variable is
//! relevant, so the same fraction means a comparable change for every
//! variable; a relative step in `p` would not (1 % of an arm length is most
//! of the distance to the singularity, 1 % of a resistance is nothing). The
//! five stencil points are `u0 + {-2, -1, 0, 1, 2} h`; where that leaves the
//! box (a base within `2h` of a bound), the stencil turns one-sided:
//! `u0 + {0, 1, 2, 3, 4} h` or its mirror.
//!
//! **Derivative and error.** `D(h)` is the second-order difference with
//! step `h` (central `(f(u0+h) - f(u0-h)) / 2h`, or one-sided
//! `(-3 f0 + 4 f(u0+h) - f(u0+2h)) / 2h`), `D(2h)` the same with step `2h`.
//! Both have an error `c h^2 + ...`, so the error of `D(h)` is estimated as
//! `|D(2h) - D(h)| / 3` (Richardson); an estimate that is large against
//! `D(h)` flags curvature, noise or a kink inside the stencil. The reported
//! derivative is `D(h)`, converted to physical units with `dp/du`
//! (`max - min`, or `p ln(max/min)` for a log-scaled variable), and the
//! elasticity is `p D(h) / (f0 dp/du)`; it is undefined (`None`) where the
//! base score is 0.
//!
//! **Jumps.** The four increments between neighbouring stencil points are
//! about equal for a smooth score. When they spread by more than half the
//! largest one, and the largest exceeds `jump_floor` times the largest `|f|`
//! on the stencil (above the simulator's noise), the interval of the
//! largest increment is bisected `bisections` times, keeping the half with
//! the larger change. A smooth score's change shrinks with the bracket (by
//! `2^-bisections`); a jump's does not. The score is reported as jumping
//! when the change across the final bracket is still more than
//! `2^(-bisections/2)` of the largest increment (and above the floor): a
//! decision of the controller flips there. Then no derivative is reported,
//! but the jump's size, its size relative to the base score, its location
//! with the final bracket, and whether the rest of the stencil is rough too
//! (more jumps inside the step). Otherwise the derivative is reported as
//! for a smooth score, its error estimate showing the curvature.
//!
//! **Failures.** A derivative needs all five stencil points; where one
//! failed (the base design is within `2h` of an infeasible region, or a
//! bisection point failed), the outcome is `failed`, with the number of
//! failed points and the variable's value at the failure nearest the base.
//!
//! Tags: the base is stream 0, sequence 0; variable `i`'s four other
//! stencil points are stream 0, sequence `1 + 4i ..`; the bisection of
//! variable `i` for output `o` is stream `1 + i * outputs + o`.

use super::{bad, evaluate, Job, Response};
use crate::config::ConfigError;
use crate::study::spec::Variable;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// `[sensitivity.local]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LocalSettings {
    /// The smaller step `h`, as a fraction of each variable's range in unit
    /// coordinates; the larger step is `2h`.
    #[serde(default = "default_step")]
    pub step: f64,
    /// Changes below `jump_floor` times the largest `|f|` on the stencil
    /// are noise, never a jump.
    #[serde(default = "default_floor")]
    pub jump_floor: f64,
    /// Bisections that confirm and locate a jump (bracket `h / 2^bisections` wide).
    #[serde(default = "default_bisections")]
    pub bisections: usize,
}

fn default_step() -> f64 {
    0.01
}
fn default_floor() -> f64 {
    1e-4
}
fn default_bisections() -> usize {
    10
}

impl Default for LocalSettings {
    fn default() -> Self {
        LocalSettings {
            step: default_step(),
            jump_floor: default_floor(),
            bisections: default_bisections(),
        }
    }
}

impl LocalSettings {
    pub fn validate(&self) -> Result<(), ConfigError> {
        if !(self.step > 0.0 && self.step <= 0.125) {
            return Err(bad(
                "sensitivity.local.step",
                self.step,
                "must be in (0, 0.125] (a fraction of each variable's range; the stencil spans 4 steps)",
            ));
        }
        if !(self.jump_floor >= 0.0 && self.jump_floor.is_finite()) {
            return Err(bad(
                "sensitivity.local.jump_floor",
                self.jump_floor,
                "must be finite and >= 0",
            ));
        }
        if !(4..=40).contains(&self.bisections) {
            return Err(bad(
                "sensitivity.local.bisections",
                self.bisections,
                "must be in 4..=40",
            ));
        }
        Ok(())
    }
}

/// Which way the stencil points from the base.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Stencil {
    /// `u0 + {-2, -1, 0, 1, 2} h`.
    Central,
    /// `u0 + {0, 1, 2, 3, 4} h` (the base is near the lower bound).
    Forward,
    /// `u0 - {4, 3, 2, 1, 0} h` (the base is near the upper bound).
    Backward,
}

impl Stencil {
    /// The stencil that fits the box at `u0` with step `h`.
    pub fn at(u0: f64, h: f64) -> Stencil {
        let eps = 1e-12;
        if u0 - 2.0 * h >= -eps && u0 + 2.0 * h <= 1.0 + eps {
            Stencil::Central
        } else if u0 + 4.0 * h <= 1.0 + eps {
            Stencil::Forward
        } else {
            Stencil::Backward
        }
    }

    /// Offsets of the five points in steps, ascending.
    pub fn offsets(self) -> [f64; 5] {
        match self {
            Stencil::Central => [-2.0, -1.0, 0.0, 1.0, 2.0],
            Stencil::Forward => [0.0, 1.0, 2.0, 3.0, 4.0],
            Stencil::Backward => [-4.0, -3.0, -2.0, -1.0, 0.0],
        }
    }

    /// Index of the base among the offsets.
    pub fn base(self) -> usize {
        match self {
            Stencil::Central => 2,
            Stencil::Forward => 0,
            Stencil::Backward => 4,
        }
    }

    /// `D(h)` and `D(2h)` from the five values (ascending positions).
    pub fn derivatives(self, f: &[f64; 5], h: f64) -> (f64, f64) {
        match self {
            Stencil::Central => ((f[3] - f[1]) / (2.0 * h), (f[4] - f[0]) / (4.0 * h)),
            Stencil::Forward => (
                (-3.0 * f[0] + 4.0 * f[1] - f[2]) / (2.0 * h),
                (-3.0 * f[0] + 4.0 * f[2] - f[4]) / (4.0 * h),
            ),
            Stencil::Backward => (
                (3.0 * f[4] - 4.0 * f[3] + f[2]) / (2.0 * h),
                (3.0 * f[4] - 4.0 * f[2] + f[0]) / (4.0 * h),
            ),
        }
    }
}

/// What was found for one variable and output.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum Outcome {
    /// A smooth score: its derivative and elasticity.
    Derivative {
        /// `df/du` per unit coordinate (per whole range of the variable).
        df_du: f64,
        df_du_error: f64,
        /// `df/dp` in score units per unit of the variable.
        df_dp: f64,
        df_dp_error: f64,
        /// `d ln f / d ln p`; `None` where the base score is 0.
        elasticity: Option<f64>,
        elasticity_error: Option<f64>,
    },
    /// The score jumps inside the stencil.
    Jump {
        /// `f(above) - f(below)` across the final bracket.
        jump: f64,
        /// `jump / |f0|`; `None` where the base score is 0.
        relative_jump: Option<f64>,
        /// The variable's value at the jump (middle of the bracket).
        at: f64,
        /// The final bracket, physical values.
        bracket: [f64; 2],
        /// The score just below and just above the jump.
        below: f64,
        above: f64,
        /// The other stencil intervals are not smooth either: more jumps
        /// inside the step; this is the largest.
        rough: bool,
    },
    /// Some stencil or bisection points failed.
    Failed {
        failed_points: usize,
        /// The variable's value at the failed point nearest the base.
        nearest: f64,
    },
}

impl Outcome {
    /// The key that ranks variables by local influence, largest first: a
    /// jump above every derivative, then `|elasticity|`, then a derivative
    /// without an elasticity (base score 0), then a failure.
    pub fn rank_key(&self) -> f64 {
        match self {
            Outcome::Jump { .. } => f64::INFINITY,
            Outcome::Derivative {
                elasticity: Some(e),
                ..
            } => e.abs(),
            Outcome::Derivative { .. } => -1.0,
            Outcome::Failed { .. } => f64::NEG_INFINITY,
        }
    }
}

/// The local sensitivity of one output to one variable.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LocalIndex {
    /// The score at the base.
    pub base: Option<f64>,
    pub outcome: Outcome,
}

/// One variable's stencil and the outputs on it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Probe {
    pub stencil: Stencil,
    /// Unit coordinates of the five points, ascending.
    pub unit: [f64; 5],
    /// The variable's physical values there.
    pub values: [f64; 5],
    /// Outputs, `[point][output]`.
    pub outputs: Vec<Vec<Option<f64>>>,
}

/// Every variable's stencil and indices.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LocalResult {
    /// The step `h` in unit coordinates.
    pub step: f64,
    pub probes: Vec<Probe>,
    /// `[variable][output]`.
    pub indices: Vec<Vec<LocalIndex>>,
}

/// The smooth outcome from the five stencil values, and, if the stencil
/// looks uneven, the interval to bisect and whether the rest is uneven too.
fn first_look(
    var: &Variable,
    p: &Probe,
    f: &[f64; 5],
    h: f64,
    floor: f64,
) -> (Outcome, Option<(usize, bool)>) {
    let base = p.stencil.base();
    let (d1, d2) = p.stencil.derivatives(f, h);
    let err = (d2 - d1).abs() / 3.0;
    let x0 = p.values[base];
    let dpdu = if var.log {
        x0 * (var.max / var.min).ln()
    } else {
        var.max - var.min
    };
    let f0 = f[base];
    let (e, ee) = if f0 != 0.0 {
        (
            Some(x0 * d1 / (f0 * dpdu)),
            Some((x0 * err / (f0 * dpdu)).abs()),
        )
    } else {
        (None, None)
    };
    let smooth = Outcome::Derivative {
        df_du: d1,
        df_du_error: err,
        df_dp: d1 / dpdu,
        df_dp_error: err / dpdu.abs(),
        elasticity: e,
        elasticity_error: ee,
    };
    let inc: Vec<f64> = (0..4).map(|k| f[k + 1] - f[k]).collect();
    if !uneven(&inc, floor) {
        return (smooth, None);
    }
    let k = (0..4)
        .max_by(|&a, &b| inc[a].abs().total_cmp(&inc[b].abs()))
        .unwrap_or(0);
    let rest: Vec<f64> = (0..4).filter(|&j| j != k).map(|j| inc[j]).collect();
    (smooth, Some((k, uneven(&rest, floor))))
}

/// Whether increments spread more than a smooth score's would: by more
/// than half the largest, which is above the noise floor.
fn uneven(inc: &[f64], floor: f64) -> bool {
    let big = inc.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let lo = inc.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = inc.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    big > floor && hi - lo > 0.5 * big
}

/// One suspected jump: variable, output, the interval's ends (unit
/// coordinate, value), the base score, the noise floor, the smooth
/// outcome and whether the rest of the stencil is uneven.
struct Suspect {
    i: usize,
    o: usize,
    a: (f64, f64),
    b: (f64, f64),
    f0: f64,
    floor: f64,
    smooth: Outcome,
    rough: bool,
}

/// Bisect a suspected jump; the jump if the change across the final
/// bracket stays large, the smooth outcome if it shrinks away.
fn locate(
    r: &dyn Response,
    var: &Variable,
    base_unit: &[f64],
    sus: Suspect,
    s: &LocalSettings,
) -> Outcome {
    let Suspect {
        i,
        o,
        a: (mut a, mut fa),
        b: (mut b, mut fb),
        f0,
        floor,
        smooth,
        rough,
    } = sus;
    let stream = 1 + i * r.outputs() + o;
    let first = (fb - fa).abs();
    for seq in 0..s.bisections {
        let m = 0.5 * (a + b);
        let mut unit = base_unit.to_vec();
        unit[i] = m;
        match r
            .evaluate(stream, seq, &unit)
            .get(o)
            .copied()
            .flatten()
            .filter(|v| v.is_finite())
        {
            None => {
                return Outcome::Failed {
                    failed_points: 1,
                    nearest: var.value(m),
                }
            }
            Some(fm) => {
                if (fm - fa).abs() >= (fb - fm).abs() {
                    b = m;
                    fb = fm;
                } else {
                    a = m;
                    fa = fm;
                }
            }
        }
    }
    let jump = fb - fa;
    if jump.abs() > first * 2f64.powf(-(s.bisections as f64) / 2.0) && jump.abs() > floor {
        Outcome::Jump {
            jump,
            relative_jump: (f0 != 0.0).then(|| jump / f0.abs()),
            at: var.value(0.5 * (a + b)),
            bracket: [var.value(a), var.value(b)],
            below: fa,
            above: fb,
            rough,
        }
    } else {
        smooth
    }
}

/// Local sensitivities of every output to every variable at `base` (unit
/// coordinates).
pub fn run(r: &dyn Response, vars: &[Variable], base: &[f64], s: &LocalSettings) -> LocalResult {
    let h = s.step;
    let n = r.outputs();
    let mut jobs = vec![Job {
        stream: 0,
        seq: 0,
        unit: base.to_vec(),
    }];
    let stencils: Vec<Stencil> = base.iter().map(|&u| Stencil::at(u, h)).collect();
    let units: Vec<[f64; 5]> = stencils
        .iter()
        .zip(base)
        .map(|(st, &u0)| std::array::from_fn(|k| (u0 + st.offsets()[k] * h).clamp(0.0, 1.0)))
        .collect();
    for (i, (st, u)) in stencils.iter().zip(&units).enumerate() {
        let others = (0..5).filter(|&k| k != st.base());
        for (q, k) in others.enumerate() {
            let mut unit = base.to_vec();
            unit[i] = u[k];
            jobs.push(Job {
                stream: 0,
                seq: 1 + 4 * i + q,
                unit,
            });
        }
    }
    let out = evaluate(r, &jobs);
    let probes: Vec<Probe> = stencils
        .iter()
        .zip(&units)
        .enumerate()
        .map(|(i, (st, u))| {
            let mut others = out[1 + 4 * i..5 + 4 * i].iter().cloned();
            Probe {
                stencil: *st,
                unit: *u,
                values: std::array::from_fn(|k| vars[i].value(u[k])),
                outputs: (0..5)
                    .map(|k| {
                        if k == st.base() {
                            out[0].clone()
                        } else {
                            others.next().unwrap_or_else(|| vec![None; n])
                        }
                    })
                    .collect(),
            }
        })
        .collect();
    // outcomes from the stencils; suspected jumps are bisected, in parallel
    let mut outcomes: Vec<Vec<Option<Outcome>>> = vec![vec![None; n]; vars.len()];
    let mut suspects = Vec::new();
    for (i, p) in probes.iter().enumerate() {
        for o in 0..n {
            let ys: Vec<Option<f64>> = p.outputs.iter().map(|v| v[o]).collect();
            let failed: Vec<usize> = (0..5).filter(|&k| ys[k].is_none()).collect();
            if let Some(&k) = failed.iter().min_by_key(|&&k| k.abs_diff(p.stencil.base())) {
                outcomes[i][o] = Some(Outcome::Failed {
                    failed_points: failed.len(),
                    nearest: p.values[k],
                });
                continue;
            }
            let f: [f64; 5] = std::array::from_fn(|k| ys[k].unwrap_or(0.0));
            let floor = s.jump_floor * f.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            match first_look(&vars[i], p, &f, h, floor) {
                (smooth, None) => outcomes[i][o] = Some(smooth),
                (smooth, Some((k, rough))) => suspects.push(Suspect {
                    i,
                    o,
                    a: (p.unit[k], f[k]),
                    b: (p.unit[k + 1], f[k + 1]),
                    f0: f[p.stencil.base()],
                    floor,
                    smooth,
                    rough,
                }),
            }
        }
    }
    r.announce(suspects.len() * s.bisections);
    let located: Vec<(usize, usize, Outcome)> = suspects
        .into_par_iter()
        .map(|sus| (sus.i, sus.o, locate(r, &vars[sus.i], base, sus, s)))
        .collect();
    for (i, o, x) in located {
        outcomes[i][o] = Some(x);
    }
    let indices = outcomes
        .into_iter()
        .map(|v| {
            v.into_iter()
                .enumerate()
                .map(|(o, x)| LocalIndex {
                    base: out[0][o],
                    outcome: x.expect("every outcome is set"),
                })
                .collect()
        })
        .collect();
    LocalResult {
        step: h,
        probes,
        indices,
    }
}
