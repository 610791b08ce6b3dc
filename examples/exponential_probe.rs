//! Exponential integrators measured against the accuracy contract: Cox and
//! Matthews' ETDRK4 and Lawson's integrating-factor RK4 at a fixed step,
//! with the bare beam's modes and the circuit's pole propagated exactly and
//! the transmission's coupling (and the audit's quadratures) explicit.
//!
//! `cargo run --release --example exponential_probe -- CASE [--step=MS] [KEY=VALUE ...]`
//!
//! For steps of 0.5, 1, 2 and 5 ms (or the one `--step` names) it prints
//! the steps, the right-hand-side evaluations, the energy audit at the
//! steps' ends (a fraction of E(0); MODEL.md's bound is 1e-6) and the
//! largest `|w_a - w_a,ref|` at the steps' ends on the output grid (a
//! fraction of `max |w_a,ref|`; the bound is 1e-4), against a RODAS
//! reference at 1e-10, beside RODAS at the default tolerance. It measures a
//! route, it is not a solver of the workbench: no events, no dense output,
//! no controller decisions, so it is meant for the uncontrolled cases.

#[macro_use]
mod common;

use vamp::sim::integrator::StiffSystem;
use vamp::sim::run::assemble;
use vamp::sim::system::Coupled;
use vamp::sim::{simulate_with, RunOptions};

/// The fixed steps tried, s.
const STEPS: [f64; 4] = [0.5e-3, 1.0e-3, 2.0e-3, 5.0e-3];

/// The exact propagator of the linear part over one step: per mode the
/// 2x2 matrix on `(eta, eta')`, and the circuit pole's factor.
struct Propagator {
    modes: Vec<[f64; 4]>,
    circuit: f64,
}

impl Propagator {
    fn new(omega2: &[f64], damp: &[f64], pole: f64, h: f64) -> Propagator {
        let modes = omega2
            .iter()
            .zip(damp)
            .map(|(&w2, &d)| expm2([0.0, 1.0, -w2, -d], h))
            .collect();
        Propagator {
            modes,
            circuit: (pole * h).exp(),
        }
    }

    /// `x <- E x` (the quadratures have no linear part).
    fn apply(&self, n: usize, current: Option<usize>, x: &mut [f64]) {
        for (k, m) in self.modes.iter().enumerate() {
            let (e, v) = (x[k], x[n + k]);
            x[k] = m[0] * e + m[1] * v;
            x[n + k] = m[2] * e + m[3] * v;
        }
        if let Some(i) = current {
            x[i] *= self.circuit;
        }
    }
}

/// `exp(a h)` of a 2x2 matrix (row major), by scaling and squaring.
fn expm2(a: [f64; 4], h: f64) -> [f64; 4] {
    let norm = (a[0].abs() + a[1].abs()).max(a[2].abs() + a[3].abs()) * h;
    let mut squarings = 0;
    while norm / f64::powi(2.0, squarings) > 0.5 {
        squarings += 1;
    }
    let sc = h / f64::powi(2.0, squarings);
    let b = a.map(|v| v * sc);
    let mut e = [1.0, 0.0, 0.0, 1.0];
    let mut term = e;
    for k in 1..20 {
        term = mul(term, b).map(|v| v / k as f64);
        for (ei, ti) in e.iter_mut().zip(term) {
            *ei += ti;
        }
    }
    for _ in 0..squarings {
        e = mul(e, e);
    }
    e
}

fn mul(a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
    [
        a[0] * b[0] + a[1] * b[2],
        a[0] * b[1] + a[1] * b[3],
        a[2] * b[0] + a[3] * b[2],
        a[2] * b[1] + a[3] * b[3],
    ]
}

/// The coefficients of Cox and Matthews' ETDRK4 for one linear block (a
/// mode's 2x2 matrix on `(eta, eta')`, row major, or a scalar pole in its
/// first entry): `exp(hL/2)`, `phi1(hL/2)`, `exp(hL)` and the three
/// combinations of `phi1..phi3(hL)` that weigh the stages.
#[derive(Clone, Copy)]
struct EtdBlock {
    e_half: [f64; 4],
    p_half: [f64; 4],
    e_full: [f64; 4],
    f1: [f64; 4],
    f2: [f64; 4],
    f3: [f64; 4],
}

impl EtdBlock {
    fn new(a: [f64; 4], h: f64) -> EtdBlock {
        let (e_half, p_half, _, _) = phis(a, 0.5 * h);
        let (e_full, p1, p2, p3) = phis(a, h);
        let comb = |x: f64, y: f64, z: f64| {
            let mut out = [0.0; 4];
            for i in 0..4 {
                out[i] = x * p1[i] + y * p2[i] + z * p3[i];
            }
            out
        };
        EtdBlock {
            e_half,
            p_half,
            e_full,
            f1: comb(1.0, -3.0, 4.0),
            f2: comb(0.0, 1.0, -2.0),
            f3: comb(0.0, -1.0, 4.0),
        }
    }
}

/// `exp(hA)` and `phi1..phi3(hA)` of a 2x2 matrix, from the exponential of
/// the augmented 8x8 matrix `[[hA, I, 0, 0], [0, 0, I, 0], [0, 0, 0, I], 0]`.
fn phis(a: [f64; 4], h: f64) -> ([f64; 4], [f64; 4], [f64; 4], [f64; 4]) {
    let mut m = nalgebra::SMatrix::<f64, 8, 8>::zeros();
    m[(0, 0)] = a[0] * h;
    m[(0, 1)] = a[1] * h;
    m[(1, 0)] = a[2] * h;
    m[(1, 1)] = a[3] * h;
    for b in 0..3 {
        for i in 0..2 {
            m[(2 * b + i, 2 * b + 2 + i)] = 1.0;
        }
    }
    let x = m.exp();
    let block = |c: usize| [x[(0, c)], x[(0, c + 1)], x[(1, c)], x[(1, c + 1)]];
    (block(0), block(2), block(4), block(6))
}

/// The ETDRK4 coefficients of the whole state: the modes, the circuit's
/// pole, and the rest (quadratures, a charge) without a linear part.
struct Etd {
    modes: Vec<EtdBlock>,
    circuit: EtdBlock,
    free: EtdBlock,
}

impl Etd {
    fn new(omega2: &[f64], damp: &[f64], pole: f64, h: f64) -> Etd {
        Etd {
            modes: omega2
                .iter()
                .zip(damp)
                .map(|(&w2, &d)| EtdBlock::new([0.0, 1.0, -w2, -d], h))
                .collect(),
            circuit: EtdBlock::new([pole, 0.0, 0.0, 0.0], h),
            free: EtdBlock::new([0.0; 4], h),
        }
    }

    /// `out += sum_i c_i M_i(block) x_i` over the state, the matrices picked by `pick`.
    fn add(
        &self,
        n: usize,
        current: Option<usize>,
        pick: impl Fn(&EtdBlock) -> [f64; 4],
        c: f64,
        x: &[f64],
        out: &mut [f64],
    ) {
        for (k, b) in self.modes.iter().enumerate() {
            let m = pick(b);
            let (e, v) = (x[k], x[n + k]);
            out[k] += c * (m[0] * e + m[1] * v);
            out[n + k] += c * (m[2] * e + m[3] * v);
        }
        let (mc, mf) = (pick(&self.circuit)[0], pick(&self.free)[0]);
        for j in 2 * n..x.len() {
            let m = if Some(j) == current { mc } else { mf };
            out[j] += c * m * x[j];
        }
    }
}

/// The total energy E of a state, J, and its `w_a`, m.
fn energy(sys: &Coupled, inductance: f64, t: f64, y: &[f64]) -> Option<(f64, f64)> {
    let pr = sys.probe(t, y);
    let it = sys.observe(&pr, &sys.controller.arm(t)).ok()?;
    let e = sys.beam_energy(y)
        + it.kinetic
        + it.potential
        + it.capacitor
        + 0.5 * inductance * it.current * it.current;
    Some((e, pr.w))
}

/// What one fixed-step run gives.
struct Outcome {
    steps: usize,
    evaluations: usize,
    audit: f64,
    gap: f64,
    /// Where the run could not go on, if it stopped.
    stopped: Option<f64>,
}

/// What a step's end is checked against: the audit and the reference's `w_a`.
struct Check<'a> {
    /// E(0), J.
    e0: f64,
    /// L_t, H (zero where the current is not a state).
    inductance: f64,
    /// The reference's `w_a` on the output grid, m.
    w_ref: &'a [f64],
    /// The output step, s.
    dt: f64,
}

impl Check<'_> {
    /// Record the audit and the `w_a` gap at a step's end at `t`; false
    /// where the transmission cannot reach the state.
    fn step_end(&self, sys: &Coupled, t: f64, y: &[f64], out: &mut Outcome) -> bool {
        let Some((e, w)) = energy(sys, self.inductance, t, y) else {
            out.stopped = Some(t);
            return false;
        };
        let a = sys.layout.audit;
        let residual = self.e0 - e - y[a] - y[a + 1] - y[a + 3] + y[a + 2] + y[a + 4];
        out.audit = out.audit.max(residual.abs() / self.e0);
        let idx = (t / self.dt).round();
        if (idx * self.dt - t).abs() < 1e-9 * self.dt && (idx as usize) < self.w_ref.len() {
            out.gap = out.gap.max((w - self.w_ref[idx as usize]).abs());
        }
        true
    }
}

/// The explicit part `N(y) = f(y) - A y` of the right-hand side.
struct Split {
    sys: Coupled,
    omega2: Vec<f64>,
    damp: Vec<f64>,
    pole: f64,
}

impl Split {
    fn explicit(&mut self, t: f64, y: &[f64], out: &mut [f64]) -> bool {
        let lay = self.sys.layout;
        let n = lay.n;
        if self.sys.rhs(t, y, out).is_err() {
            return false;
        }
        for k in 0..n {
            out[k] -= y[n + k];
            out[n + k] += self.damp[k] * y[n + k] + self.omega2[k] * y[k];
        }
        if let Some(i) = lay.current {
            out[i] -= self.pole * y[i];
        }
        out.iter().all(|v| v.is_finite())
    }
}

/// Lawson's integrating-factor RK4 at a fixed step.
fn lawson(split: &mut Split, y0: &[f64], h: f64, duration: f64, check: &Check) -> Outcome {
    let lay = split.sys.layout;
    let (n, len, cur) = (lay.n, lay.len, lay.current);
    let full = Propagator::new(&split.omega2, &split.damp, split.pole, h);
    let half = Propagator::new(&split.omega2, &split.damp, split.pole, h / 2.0);
    let mut y = y0.to_vec();
    let mut k = [
        vec![0.0; len],
        vec![0.0; len],
        vec![0.0; len],
        vec![0.0; len],
    ];
    let (mut x, mut yh, mut yf) = (vec![0.0; len], vec![0.0; len], vec![0.0; len]);
    let steps = (duration / h).round() as usize;
    let mut out = Outcome {
        steps,
        evaluations: 0,
        audit: 0.0,
        gap: 0.0,
        stopped: None,
    };
    for s in 0..steps {
        let t = s as f64 * h;
        let mut ok = split.explicit(t, &y, &mut k[0]);
        for j in 0..len {
            x[j] = y[j] + 0.5 * h * k[0][j];
        }
        half.apply(n, cur, &mut x);
        ok = ok && split.explicit(t + 0.5 * h, &x, &mut k[1]);
        yh.copy_from_slice(&y);
        half.apply(n, cur, &mut yh);
        for j in 0..len {
            x[j] = yh[j] + 0.5 * h * k[1][j];
        }
        ok = ok && split.explicit(t + 0.5 * h, &x, &mut k[2]);
        yf.copy_from_slice(&yh);
        half.apply(n, cur, &mut yf);
        for j in 0..len {
            x[j] = h * k[2][j];
        }
        half.apply(n, cur, &mut x);
        for j in 0..len {
            x[j] += yf[j];
        }
        ok = ok && split.explicit(t + h, &x, &mut k[3]);
        out.evaluations += 4;
        if !ok {
            out.stopped = Some(t);
            out.steps = s;
            break;
        }
        // y+ = E(h) y + h/6 (E(h) k1 + 2 E(h/2) (k2 + k3) + k4)
        full.apply(n, cur, &mut k[0]);
        for j in 0..len {
            x[j] = k[1][j] + k[2][j];
        }
        half.apply(n, cur, &mut x);
        for j in 0..len {
            y[j] = yf[j] + h / 6.0 * (k[0][j] + 2.0 * x[j] + k[3][j]);
        }
        if !check.step_end(&split.sys, t + h, &y, &mut out) {
            out.steps = s + 1;
            break;
        }
    }
    out
}

/// Cox and Matthews' ETDRK4 at a fixed step.
fn etdrk4(split: &mut Split, y0: &[f64], h: f64, duration: f64, check: &Check) -> Outcome {
    let lay = split.sys.layout;
    let (n, len, cur) = (lay.n, lay.len, lay.current);
    let etd = Etd::new(&split.omega2, &split.damp, split.pole, h);
    let mut y = y0.to_vec();
    let (mut nu, mut na, mut nb, mut nc) = (
        vec![0.0; len],
        vec![0.0; len],
        vec![0.0; len],
        vec![0.0; len],
    );
    let (mut sa, mut sb, mut sc, mut x) = (
        vec![0.0; len],
        vec![0.0; len],
        vec![0.0; len],
        vec![0.0; len],
    );
    let steps = (duration / h).round() as usize;
    let mut out = Outcome {
        steps,
        evaluations: 0,
        audit: 0.0,
        gap: 0.0,
        stopped: None,
    };
    let zero = |v: &mut Vec<f64>| v.iter_mut().for_each(|x| *x = 0.0);
    for s in 0..steps {
        let t = s as f64 * h;
        let mut ok = split.explicit(t, &y, &mut nu);
        zero(&mut sa);
        etd.add(n, cur, |b| b.e_half, 1.0, &y, &mut sa);
        etd.add(n, cur, |b| b.p_half, 0.5 * h, &nu, &mut sa);
        ok = ok && split.explicit(t + 0.5 * h, &sa, &mut na);
        zero(&mut sb);
        etd.add(n, cur, |b| b.e_half, 1.0, &y, &mut sb);
        etd.add(n, cur, |b| b.p_half, 0.5 * h, &na, &mut sb);
        ok = ok && split.explicit(t + 0.5 * h, &sb, &mut nb);
        zero(&mut sc);
        etd.add(n, cur, |b| b.e_half, 1.0, &sa, &mut sc);
        for j in 0..len {
            x[j] = 2.0 * nb[j] - nu[j];
        }
        etd.add(n, cur, |b| b.p_half, 0.5 * h, &x, &mut sc);
        ok = ok && split.explicit(t + h, &sc, &mut nc);
        out.evaluations += 4;
        if !ok {
            out.stopped = Some(t);
            out.steps = s;
            break;
        }
        zero(&mut x);
        etd.add(n, cur, |b| b.e_full, 1.0, &y, &mut x);
        etd.add(n, cur, |b| b.f1, h, &nu, &mut x);
        for j in 0..len {
            na[j] += nb[j];
        }
        etd.add(n, cur, |b| b.f2, 2.0 * h, &na, &mut x);
        etd.add(n, cur, |b| b.f3, h, &nc, &mut x);
        y.copy_from_slice(&x);
        if !check.step_end(&split.sys, t + h, &y, &mut out) {
            out.steps = s + 1;
            break;
        }
    }
    out
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    common::finish(run())
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(name) = args.first() else {
        return Err("usage: exponential_probe CASE [--step=MS] [KEY=VALUE ...]".into());
    };
    let (steps, sets): (Vec<&String>, Vec<&String>) =
        args[1..].iter().partition(|a| a.starts_with("--step="));
    let steps: Vec<f64> = match steps.last() {
        Some(a) => {
            let ms = &a["--step=".len()..];
            match ms.parse::<f64>() {
                Ok(v) if v > 0.0 && v.is_finite() => vec![v * 1e-3],
                _ => return Err(format!("--step = {ms}: the step in ms, a positive number").into()),
            }
        }
        None => STEPS.to_vec(),
    };
    let model = vamp::cases::case(name)?.with_overrides(&sets)?;
    let at = |tol: f64| {
        model.with_overrides(&[
            format!("solver.tolerance={tol:e}"),
            "solver.audit_refinements=0".to_string(),
        ])
    };
    let reference = simulate_with(&at(1.0e-10)?, RunOptions::default())?;
    let w_ref = &reference.series.w_attach;
    let peak = w_ref.iter().fold(0.0_f64, |m, w| m.max(w.abs()));
    let gap_of = |w: &[f64]| {
        w.iter()
            .zip(w_ref)
            .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()))
            / peak
    };
    let rodas = simulate_with(&model, RunOptions::default())?;
    say!("| {name} | steps | rhs evaluations | audit | w_a error |");
    say!("|---|---|---|---|---|");
    say!(
        "| RODAS, default tolerance | {} | {} | {:.2e} | {:.1e} |",
        rodas.summary.steps,
        rodas.summary.rhs_evaluations,
        rodas.summary.energy_audit_residual,
        gap_of(&rodas.series.w_attach)
    );
    let asm = assemble(&model)?;
    let y0 = asm.y0;
    let mut sys = asm.system;
    let lay = sys.layout;
    // the circuit's pole, -(R_t + R) / L: the current's rate is affine in the current
    let mut pole = 0.0;
    let inductance = match lay.current {
        Some(i) => {
            let (mut f0, mut f1) = (vec![0.0; lay.len], vec![0.0; lay.len]);
            let mut y1 = y0.clone();
            y1[i] += 1.0e-3;
            sys.rhs(0.0, &y0, &mut f0).map_err(|e| format!("{e:?}"))?;
            sys.rhs(0.0, &y1, &mut f1).map_err(|e| format!("{e:?}"))?;
            pole = (f1[i] - f0[i]) / 1.0e-3;
            sys.generator.inductance
        }
        None => 0.0,
    };
    let (omega2, damp) = (sys.omega2.clone(), sys.damp.clone());
    let mut split = Split {
        sys,
        omega2,
        damp,
        pole,
    };
    let dt = model.simulation.output_step;
    let (e0, _) =
        energy(&split.sys, inductance, 0.0, &y0).ok_or("the initial state has no pose")?;
    let check = Check {
        e0,
        inductance,
        w_ref,
        dt,
    };
    type Method = fn(&mut Split, &[f64], f64, f64, &Check) -> Outcome;
    let methods: [(&str, Method); 2] = [("Lawson RK4", lawson), ("ETDRK4", etdrk4)];
    for (label, method) in methods {
        for &h in &steps {
            let o = method(&mut split, &y0, h, model.simulation.duration, &check);
            let stop = o
                .stopped
                .map_or(String::new(), |t| format!(" (stopped at t = {t:.3} s)"));
            say!(
                "| {label}, h = {} ms | {} | {} | {:.2e} | {:.1e}{stop} |",
                h * 1e3,
                o.steps,
                o.evaluations,
                o.audit,
                o.gap / peak
            );
        }
    }
    Ok(())
}
