//! Sobol indices from a Saltelli sample: first-order indices `S1` by the
//! estimator of Saltelli et al. (2010), total indices `ST` by Jansen's
//! (1999), with percentile bootstrap confidence intervals.
//!
//! **Sample.** Two independent matrices `A` and `B` of `samples` rows of
//! uniform random unit coordinates (seeded from the study's seed), and for
//! each variable `i` the matrix `AB_i`: `A` with column `i` from `B`. That
//! is `samples (d + 2)` evaluations; `A` is stream 0, `B` stream 1 and
//! `AB_i` stream `2 + i`, each numbered by row. Plain Monte Carlo rather
//! than a low-discrepancy sequence, so that resampling the rows gives valid
//! bootstrap intervals.
//!
//! **Estimators.** With the outputs centred on their mean over `A` and `B`
//! (which removes the mean's noise from the products), `V` the sample
//! variance of `f(A)` and `f(B)` pooled,
//! `S1_i = mean_j[f(B_j) (f(AB_i,j) - f(A_j))] / V` and
//! `ST_i = mean_j[(f(A_j) - f(AB_i,j))^2] / (2 V)`.
//! `S1_i` is the share of the score's variance explained by variable `i`
//! alone, `ST_i` the share it takes part in (with its interactions);
//! `1 - sum S1` is the interactions' share. Both estimates can stray
//! slightly outside [0, 1] by sampling error. The intervals are the
//! percentile intervals of `bootstrap` resamples of the rows.
//!
//! **Failures.** The estimators use only the complete rows: the rows `j`
//! where `f(A_j)`, `f(B_j)` and every `f(AB_i,j)` exist. The number of rows
//! dropped is reported; with drops the indices describe the score on the
//! feasible part of the box. A score that is constant over the rows used
//! has no indices (`None`, with its reason), never a NaN.

use super::{check_bootstrap, evaluate, percentile_interval, Job, Response};
use crate::config::ConfigError;
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use serde::{Deserialize, Serialize};

/// `[sensitivity.sobol]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SobolSettings {
    /// Rows `N` of `A` and `B`; the sample has `N (d + 2)` points.
    #[serde(default = "default_samples")]
    pub samples: usize,
    /// Bootstrap resamples for the confidence intervals.
    #[serde(default = "super::morris::default_bootstrap")]
    pub bootstrap: usize,
    #[serde(default = "super::morris::default_confidence")]
    pub confidence: f64,
}

fn default_samples() -> usize {
    256
}

impl Default for SobolSettings {
    fn default() -> Self {
        SobolSettings {
            samples: default_samples(),
            bootstrap: super::morris::default_bootstrap(),
            confidence: super::morris::default_confidence(),
        }
    }
}

impl SobolSettings {
    pub fn validate(&self) -> Result<(), ConfigError> {
        if self.samples < 8 {
            return Err(super::bad(
                "sensitivity.sobol.samples",
                self.samples,
                "must be at least 8 rows",
            ));
        }
        crate::config::check_cap("sensitivity.sobol.samples", self.samples)?;
        check_bootstrap("sobol", self.bootstrap, self.confidence)
    }
}

/// The matrices `A` and `B` of a Saltelli sample.
#[derive(Debug, Clone, PartialEq)]
pub struct Saltelli {
    pub a: Vec<Vec<f64>>,
    pub b: Vec<Vec<f64>>,
}

impl Saltelli {
    /// `n` rows in `d` variables, from `seed`.
    pub fn new(d: usize, n: usize, seed: u64) -> Saltelli {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed ^ 0x736f_626f_6c00_0001);
        let mut a = Vec::with_capacity(n);
        let mut b = Vec::with_capacity(n);
        for _ in 0..n {
            // one row of A and one of B from 2d consecutive draws
            let row: Vec<f64> = (0..2 * d).map(|_| rng.random::<f64>()).collect();
            a.push(row[..d].to_vec());
            b.push(row[d..].to_vec());
        }
        Saltelli { a, b }
    }

    /// Every point, tagged: `A` (stream 0), `B` (stream 1), `AB_i` (stream 2 + i).
    pub fn jobs(&self) -> Vec<Job> {
        let d = self.a.first().map_or(0, Vec::len);
        let mut jobs = Vec::with_capacity(self.a.len() * (d + 2));
        for (stream, m) in [&self.a, &self.b].into_iter().enumerate() {
            for (seq, row) in m.iter().enumerate() {
                jobs.push(Job {
                    stream,
                    seq,
                    unit: row.clone(),
                });
            }
        }
        for i in 0..d {
            for (seq, (ra, rb)) in self.a.iter().zip(&self.b).enumerate() {
                let mut unit = ra.clone();
                unit[i] = rb[i];
                jobs.push(Job {
                    stream: 2 + i,
                    seq,
                    unit,
                });
            }
        }
        jobs
    }
}

/// First-order and total index of one variable for one output.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SobolIndex {
    pub s1: f64,
    pub s1_ci: [f64; 2],
    pub st: f64,
    pub st_ci: [f64; 2],
}

/// The indices of one output.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SobolOutput {
    /// Complete rows used, and rows dropped for a failed evaluation.
    pub rows_used: usize,
    pub rows_dropped: usize,
    /// Mean and variance of the output over `A` and `B` (complete rows).
    pub mean: Option<f64>,
    pub variance: Option<f64>,
    /// One per variable; `None` when the indices are undefined (see `note`).
    pub indices: Option<Vec<SobolIndex>>,
    /// Why there are no indices.
    pub note: Option<String>,
}

/// The indices of every output.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SobolResult {
    pub samples: usize,
    pub evaluations: usize,
    /// By output.
    pub outputs: Vec<SobolOutput>,
}

/// The mean and the sample variance of `f(A)` and `f(B)` pooled over `rows`.
fn moments(fa: &[f64], fb: &[f64], rows: &[usize]) -> (f64, f64) {
    let m = rows.len() as f64;
    let mean = rows.iter().map(|&j| fa[j] + fb[j]).sum::<f64>() / (2.0 * m);
    let ss = rows
        .iter()
        .map(|&j| (fa[j] - mean).powi(2) + (fb[j] - mean).powi(2))
        .sum::<f64>();
    (mean, ss / (2.0 * m - 1.0))
}

/// `(S1_i, ST_i)` for every variable from the complete rows `rows` of the
/// output columns; `None` for a constant output.
fn estimate(fa: &[f64], fb: &[f64], fab: &[Vec<f64>], rows: &[usize]) -> Option<Vec<(f64, f64)>> {
    let m = rows.len() as f64;
    let (mean, v) = moments(fa, fb, rows);
    let scale = rows
        .iter()
        .map(|&j| fa[j].abs().max(fb[j].abs()))
        .fold(0.0_f64, f64::max);
    // a variance at rounding level of the values is a constant score
    if !(v > 1e-24 * scale * scale && v > 0.0) {
        return None;
    }
    Some(
        fab.iter()
            .map(|col| {
                let (mut s1, mut st) = (0.0, 0.0);
                for &j in rows {
                    let (a, b, ab) = (fa[j] - mean, fb[j] - mean, col[j] - mean);
                    s1 += b * (ab - a);
                    st += (a - ab) * (a - ab);
                }
                (s1 / m / v, st / (2.0 * m) / v)
            })
            .collect(),
    )
}

/// The indices of one output from its values on `A`, `B` and each `AB_i`.
pub fn analyse(
    fa: &[Option<f64>],
    fb: &[Option<f64>],
    fab: &[Vec<Option<f64>>],
    s: &SobolSettings,
    rng: &mut Xoshiro256PlusPlus,
) -> SobolOutput {
    let n = fa.len();
    let rows: Vec<usize> = (0..n)
        .filter(|&j| fa[j].is_some() && fb[j].is_some() && fab.iter().all(|c| c[j].is_some()))
        .collect();
    let get = |c: &[Option<f64>]| -> Vec<f64> { c.iter().map(|v| v.unwrap_or(0.0)).collect() };
    let (a, b) = (get(fa), get(fb));
    let ab: Vec<Vec<f64>> = fab.iter().map(|c| get(c)).collect();
    let mut out = SobolOutput {
        rows_used: rows.len(),
        rows_dropped: n - rows.len(),
        mean: None,
        variance: None,
        indices: None,
        note: None,
    };
    if rows.len() < 4 {
        out.note = Some(format!("only {} complete rows of {n}", rows.len()));
        return out;
    }
    let (mean, variance) = moments(&a, &b, &rows);
    out.mean = Some(mean);
    out.variance = Some(variance);
    let Some(point) = estimate(&a, &b, &ab, &rows) else {
        out.note = Some("the score is constant over the sample".into());
        return out;
    };
    let d = ab.len();
    let mut boot: Vec<(Vec<f64>, Vec<f64>)> = vec![
        (
            Vec::with_capacity(s.bootstrap),
            Vec::with_capacity(s.bootstrap)
        );
        d
    ];
    let mut pick = vec![0usize; rows.len()];
    for _ in 0..s.bootstrap {
        for p in pick.iter_mut() {
            *p = rows[rng.random_range(0..rows.len())];
        }
        if let Some(e) = estimate(&a, &b, &ab, &pick) {
            for (i, (s1, st)) in e.into_iter().enumerate() {
                boot[i].0.push(s1);
                boot[i].1.push(st);
            }
        }
    }
    let ci =
        |v: &[f64], x: f64| percentile_interval(v, s.confidence).map_or([x, x], |(a, b)| [a, b]);
    out.indices = Some(
        point
            .iter()
            .zip(&boot)
            .map(|(&(s1, st), (b1, bt))| SobolIndex {
                s1,
                s1_ci: ci(b1, s1),
                st,
                st_ci: ci(bt, st),
            })
            .collect(),
    );
    out
}

/// Sobol indices of every output to each of `d` variables.
pub fn run(r: &dyn Response, d: usize, s: &SobolSettings, seed: u64) -> SobolResult {
    let design = Saltelli::new(d, s.samples, seed);
    let jobs = design.jobs();
    let out = evaluate(r, &jobs);
    let n = s.samples;
    let col = |block: usize, o: usize| -> Vec<Option<f64>> {
        out[block * n..(block + 1) * n]
            .iter()
            .map(|v| v[o])
            .collect()
    };
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed ^ 0x736f_626f_6c00_0002);
    let outputs = (0..r.outputs())
        .map(|o| {
            let fab: Vec<Vec<Option<f64>>> = (0..d).map(|i| col(2 + i, o)).collect();
            analyse(&col(0, o), &col(1, o), &fab, s, &mut rng)
        })
        .collect();
    SobolResult {
        samples: n,
        evaluations: jobs.len(),
        outputs,
    }
}
