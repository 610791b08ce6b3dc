//! Exponential integrators measured against the accuracy contract: Cox and
//! Matthews' ETDRK4 and Lawson's integrating-factor RK4 at a fixed step,
//! with the bare beam's modes (the reduced beam's where `solver.reduction`
//! says so) and the circuit's pole propagated exactly and the
//! transmission's coupling (and the audit's quadratures) explicit.
//!
//! `cargo run --release --example exponential_probe -- CASE [--step=MS[,MS...]] [KEY=VALUE ...]`
//!
//! For steps of 0.5, 1, 2 and 5 ms (or those `--step` names) it prints
//! the steps, the right-hand-side evaluations, the energy audit at the
//! steps' ends (a fraction of E(0); MODEL.md's bound is 1e-6) and the
//! largest `|w_a - w_a,ref|` at the steps' ends on the output grid (a
//! fraction of `max |w_a,ref|`; the bound is 1e-4), against a RODAS
//! reference at 1e-10, beside RODAS at the default tolerance. It measures a
//! route, it is not a solver of the workbench: no events, no dense output,
//! no controller decisions, so it is meant for the uncontrolled cases.

#[macro_use]
mod common;

use common::probe::{parse_steps, Check, Error, Outcome, Setup};
use vamp::sim::integrator::StiffSystem;
use vamp::sim::system::Coupled;

/// The fixed steps tried, s.
const STEPS: [f64; 4] = [0.5e-3, 1.0e-3, 2.0e-3, 5.0e-3];

/// The coefficients of Cox and Matthews' ETDRK4 for one linear block (a
/// mode's 2x2 matrix on `(eta, eta')`, row major, or a scalar pole in its
/// first entry): `exp(hL/2)`, `phi1(hL/2)`, `exp(hL)` and the three
/// combinations of `phi1..phi3(hL)` that weigh the stages.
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

/// The exact linear part's coefficients over the whole state: the modes,
/// the circuit's pole, and the rest (quadratures, a charge) without a
/// linear part. ETDRK4 uses them all, Lawson `exp(hL/2)` and `exp(hL)`.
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

/// One fixed step of an exponential method.
trait Method {
    /// Advance `y` from `t` by the method's step; false where a stage
    /// leaves the transmission's reach or is not finite.
    fn step(&mut self, split: &mut Split, t: f64, y: &mut [f64]) -> bool;
}

/// Lawson's integrating-factor RK4: RK4 on `exp(-tL) y`, so its stages
/// see the explicit part through `exp(hL/2)` and `exp(hL)`.
struct Lawson {
    etd: Etd,
    h: f64,
    k: [Vec<f64>; 4],
    x: Vec<f64>,
    yh: Vec<f64>,
    yf: Vec<f64>,
}

impl Lawson {
    fn new(split: &Split, h: f64) -> Lawson {
        let len = split.sys.layout.len;
        Lawson {
            etd: Etd::new(&split.omega2, &split.damp, split.pole, h),
            h,
            k: std::array::from_fn(|_| vec![0.0; len]),
            x: vec![0.0; len],
            yh: vec![0.0; len],
            yf: vec![0.0; len],
        }
    }
}

impl Method for Lawson {
    fn step(&mut self, split: &mut Split, t: f64, y: &mut [f64]) -> bool {
        let lay = split.sys.layout;
        let (n, cur, h) = (lay.n, lay.current, self.h);
        let Lawson {
            etd, k, x, yh, yf, ..
        } = self;
        let mut ok = split.explicit(t, y, &mut k[0]);
        // k2 = N(E(h/2) (y + h/2 k1))
        for ((xj, yj), kj) in x.iter_mut().zip(y.iter()).zip(&k[0]) {
            *xj = yj + 0.5 * h * kj;
        }
        yh.fill(0.0);
        etd.add(n, cur, |b| b.e_half, 1.0, x, yh);
        ok = ok && split.explicit(t + 0.5 * h, yh, &mut k[1]);
        // k3 = N(E(h/2) y + h/2 k2)
        yh.fill(0.0);
        etd.add(n, cur, |b| b.e_half, 1.0, y, yh);
        for ((xj, yj), kj) in x.iter_mut().zip(yh.iter()).zip(&k[1]) {
            *xj = yj + 0.5 * h * kj;
        }
        ok = ok && split.explicit(t + 0.5 * h, x, &mut k[2]);
        // k4 = N(E(h) y + h E(h/2) k3)
        yf.fill(0.0);
        etd.add(n, cur, |b| b.e_full, 1.0, y, yf);
        x.copy_from_slice(yf);
        etd.add(n, cur, |b| b.e_half, h, &k[2], x);
        ok = ok && split.explicit(t + h, x, &mut k[3]);
        if !ok {
            return false;
        }
        // y+ = E(h) y + h/6 (E(h) k1 + 2 E(h/2) (k2 + k3) + k4)
        for ((xj, a), b) in x.iter_mut().zip(&k[1]).zip(&k[2]) {
            *xj = a + b;
        }
        for ((yj, fj), kj) in y.iter_mut().zip(yf.iter()).zip(&k[3]) {
            *yj = fj + h / 6.0 * kj;
        }
        etd.add(n, cur, |b| b.e_full, h / 6.0, &k[0], y);
        etd.add(n, cur, |b| b.e_half, h / 3.0, x, y);
        true
    }
}

/// Cox and Matthews' ETDRK4: the explicit part interpolated in time and
/// integrated against the exact `exp((h - s) L)`.
struct Etdrk4 {
    etd: Etd,
    h: f64,
    /// N at the step's start and at the stages a, b, c.
    nu: Vec<f64>,
    na: Vec<f64>,
    nb: Vec<f64>,
    nc: Vec<f64>,
    sa: Vec<f64>,
    sb: Vec<f64>,
    sc: Vec<f64>,
    x: Vec<f64>,
}

impl Etdrk4 {
    fn new(split: &Split, h: f64) -> Etdrk4 {
        let len = split.sys.layout.len;
        let v = || vec![0.0; len];
        Etdrk4 {
            etd: Etd::new(&split.omega2, &split.damp, split.pole, h),
            h,
            nu: v(),
            na: v(),
            nb: v(),
            nc: v(),
            sa: v(),
            sb: v(),
            sc: v(),
            x: v(),
        }
    }
}

impl Method for Etdrk4 {
    fn step(&mut self, split: &mut Split, t: f64, y: &mut [f64]) -> bool {
        let lay = split.sys.layout;
        let (n, cur, h) = (lay.n, lay.current, self.h);
        let Etdrk4 {
            etd,
            nu,
            na,
            nb,
            nc,
            sa,
            sb,
            sc,
            x,
            ..
        } = self;
        let mut ok = split.explicit(t, y, nu);
        sa.fill(0.0);
        etd.add(n, cur, |b| b.e_half, 1.0, y, sa);
        etd.add(n, cur, |b| b.p_half, 0.5 * h, nu, sa);
        ok = ok && split.explicit(t + 0.5 * h, sa, na);
        sb.fill(0.0);
        etd.add(n, cur, |b| b.e_half, 1.0, y, sb);
        etd.add(n, cur, |b| b.p_half, 0.5 * h, na, sb);
        ok = ok && split.explicit(t + 0.5 * h, sb, nb);
        sc.fill(0.0);
        etd.add(n, cur, |b| b.e_half, 1.0, sa, sc);
        for ((xj, b), u) in x.iter_mut().zip(nb.iter()).zip(nu.iter()) {
            *xj = 2.0 * b - u;
        }
        etd.add(n, cur, |b| b.p_half, 0.5 * h, x, sc);
        ok = ok && split.explicit(t + h, sc, nc);
        if !ok {
            return false;
        }
        x.fill(0.0);
        etd.add(n, cur, |b| b.e_full, 1.0, y, x);
        etd.add(n, cur, |b| b.f1, h, nu, x);
        for (a, b) in na.iter_mut().zip(nb.iter()) {
            *a += b;
        }
        etd.add(n, cur, |b| b.f2, 2.0 * h, na, x);
        etd.add(n, cur, |b| b.f3, h, nc, x);
        y.copy_from_slice(x);
        true
    }
}

/// A method's run at fixed steps over `duration`, each step's end checked.
fn integrate(
    split: &mut Split,
    method: &mut dyn Method,
    y0: &[f64],
    h: f64,
    duration: f64,
    check: &Check,
) -> Outcome {
    let steps = (duration / h).round() as usize;
    let mut out = Outcome {
        steps,
        ..Outcome::default()
    };
    let mut y = y0.to_vec();
    for s in 0..steps {
        let t = s as f64 * h;
        out.evaluations += 4;
        if !method.step(split, t, &mut y) {
            out.stopped = Some((t, "a stage out of reach or not finite"));
            out.steps = s;
            break;
        }
        if !check.step_end(&split.sys, t + h, &y, &mut out) {
            out.steps = s + 1;
            break;
        }
    }
    out
}

fn main() -> Result<(), Error> {
    common::finish(run())
}

fn run() -> Result<(), Error> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(name) = args.first() else {
        return Err("usage: exponential_probe CASE [--step=MS[,MS...]] [KEY=VALUE ...]".into());
    };
    let (steps, sets): (Vec<String>, Vec<String>) = args[1..]
        .iter()
        .cloned()
        .partition(|a| a.starts_with("--step="));
    let steps = match steps.last() {
        Some(a) => parse_steps(&a["--step=".len()..])?,
        None => STEPS.to_vec(),
    };
    let Setup {
        model,
        mut sys,
        y0,
        check,
        rodas,
    } = Setup::new(name, &sets)?;
    say!("| {name} | steps | rhs evaluations | audit | w_a error |");
    say!("|---|---|---|---|---|");
    say!(
        "| RODAS, default tolerance | {} | {} | {:.2e} | {:.1e} |",
        rodas.steps,
        rodas.evaluations,
        rodas.audit,
        rodas.gap / check.peak
    );
    let lay = sys.layout;
    // the circuit's pole, -(R_t + R) / L: the current's rate is affine in the current
    let mut pole = 0.0;
    if let Some(i) = lay.current {
        let (mut f0, mut f1) = (vec![0.0; lay.len], vec![0.0; lay.len]);
        let mut y1 = y0.clone();
        y1[i] += 1.0e-3;
        sys.rhs(0.0, &y0, &mut f0).map_err(|e| format!("{e:?}"))?;
        sys.rhs(0.0, &y1, &mut f1).map_err(|e| format!("{e:?}"))?;
        pole = (f1[i] - f0[i]) / 1.0e-3;
    }
    let (omega2, damp) = (sys.omega2.clone(), sys.damp.clone());
    let mut split = Split {
        sys,
        omega2,
        damp,
        pole,
    };
    type Make = fn(&Split, f64) -> Box<dyn Method>;
    let methods: [(&str, Make); 2] = [
        ("Lawson RK4", |s, h| Box::new(Lawson::new(s, h))),
        ("ETDRK4", |s, h| Box::new(Etdrk4::new(s, h))),
    ];
    for (label, make) in methods {
        for &h in &steps {
            let mut method = make(&split, h);
            let duration = model.simulation.duration;
            let o = integrate(&mut split, method.as_mut(), &y0, h, duration, &check);
            say!(
                "| {label}, h = {} ms | {} | {} | {:.2e} | {:.1e}{} |",
                h * 1e3,
                o.steps,
                o.evaluations,
                o.audit,
                o.gap / check.peak,
                o.stop_note()
            );
        }
    }
    Ok(())
}
