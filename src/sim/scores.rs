//! Scores of a run (MODEL.md section 7): decay rates fitted over the window
//! above the numerical noise floor, and the settling time.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus,
};

/// The fitted scores of one run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scores {
    /// -0.5 * slope of the least-squares line through ln E_b, 1/s.
    pub decay_rate_energy: Option<f64>,
    /// -slope of the least-absolute-deviations line through ln |w_a| at its peaks, 1/s.
    pub decay_rate_envelope: Option<f64>,
    /// Last downward crossing of 1 % of E_b(0), s (None when E_b(0) = 0).
    pub settling_time: Option<f64>,
    /// End of the fitting window t_w, s.
    pub window_end: f64,
    /// Number of |w_a| peaks in the window.
    pub envelope_peaks: usize,
}

/// Score a run from its output grid: times, attachment displacement, beam energy.
pub fn score(t: &[f64], w: &[f64], energy: &[f64]) -> Scores {
    let n = t.len();
    let end = t.last().copied().unwrap_or(0.0);
    if n == 0 || !(energy[0] > 0.0) {
        return Scores {
            decay_rate_energy: None,
            decay_rate_envelope: None,
            settling_time: None,
            window_end: end,
            envelope_peaks: 0,
        };
    }
    let e0 = energy[0];
    let floor = 1.0e-6 * e0;
    let last = (0..n).rev().find(|&k| energy[k] >= floor).unwrap_or(0);
    let window_end = t[last];
    // energy decay rate: least squares through (t, ln E) over the window
    let (mut xs, mut ys) = (Vec::with_capacity(last + 1), Vec::with_capacity(last + 1));
    for k in 0..=last {
        if energy[k] > 0.0 {
            xs.push(t[k]);
            ys.push(energy[k].ln());
        }
    }
    let decay_rate_energy = least_squares_slope(&xs, &ys).map(|s| -0.5 * s);
    // envelope: the peaks of |w| in the window, t = 0 first
    let (mut pt, mut py) = (vec![t[0]], vec![w[0].abs().ln()]);
    for k in 1..n.saturating_sub(1) {
        if t[k] > window_end {
            break;
        }
        let a = w[k].abs();
        if a > w[k - 1].abs() && a >= w[k + 1].abs() && a > 0.0 {
            pt.push(t[k]);
            py.push(a.ln());
        }
    }
    let envelope_peaks = pt.len();
    let decay_rate_envelope = lad_slope(&pt, &py).map(|s| -s);
    Scores {
        decay_rate_energy,
        decay_rate_envelope,
        settling_time: Some(settling_time(t, energy, 0.01 * e0)),
        window_end,
        envelope_peaks,
    }
}

/// Half the peak-to-peak of `w` over the last `window` seconds of the
/// output grid (the whole run if it is shorter), m.
pub fn steady_amplitude(t: &[f64], w: &[f64], window: f64) -> f64 {
    let Some(&end) = t.last() else {
        return 0.0;
    };
    let from = end - window;
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for (tk, wk) in t.iter().zip(w).rev() {
        if *tk < from - 1e-9 * window.abs() {
            break;
        }
        lo = lo.min(*wk);
        hi = hi.max(*wk);
    }
    if hi >= lo {
        0.5 * (hi - lo)
    } else {
        0.0
    }
}

/// The last time `energy` crosses `level` downwards, interpolated in ln E;
/// the end time if the final value is still at or above it.
pub fn settling_time(t: &[f64], energy: &[f64], level: f64) -> f64 {
    let n = t.len();
    if n == 0 {
        return 0.0;
    }
    if energy[n - 1] >= level {
        return t[n - 1];
    }
    for k in (1..n).rev() {
        if energy[k - 1] >= level && energy[k] < level {
            let (a, b) = (energy[k - 1].ln(), energy[k].max(f64::MIN_POSITIVE).ln());
            let frac = if a > b {
                (a - level.ln()) / (a - b)
            } else {
                0.0
            };
            return t[k - 1] + frac * (t[k] - t[k - 1]);
        }
    }
    t[0]
}

/// Slope of the ordinary least-squares line, if at least two distinct x.
pub fn least_squares_slope(x: &[f64], y: &[f64]) -> Option<f64> {
    let n = x.len();
    if n < 2 {
        return None;
    }
    let mx = x.iter().sum::<f64>() / n as f64;
    let my = y.iter().sum::<f64>() / n as f64;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for i in 0..n {
        sxy += (x[i] - mx) * (y[i] - my);
        sxx += (x[i] - mx) * (x[i] - mx);
    }
    (sxx > 0.0).then(|| sxy / sxx)
}

/// Slope of the least-absolute-deviations line, solved as a linear program
/// with clarabel and then snapped to the line through the two data points
/// that an optimal LAD line interpolates (an optimal vertex), so that the
/// answer does not depend on the interior-point tolerance.
pub fn lad_slope(x: &[f64], y: &[f64]) -> Option<f64> {
    let m = x.len();
    if m < 2 {
        return None;
    }
    let mx = x.iter().sum::<f64>() / m as f64;
    let my = y.iter().sum::<f64>() / m as f64;
    let xs: Vec<f64> = x.iter().map(|v| v - mx).collect();
    let ys: Vec<f64> = y.iter().map(|v| v - my).collect();
    let objective = |a: f64, b: f64| -> f64 { (0..m).map(|j| (ys[j] - a - b * xs[j]).abs()).sum() };
    let mut best: Option<(f64, f64, f64)> = None;
    if m > 2 {
        if let Some((a, b)) = lad_lp(&xs, &ys) {
            best = Some((objective(a, b), a, b));
        }
    }
    // candidate vertices: lines through pairs among the points closest to the LP line
    let mut order: Vec<usize> = (0..m).collect();
    if let Some((_, a, b)) = best {
        order.sort_by(|&i, &j| {
            let ri = (ys[i] - a - b * xs[i]).abs();
            let rj = (ys[j] - a - b * xs[j]).abs();
            ri.total_cmp(&rj).then(i.cmp(&j))
        });
    }
    let near = &order[..m.min(6)];
    let mut vertex: Option<(f64, f64)> = None;
    for (ii, &i) in near.iter().enumerate() {
        for &j in &near[ii + 1..] {
            if xs[i] == xs[j] {
                continue;
            }
            let b = (ys[j] - ys[i]) / (xs[j] - xs[i]);
            let obj = objective(ys[i] - b * xs[i], b);
            if vertex.is_none_or(|(o, _)| obj < o) {
                vertex = Some((obj, b));
            }
        }
    }
    let slope = match (best, vertex) {
        (Some((lp_obj, _, lp_b)), Some((v_obj, v_b))) => {
            if v_obj <= lp_obj * (1.0 + 1e-9) + 1e-12 {
                v_b
            } else {
                lp_b
            }
        }
        (Some((_, _, b)), None) => b,
        (None, Some((_, b))) => b,
        (None, None) => return None,
    };
    slope.is_finite().then_some(slope)
}

/// min sum s_j  s.t.  |y_j - a - b x_j| <= s_j, as an LP for clarabel.
fn lad_lp(x: &[f64], y: &[f64]) -> Option<(f64, f64)> {
    let m = x.len();
    let nv = m + 2;
    let p = CscMatrix::<f64>::zeros((nv, nv));
    let mut q = vec![0.0; nv];
    q[2..].iter_mut().for_each(|v| *v = 1.0);
    // rows 0..m:   a + b x_j - s_j <= y_j
    // rows m..2m: -a - b x_j - s_j <= -y_j
    let mut colptr = Vec::with_capacity(nv + 1);
    let mut rowval = Vec::with_capacity(6 * m);
    let mut nzval = Vec::with_capacity(6 * m);
    colptr.push(0);
    for j in 0..m {
        rowval.push(j);
        nzval.push(1.0);
    }
    for j in 0..m {
        rowval.push(m + j);
        nzval.push(-1.0);
    }
    colptr.push(rowval.len());
    for j in 0..m {
        rowval.push(j);
        nzval.push(x[j]);
    }
    for j in 0..m {
        rowval.push(m + j);
        nzval.push(-x[j]);
    }
    colptr.push(rowval.len());
    for j in 0..m {
        rowval.push(j);
        nzval.push(-1.0);
        rowval.push(m + j);
        nzval.push(-1.0);
        colptr.push(rowval.len());
    }
    let a = CscMatrix::new(2 * m, nv, colptr, rowval, nzval);
    let mut b = Vec::with_capacity(2 * m);
    b.extend_from_slice(y);
    b.extend(y.iter().map(|v| -v));
    let cones = [NonnegativeConeT(2 * m)];
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .max_iter(200)
        .build()
        .ok()?;
    let mut solver = DefaultSolver::new(&p, &q, &a, &b, &cones, settings).ok()?;
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => {
            Some((solver.solution.x[0], solver.solution.x[1]))
        }
        _ => None,
    }
}
