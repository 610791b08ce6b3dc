//! When and how finely the explicit method may integrate a run.
//!
//! On the reduced beam the fastest modes are a few hundred hertz and well
//! damped, and the circuit's real pole is near -1100 1/s: the classic RK4 is
//! stable at the output step, so its steps can land on the output grid. The
//! schedule decides, once per output interval, how many equal RK4 steps the
//! interval takes, from what RK4 does to each of the beam's modes:
//!
//! - stability: every eigenvalue of the linearised system (at the initial
//!   state and at rest, with a margin) inside RK4's stability region;
//! - the energy audit: RK4 damps (or amplifies) a mode `lambda` by
//!   `|R(h lambda)|` per step where the exact factor is `exp(Re lambda h)`;
//!   the energy this will still take from the modes' present energies, over
//!   their remaining lives, stays below `tolerance * E_ref`;
//! - the response: RK4's phase error per step, over a mode's life, on that
//!   mode's share of `w_a`, stays below `100 * tolerance * w_ref`.
//!
//! The energy that the initial deflection puts into the fastest modes dies
//! within milliseconds, so the first milliseconds take short steps and the
//! rest of the run one step per output point. A model that is too stiff for
//! this (a small inductance, a large resistance, a small capacitor) has no
//! schedule and runs on RODAS.

use super::integrator::rk4_stable;
use super::system::Coupled;

/// Margin on the stability region (eigenvalues move as the dyad moves; a
/// run whose audit shows RK4 going wrong is rerun on RODAS all the same).
const STABILITY_MARGIN: f64 = 1.1;
/// Most steps per output interval that stability may ask for before the
/// stiff method is preferred.
const MOST_SUBSTEPS: usize = 4;
/// Most steps per output interval that accuracy may ask for.
const MOST_REFINED: usize = 256;

/// The explicit method's step plan.
#[derive(Debug, Clone)]
pub struct Schedule {
    /// Candidate numbers of steps per output interval, ascending.
    levels: Vec<usize>,
    /// [level][mode]: future energy error per joule of the mode's energy.
    energy: Vec<Vec<f64>>,
    /// [level][mode]: future w_a error per metre of the mode's w_a amplitude.
    phase: Vec<Vec<f64>>,
    modes: Vec<Mode>,
    /// The modes whose error can matter.
    watched: Vec<usize>,
    /// Number of beam modes.
    n: usize,
    budget_energy: f64,
    budget_w: f64,
}

impl Schedule {
    /// The plan for `sys` from state `y0`, output step `dt`, duration `t_end`,
    /// tolerance `tol` and energy scale `e_ref`; `None` when RK4 would need
    /// more than `MOST_SUBSTEPS` steps per output interval to be stable.
    pub fn new(
        sys: &Coupled,
        y0: &[f64],
        dt: f64,
        t_end: f64,
        tol: f64,
        e_ref: f64,
        added_mass: f64,
    ) -> Option<Schedule> {
        let n = sys.layout.n;
        let mut eigen = Vec::new();
        let rest = vec![0.0; y0.len()];
        for y in [y0, &rest[..]] {
            let j = sys.jacobian_dense(0.0, y).ok()?;
            eigen.extend(j.complex_eigenvalues().iter().map(|c| (c.re, c.im)));
        }
        if eigen
            .iter()
            .any(|(re, im)| !(re.is_finite() && im.is_finite()))
        {
            return None;
        }
        let stable = |k: usize| {
            let h = dt / k as f64;
            eigen.iter().all(|&(re, im)| {
                if re < 0.0 {
                    rk4_stable(re, im, h, STABILITY_MARGIN)
                } else {
                    // growth that is the model's own (the linearisation
                    // away from rest): resolved, not damped
                    (re * re + im * im).sqrt() * h <= 0.5
                }
            })
        };
        let k_min = (0..)
            .map(|j| 1usize << j)
            .take_while(|&k| k <= MOST_SUBSTEPS)
            .find(|&k| stable(k))?;
        // the modes of the beam carrying the transmission's added mass at
        // rest, M = I + m u u^T, K = Omega^2, damped by D's Rayleigh quotient
        let u = nalgebra::DVector::from_column_slice(&sys.u);
        let mass = nalgebra::DMatrix::identity(n, n) + &u * u.transpose() * added_mass.max(0.0);
        let l = mass.clone().cholesky()?.l();
        let linv = l.try_inverse()?;
        let w2 =
            nalgebra::DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(&sys.omega2));
        let c = &linv * w2 * linv.transpose();
        let eig = nalgebra::SymmetricEigen::new((&c + c.transpose()) * 0.5);
        let mut modes = Vec::with_capacity(n);
        for j in 0..n {
            let phi = linv.transpose() * eig.eigenvectors.column(j);
            let w2j = eig.eigenvalues[j].max(0.0);
            let d: f64 = (0..n).map(|k| phi[k] * phi[k] * sys.damp[k]).sum();
            let disc = w2j - 0.25 * d * d;
            let lambda = if disc > 0.0 {
                (-0.5 * d, disc.sqrt())
            } else {
                (-0.5 * d + (-disc).sqrt(), 0.0)
            };
            // projection rows: q = phi^T M eta
            let row = (mass.transpose() * &phi)
                .iter()
                .copied()
                .collect::<Vec<f64>>();
            modes.push(Mode {
                row,
                omega2: w2j,
                share: phi.dot(&u).abs() * std::f64::consts::SQRT_2 / w2j.sqrt().max(1e-300),
                lambda,
            });
        }
        let flex: f64 = (0..n).map(|k| sys.u[k] * sys.u[k] / sys.omega2[k]).sum();
        let w_ref = (2.0 * e_ref * flex).sqrt();
        let budget_energy = 0.5 * tol * e_ref;
        let budget_w = 100.0 * tol * w_ref;
        let mut levels = Vec::new();
        let mut energy = Vec::new();
        let mut phase = Vec::new();
        let mut k = k_min;
        while k <= MOST_REFINED && levels.len() < 8 {
            let h = dt / k as f64;
            let steps_left = t_end / h;
            let (mut e_row, mut p_row) = (Vec::with_capacity(n), Vec::with_capacity(n));
            for m in &modes {
                let (re, im) = m.lambda;
                let (rr, ri) = rk4_factor(re * h, im * h);
                let exact = (re * h).exp();
                let (er, ei) = (exact * (im * h).cos(), exact * (im * h).sin());
                let decay = 1.0 - (2.0 * re * h).exp();
                let life_e = if decay > 0.0 {
                    (1.0 / decay).min(steps_left)
                } else {
                    steps_left
                };
                e_row.push((rr * rr + ri * ri - exact * exact).abs() * life_e);
                let life_p = if re < 0.0 {
                    (1.0 / (std::f64::consts::E * -re * h)).min(steps_left)
                } else {
                    steps_left
                };
                p_row.push(((rr - er).powi(2) + (ri - ei).powi(2)).sqrt() * life_p);
            }
            levels.push(k);
            energy.push(e_row);
            phase.push(p_row);
            k *= 2;
        }
        // the modes whose error matters at the coarsest level even at the
        // largest energy the run can hold; the others need no watching
        let e_max = 2.0 * e_ref;
        let watched: Vec<usize> = (0..n)
            .filter(|&j| {
                let m = &modes[j];
                e_max * energy[0][j] > 1e-3 * budget_energy
                    || m.share * e_max.sqrt() * phase[0][j] > 1e-3 * budget_w
            })
            .collect();
        Some(Schedule {
            levels,
            energy,
            phase,
            modes,
            watched,
            n,
            budget_energy,
            budget_w,
        })
    }

    /// Steps for the next output interval from state `y`.
    pub fn substeps(&self, y: &[f64]) -> usize {
        let n = self.n;
        let (eta, nu) = (&y[..n], &y[n..2 * n]);
        let mut e = [0.0; 64];
        let mut a = [0.0; 64];
        let watched = &self.watched[..self.watched.len().min(e.len())];
        for (i, &j) in watched.iter().enumerate() {
            let m = &self.modes[j];
            let (mut q, mut qd) = (0.0, 0.0);
            for k in 0..n {
                q += m.row[k] * eta[k];
                qd += m.row[k] * nu[k];
            }
            e[i] = 0.5 * (qd * qd + m.omega2 * q * q);
            a[i] = m.share * e[i].sqrt();
        }
        for (l, &k) in self.levels.iter().enumerate() {
            let (er, pr) = (&self.energy[l], &self.phase[l]);
            let mut de = 0.0;
            let mut dw = 0.0;
            for (i, &j) in watched.iter().enumerate() {
                de += e[i] * er[j];
                dw += a[i] * pr[j];
            }
            if de <= self.budget_energy && dw <= self.budget_w {
                return k;
            }
        }
        *self.levels.last().expect("a schedule has levels")
    }
}

/// A mode of the beam with the transmission's added mass at rest.
#[derive(Debug, Clone)]
struct Mode {
    /// phi^T M: the mode's coordinate from the beam's.
    row: Vec<f64>,
    omega2: f64,
    /// |phi . u| sqrt(2) / omega: its w_a amplitude per sqrt(J).
    share: f64,
    /// Its damped eigenvalue (re, im).
    lambda: (f64, f64),
}

/// RK4's amplification factor R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24.
fn rk4_factor(x: f64, y: f64) -> (f64, f64) {
    let (mut pr, mut pi) = (1.0, 0.0);
    let (mut sr, mut si) = (1.0, 0.0);
    for k in 1..=4 {
        let (nr, ni) = (pr * x - pi * y, pr * y + pi * x);
        pr = nr / k as f64;
        pi = ni / k as f64;
        sr += pr;
        si += pi;
    }
    (sr, si)
}
