//! Implicit collocation measured against the accuracy contract: Gauss's
//! methods of two and three stages (orders 4 and 6) and Radau IIA of three
//! (order 5), at a fixed step on the beam `solver.reduction` names (the
//! full beam unless a `KEY=VALUE` says otherwise), solved by simplified
//! Newton.
//!
//! `cargo run --release --example collocation_probe -- CASE [--step=MS[,MS...]]
//! [--method=gauss2,gauss3,radau3] [--start=MS:MS] [--newton=TOL] [--modes] [KEY=VALUE ...]`
//!
//! Gauss collocation keeps a quadratic energy's balance exactly: the
//! energy's rate along the collocation polynomial is a polynomial that the
//! method's quadrature integrates exactly, and at the nodes it is the
//! power that the audit's quadratures integrate with the same weights. So
//! on the inertia-free dyad, whose energy is quadratic in the states, the
//! audit closes at any step, and the step is left to `w_a`'s accuracy.
//! Radau IIA damps the stiff modes that Gauss carries undamped, and keeps
//! no such balance.
//!
//! For each method and step (2, 5, 10 and 20 ms unless `--step` names
//! others; `--start=H0:T0` takes steps of H0 ms over the first T0 ms) it
//! prints the steps, the right-hand-side evaluations, the Newton
//! iterations (the most in one step), the energy audit at the steps' ends
//! (a fraction of E(0); MODEL.md's bound is 1e-6) and the largest `|w_a -
//! w_a,ref|` at the steps' ends on the output grid (a fraction of `max
//! |w_a,ref|`; the bound is 1e-4), against RODAS at 1e-10, beside RODAS at
//! the default tolerance; with `--modes`, each beam mode's share of
//! `w_a(0)` and the method's error in `w_a` from that mode alone, its
//! modal propagator against the exact one. Its Jacobian, by central
//! differences in every state at each step's start, and its dense LU of
//! the stages' coupled system are the plainest there are: it measures
//! steps and accuracy, not cost, and leaves the Jacobian's evaluations out
//! of its count. No events, no dense output: it is meant for the
//! uncontrolled cases.

#[macro_use]
mod common;

use common::probe::{parse_steps, Check, Error, Outcome, Setup};
use nalgebra::{DMatrix, DVector, Matrix2, Vector2};
use vamp::sim::integrator::StiffSystem;
use vamp::sim::system::Coupled;

/// The steps tried unless `--step` names others, s.
const STEPS: [f64; 4] = [2.0e-3, 5.0e-3, 10.0e-3, 20.0e-3];

/// Newton stops once no stage increment exceeds this fraction of its
/// state's error allowance, unless `--newton` names another (the audit on
/// the inertia-free-open case then closes to round-off).
const NEWTON_TOL: f64 = 1.0e-6;

/// Newton iterations allowed in one step.
const NEWTON_MAX: usize = 30;

/// A collocation method's Butcher tableau and its update weights.
struct Tableau {
    name: &'static str,
    a: DMatrix<f64>,
    c: Vec<f64>,
    /// `b^T A^-1`: `y1 = y0 + sum_i d_i Z_i` from the stage increments `Z_i`.
    d: Vec<f64>,
}

impl Tableau {
    fn new(name: &'static str, a: &[&[f64]], b: &[f64], c: &[f64]) -> Tableau {
        let s = b.len();
        let a = DMatrix::from_fn(s, s, |i, j| a[i][j]);
        let inv = a
            .clone()
            .try_inverse()
            .expect("a collocation matrix is regular");
        let d = (0..s)
            .map(|j| (0..s).map(|i| b[i] * inv[(i, j)]).sum())
            .collect();
        Tableau {
            name,
            a,
            c: c.to_vec(),
            d,
        }
    }

    fn of(name: &str) -> Result<Tableau, Error> {
        Ok(match name {
            "gauss2" => {
                let r = 3f64.sqrt() / 6.0;
                Tableau::new(
                    "Gauss, 2 stages",
                    &[&[0.25, 0.25 - r], &[0.25 + r, 0.25]],
                    &[0.5, 0.5],
                    &[0.5 - r, 0.5 + r],
                )
            }
            "gauss3" => {
                let r = 15f64.sqrt();
                Tableau::new(
                    "Gauss, 3 stages",
                    &[
                        &[5.0 / 36.0, 2.0 / 9.0 - r / 15.0, 5.0 / 36.0 - r / 30.0],
                        &[5.0 / 36.0 + r / 24.0, 2.0 / 9.0, 5.0 / 36.0 - r / 24.0],
                        &[5.0 / 36.0 + r / 30.0, 2.0 / 9.0 + r / 15.0, 5.0 / 36.0],
                    ],
                    &[5.0 / 18.0, 4.0 / 9.0, 5.0 / 18.0],
                    &[0.5 - r / 10.0, 0.5, 0.5 + r / 10.0],
                )
            }
            "radau3" => {
                let r = 6f64.sqrt();
                let last = [(16.0 - r) / 36.0, (16.0 + r) / 36.0, 1.0 / 9.0];
                Tableau::new(
                    "Radau IIA, 3 stages",
                    &[
                        &[
                            (88.0 - 7.0 * r) / 360.0,
                            (296.0 - 169.0 * r) / 1800.0,
                            (-2.0 + 3.0 * r) / 225.0,
                        ],
                        &[
                            (296.0 + 169.0 * r) / 1800.0,
                            (88.0 + 7.0 * r) / 360.0,
                            (-2.0 - 3.0 * r) / 225.0,
                        ],
                        &last,
                    ],
                    &last,
                    &[(4.0 - r) / 10.0, (4.0 + r) / 10.0, 1.0],
                )
            }
            other => {
                return Err(format!(
                    "--method = {other}: one of gauss2, gauss3, radau3, separated by commas"
                )
                .into())
            }
        })
    }
}

/// One collocation step at a time, by simplified Newton on the stage
/// increments with the Jacobian frozen at the step's start.
struct Collocation {
    tab: Tableau,
    /// The states' error allowances, the Newton test's scale.
    scale: Vec<f64>,
    f0: Vec<f64>,
    /// Stage increments `Z_i` and their right-hand sides `f(t + c_i h, y + Z_i)`.
    z: Vec<Vec<f64>>,
    f: Vec<Vec<f64>>,
    yi: Vec<f64>,
    fp: Vec<f64>,
    fm: Vec<f64>,
    jac: DMatrix<f64>,
    /// Newton's tolerance, a fraction of each state's error allowance.
    newton: f64,
    /// Newton iterations in all, and the most in one step.
    iterations: usize,
    most: usize,
}

impl Collocation {
    fn new(tab: Tableau, sys: &Coupled, newton: f64) -> Collocation {
        let (len, s) = (sys.layout.len, tab.c.len());
        Collocation {
            tab,
            scale: sys.error_scale().to_vec(),
            f0: vec![0.0; len],
            z: vec![vec![0.0; len]; s],
            f: vec![vec![0.0; len]; s],
            yi: vec![0.0; len],
            fp: vec![0.0; len],
            fm: vec![0.0; len],
            jac: DMatrix::zeros(len, len),
            newton,
            iterations: 0,
            most: 0,
        }
    }

    /// `df/dy` at `(t, y)` by central differences in every state.
    fn jacobian(&mut self, sys: &mut Coupled, t: f64, y: &[f64]) -> Result<(), &'static str> {
        let out = "a difference out of the transmission's reach";
        for j in 0..y.len() {
            let del = 1.0e-7 * y[j].abs().max(1.0e4 * self.scale[j]);
            self.yi.copy_from_slice(y);
            self.yi[j] += del;
            sys.rhs(t, &self.yi, &mut self.fp).map_err(|_| out)?;
            self.yi[j] -= 2.0 * del;
            sys.rhs(t, &self.yi, &mut self.fm).map_err(|_| out)?;
            for (i, (p, m)) in self.fp.iter().zip(&self.fm).enumerate() {
                self.jac[(i, j)] = (p - m) / (2.0 * del);
            }
        }
        Ok(())
    }

    /// Advance `y` from `t` by `h`, counting the evaluations into `out`.
    fn step(
        &mut self,
        sys: &mut Coupled,
        t: f64,
        h: f64,
        y: &mut [f64],
        out: &mut Outcome,
    ) -> Result<(), &'static str> {
        let out_of_reach = "a stage out of the transmission's reach";
        let (len, s) = (y.len(), self.tab.c.len());
        sys.rhs(t, y, &mut self.f0).map_err(|_| out_of_reach)?;
        out.evaluations += 1;
        self.jacobian(sys, t, y)?;
        // I - h (A (x) J), the stages' coupled Newton matrix
        let mut m = DMatrix::<f64>::identity(s * len, s * len);
        for i in 0..s {
            for j in 0..s {
                let c = h * self.tab.a[(i, j)];
                let mut block = m.view_mut((i * len, j * len), (len, len));
                block -= &self.jac * c;
            }
        }
        let lu = m.lu();
        for (zi, ci) in self.z.iter_mut().zip(&self.tab.c) {
            for (zr, fr) in zi.iter_mut().zip(&self.f0) {
                *zr = ci * h * fr;
            }
        }
        let mut residual = DVector::<f64>::zeros(s * len);
        let mut iterations = 0;
        loop {
            iterations += 1;
            for i in 0..s {
                for ((yr, y0), zr) in self.yi.iter_mut().zip(y.iter()).zip(&self.z[i]) {
                    *yr = y0 + zr;
                }
                sys.rhs(t + self.tab.c[i] * h, &self.yi, &mut self.f[i])
                    .map_err(|_| out_of_reach)?;
                out.evaluations += 1;
            }
            for i in 0..s {
                for r in 0..len {
                    let quadrature: f64 = (0..s).map(|j| self.tab.a[(i, j)] * self.f[j][r]).sum();
                    residual[i * len + r] = h * quadrature - self.z[i][r];
                }
            }
            let dz = lu.solve(&residual).ok_or("a singular Newton matrix")?;
            let mut size = 0.0_f64;
            for i in 0..s {
                for r in 0..len {
                    let d = dz[i * len + r];
                    self.z[i][r] += d;
                    size = size.max(d.abs() / self.scale[r]);
                }
            }
            if !size.is_finite() {
                return Err("a stage not finite");
            }
            if size < self.newton {
                break;
            }
            if iterations == NEWTON_MAX {
                return Err("Newton did not converge");
            }
        }
        self.iterations += iterations;
        self.most = self.most.max(iterations);
        for (i, di) in self.tab.d.iter().enumerate() {
            for (yr, zr) in y.iter_mut().zip(&self.z[i]) {
                *yr += di * zr;
            }
        }
        Ok(())
    }
}

/// The method's one-step propagator of a linear 2x2 system `y' = L y` at step `h`.
fn propagator(tab: &Tableau, l: Matrix2<f64>, h: f64) -> Matrix2<f64> {
    let s = tab.c.len();
    let mut m = DMatrix::<f64>::identity(2 * s, 2 * s);
    let mut rhs = DMatrix::<f64>::zeros(2 * s, 2);
    for i in 0..s {
        for j in 0..s {
            let mut block = m.view_mut((2 * i, 2 * j), (2, 2));
            block -= l * (h * tab.a[(i, j)]);
        }
        let row_sum: f64 = (0..s).map(|j| tab.a[(i, j)]).sum();
        rhs.view_mut((2 * i, 0), (2, 2))
            .copy_from(&(l * (h * row_sum)));
    }
    let z = m.lu().solve(&rhs).expect("a regular stage matrix");
    let mut p = Matrix2::identity();
    for (i, di) in tab.d.iter().enumerate() {
        p += z.fixed_view::<2, 2>(2 * i, 0) * *di;
    }
    p
}

/// Each beam mode's share of `w_a(0)` and the method's error in `w_a`
/// from that mode alone over the run at step `h`, its modal propagator
/// against the exact one (the bare beam's; the whole of `w_a` on the
/// inertia-free dyad on an open circuit, which leaves the beam untouched).
fn modes(sys: &Coupled, y0: &[f64], tab: &Tableau, h: f64, duration: f64) -> Result<(), Error> {
    let n = sys.layout.n;
    let zero = vec![0.0; sys.layout.len];
    // w_a is linear in the modal states: its value at rest is the offset
    let rest = sys.probe(0.0, &zero).w;
    let w0 = sys.probe(0.0, y0).w - rest;
    say!("| mode | f, Hz | damping ratio | decay time 1/(zeta w), ms | share of w_a(0) | {} error in w_a at {} ms, of w_a(0) |", tab.name, h * 1e3);
    say!("|---|---|---|---|---|---|");
    let mut unit = zero.clone();
    for k in 0..n {
        unit[k] = 1.0;
        let phi = sys.probe(0.0, &unit).w - rest;
        unit[k] = 0.0;
        let omega = sys.omega2[k].sqrt();
        let zeta = sys.damp[k] / (2.0 * omega);
        let l = Matrix2::new(0.0, 1.0, -sys.omega2[k], -sys.damp[k]);
        let (method, exact) = (propagator(tab, l, h), (l * h).exp());
        let (mut ym, mut ye) = (
            Vector2::new(y0[k], y0[n + k]),
            Vector2::new(y0[k], y0[n + k]),
        );
        let mut err = 0.0_f64;
        for _ in 0..(duration / h).round() as usize {
            ym = method * ym;
            ye = exact * ye;
            err = err.max((ym[0] - ye[0]).abs());
        }
        say!(
            "| {} | {:.1} | {:.4} | {:.1} | {:.1e} | {:.1e} |",
            k + 1,
            omega / std::f64::consts::TAU,
            zeta,
            1.0e3 / (zeta * omega),
            phi * y0[k] / w0,
            (phi * err / w0).abs()
        );
    }
    Ok(())
}

/// The steps' ends: `(h0, t0)` steps of `h0` over the first `t0`, then
/// steps of `h` to `duration`.
fn schedule(start: Option<(f64, f64)>, h: f64, duration: f64) -> Vec<f64> {
    let mut ends = Vec::new();
    if let Some((h0, t0)) = start {
        let first = (t0 / h0).round() as usize;
        ends.extend((1..=first).map(|k| k as f64 * h0));
    }
    let from = ends.last().copied().unwrap_or(0.0);
    let rest = ((duration - from) / h).round() as usize;
    ends.extend((1..=rest).map(|k| from + k as f64 * h));
    ends
}

fn main() -> Result<(), Error> {
    common::finish(run())
}

fn run() -> Result<(), Error> {
    let usage = "usage: collocation_probe CASE [--step=MS[,MS...]] \
                 [--method=gauss2,gauss3,radau3] [--start=MS:MS] [--newton=TOL] [--modes] [KEY=VALUE ...]";
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(name) = args.first() else {
        return Err(usage.into());
    };
    let (mut steps, mut methods, mut start) = (STEPS.to_vec(), vec!["gauss3".to_string()], None);
    let (mut per_mode, mut newton) = (false, NEWTON_TOL);
    let mut sets = Vec::new();
    for a in &args[1..] {
        if let Some(v) = a.strip_prefix("--step=") {
            steps = parse_steps(v)?;
        } else if let Some(v) = a.strip_prefix("--method=") {
            methods = v.split(',').map(str::to_string).collect();
        } else if let Some(v) = a.strip_prefix("--start=") {
            let parsed = v
                .split_once(':')
                .map(|(h0, t0)| (parse_steps(h0), parse_steps(t0)));
            match parsed {
                Some((Ok(h0), Ok(t0))) if h0.len() == 1 && t0.len() == 1 => {
                    start = Some((h0[0], t0[0]))
                }
                _ => {
                    return Err(format!(
                        "--start = {v}: H0:T0, the first steps and how long they last, in ms"
                    )
                    .into())
                }
            }
        } else if let Some(v) = a.strip_prefix("--newton=") {
            newton = match v.parse::<f64>() {
                Ok(x) if x > 0.0 && x.is_finite() => x,
                _ => {
                    return Err(format!(
                        "--newton = {v}: Newton's tolerance, a positive fraction of each state's error allowance"
                    )
                    .into())
                }
            };
        } else if a == "--modes" {
            per_mode = true;
        } else if a.starts_with("--") {
            return Err(format!("{a}: not an option; {usage}").into());
        } else {
            sets.push(a.clone());
        }
    }
    let tableaux = methods
        .iter()
        .map(|m| Tableau::of(m))
        .collect::<Result<Vec<_>, _>>()?;
    let Setup {
        model,
        mut sys,
        y0,
        check,
        rodas,
    } = Setup::new(name, &sets)?;
    if !per_mode {
        say!("| {name} | steps | rhs evaluations | Newton iterations (most in a step) | audit | w_a error |");
        say!("|---|---|---|---|---|---|");
        say!(
            "| RODAS, default tolerance | {} | {} | | {:.2e} | {:.1e} |",
            rodas.steps,
            rodas.evaluations,
            rodas.audit,
            rodas.gap / check.peak
        );
    }
    let first = start.map_or(String::new(), |(h0, t0)| {
        format!(" after {} ms at {} ms", t0 * 1e3, h0 * 1e3)
    });
    for tab in tableaux {
        if per_mode {
            for &h in &steps {
                modes(&sys, &y0, &tab, h, model.simulation.duration)?;
            }
            continue;
        }
        let label = tab.name;
        let mut method = Collocation::new(tab, &sys, newton);
        for &h in &steps {
            method.iterations = 0;
            method.most = 0;
            let o = integrate(
                &mut sys,
                &mut method,
                &y0,
                &schedule(start, h, model.simulation.duration),
                &check,
            );
            say!(
                "| {label}, h = {} ms{first} | {} | {} | {} ({}) | {:.2e} | {:.1e}{} |",
                h * 1e3,
                o.steps,
                o.evaluations,
                method.iterations,
                method.most,
                o.audit,
                o.gap / check.peak,
                o.stop_note()
            );
        }
    }
    Ok(())
}

/// A run over the steps' ends `ends`, each checked.
fn integrate(
    sys: &mut Coupled,
    method: &mut Collocation,
    y0: &[f64],
    ends: &[f64],
    check: &Check,
) -> Outcome {
    let mut out = Outcome::default();
    let mut y = y0.to_vec();
    let mut t = 0.0;
    for &end in ends {
        if let Err(why) = method.step(sys, t, end - t, &mut y, &mut out) {
            out.stopped = Some((t, why));
            break;
        }
        out.steps += 1;
        t = end;
        if !check.step_end(sys, t, &y, &mut out) {
            break;
        }
    }
    out
}
