//! The coupled system as the integrator sees it: the right-hand side in one
//! pass over the modes; the Rosenbrock stages are those of `jacobian`.

use super::{Coupled, Probe};
use crate::sim::integrator::{OutsideDomain, StiffSystem};

impl StiffSystem for Coupled {
    fn len(&self) -> usize {
        self.layout.len
    }

    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), OutsideDomain> {
        let n = self.layout.n;
        let (eta, rest) = y.split_at(n);
        let nu = &rest[..n];
        let (d_eta, d_rest) = dy.split_at_mut(n);
        let d_nu = &mut d_rest[..n];
        let fe = self.force_at(t);
        // the beam's own accelerations and the functionals in one pass
        let mut pr = Probe::default();
        let mut ps = 0.0;
        let mut we = 0.0;
        d_eta.copy_from_slice(nu);
        let modes = eta
            .iter()
            .zip(nu)
            .zip(d_nu.iter_mut())
            .zip(&self.u[..n])
            .zip(&self.fg[..n])
            .zip(&self.damp[..n])
            .zip(&self.omega2[..n]);
        match &self.forcing {
            None => {
                for ((((((&e, &v), an), &u), &g), &dk), &w2) in modes {
                    let acc = g - dk * v - w2 * e;
                    *an = acc;
                    pr.w += u * e;
                    pr.wd += u * v;
                    pr.p += u * acc;
                    ps += dk * v * v;
                }
            }
            Some(f) => {
                for (((((((&e, &v), an), &u), &g), &dk), &w2), &ue) in modes.zip(&f.ue[..n]) {
                    let mut acc = g - dk * v - w2 * e;
                    acc += ue * fe;
                    we += ue * v;
                    *an = acc;
                    pr.w += u * e;
                    pr.wd += u * v;
                    pr.p += u * acc;
                    ps += dk * v * v;
                }
            }
        }
        let ne = self.layout.electrical;
        for j in 0..ne {
            pr.e[j] = y[2 * n + j];
        }
        let arm = self.controller.arm(t);
        let out = self.outputs(&pr, &arm)?;
        for (a, u) in d_nu.iter_mut().zip(&self.u) {
            *a += u * out[0];
        }
        for j in 0..ne {
            dy[2 * n + j] = out[1 + j];
        }
        let a = self.layout.audit;
        dy[a] = ps;
        dy[a + 1] = out[3];
        dy[a + 2] = out[4];
        dy[a + 3] = out[5];
        dy[a + 4] = fe * we;
        Ok(())
    }

    fn prepare(
        &mut self,
        t: f64,
        y: &[f64],
        sigma: f64,
        dfdt: &mut [f64],
    ) -> Result<(), OutsideDomain> {
        self.prepare_stage(t, y, sigma, dfdt)
    }

    fn solve(&self, x: &mut [f64]) {
        self.solve_stage(x)
    }

    fn error_scale(&self) -> &[f64] {
        &self.scale
    }

    /// The friction and excitation quadratures stay zero when those are
    /// off; leaving them out keeps the step sequence of a model without
    /// them exactly as it was before they existed. A reduced beam counts
    /// the full model's left-out modal states as states without error, so
    /// that it takes the full model's steps (its own few states alone made
    /// the RMS norm larger, and its runs 8 to 19 % longer).
    fn error_states(&self) -> usize {
        self.layout.len + self.truncated_states
            - usize::from(!self.friction.is_active())
            - usize::from(self.forcing.is_none())
    }
}
