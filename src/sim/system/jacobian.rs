//! The Rosenbrock matrix of the coupled system: block-diagonal modal parts
//! plus a rank-one-to-three coupling, prepared once per step and solved in
//! O(n) per stage through the Woodbury identity; and its dense form.

use super::{Coupled, NOUT, NZ};
use crate::sim::integrator::OutsideDomain;

/// The prepared Rosenbrock matrix: W0 = sigma I - A (modal blocks and the
/// electrical states' diagonal) and the low-rank correction of the Woodbury
/// identity.
#[derive(Debug, Clone)]
pub(super) struct JacobianParts {
    sigma: f64,
    /// d(outputs)/d(functionals): rows force, electrical rates, P_j, P_a, P_f;
    /// columns w, w', p, electrical states.
    dz: [[f64; NZ]; NOUT],
    /// The modal part of W0^-1 B for the force column (the electrical
    /// columns are unit vectors / sigma).
    ycol: Vec<f64>,
    /// (I - G C W0^-1 B)^-1, nb x nb (padded to 3 x 3).
    s_inv: [[f64; 3]; 3],
    /// 2 D nu at the linearisation point (the structural-loss gradient).
    nu: Vec<f64>,
    /// f(t) u_e: the excitation power's gradient in nu.
    fe: Vec<f64>,
    /// Per mode, the inverse of the 2x2 block [[s, -1], [w^2, s + d]].
    blocks: Vec<[f64; 4]>,
    /// C W0^-1 B: the functionals of each correction column.
    cy: [[f64; 3]; NZ],
    /// (2 D nu) . (nu part of the force column).
    nu_y: f64,
    /// (f u_e) . (nu part of the force column).
    fe_y: f64,
    /// Number of coupling columns: the force and the electrical rates.
    nb: usize,
    /// Number of functionals.
    pub(super) nz: usize,
}

impl JacobianParts {
    /// Zeroed parts for `n` modes, `nb` coupling columns and `nz` functionals.
    pub(super) fn new(n: usize, nb: usize, nz: usize) -> JacobianParts {
        JacobianParts {
            sigma: 0.0,
            dz: [[0.0; NZ]; NOUT],
            ycol: vec![0.0; 2 * n],
            s_inv: [[0.0; 3]; 3],
            nu: vec![0.0; n],
            fe: vec![0.0; n],
            blocks: vec![[0.0; 4]; n],
            cy: [[0.0; 3]; NZ],
            nu_y: 0.0,
            fe_y: 0.0,
            nb,
            nz,
        }
    }
}

impl Coupled {
    /// The dense Jacobian of the mechanical and electrical states
    /// `(eta, nu, I, q_c)` at `y` (used by the linear modal analysis).
    pub fn jacobian_dense(
        &self,
        t: f64,
        y: &[f64],
    ) -> Result<nalgebra::DMatrix<f64>, OutsideDomain> {
        let n = self.layout.n;
        let ne = self.layout.electrical;
        let ny = 2 * n + ne;
        let nz = self.jac.nz;
        let pr = self.probe(t, y);
        let dz = self.interaction_gradient(&pr, &self.controller.arm(t))?;
        let mut j = nalgebra::DMatrix::<f64>::zeros(ny, ny);
        // d(functional)/d(state) rows: w, wd, p, electrical states
        let mut c = nalgebra::DMatrix::<f64>::zeros(nz, ny);
        for k in 0..n {
            c[(0, k)] = self.u[k];
            c[(1, n + k)] = self.u[k];
            c[(2, k)] = -self.u[k] * self.omega2[k];
            c[(2, n + k)] = -self.u[k] * self.damp[k];
        }
        for e in 0..ne {
            c[(3 + e, 2 * n + e)] = 1.0;
        }
        let chain =
            |row: usize, col: usize| -> f64 { (0..nz).map(|z| dz[row][z] * c[(z, col)]).sum() };
        for k in 0..n {
            j[(k, n + k)] = 1.0;
            j[(n + k, k)] -= self.omega2[k];
            j[(n + k, n + k)] -= self.damp[k];
            for col in 0..ny {
                j[(n + k, col)] += self.u[k] * chain(0, col);
            }
        }
        for e in 0..ne {
            for col in 0..ny {
                j[(2 * n + e, col)] += chain(1 + e, col);
            }
        }
        Ok(j)
    }

    /// Linearise at `(t, y)` and factor `sigma I - J` for [`Coupled::solve_stage`];
    /// `dfdt` receives the explicit time derivative of the right-hand side.
    pub(super) fn prepare_stage(
        &mut self,
        t: f64,
        y: &[f64],
        sigma: f64,
        dfdt: &mut [f64],
    ) -> Result<(), OutsideDomain> {
        let n = self.layout.n;
        let ne = self.layout.electrical;
        let pr = self.probe(t, y);
        let arm = self.controller.arm(t);
        let nz = self.jac.nz;
        let nb = self.jac.nb;
        let dz = self.interaction_gradient(&pr, &arm)?;
        // explicit time derivative: the imposed arm motion and the force
        dfdt.iter_mut().for_each(|v| *v = 0.0);
        let mut dt = [0.0; NOUT];
        let ht = 1.0e-7;
        if self.controller.is_moving(t + ht) {
            let o0 = self.outputs(&pr, &arm)?;
            let o1 = self.outputs(&pr, &self.controller.arm(t + ht))?;
            for r in 0..NOUT {
                dt[r] = (o1[r] - o0[r]) / ht;
            }
        }
        let a = self.layout.audit;
        if let Some(f) = &self.forcing {
            let fr = f.force_rate(t);
            let dp_dt = f.s_ue * fr;
            for r in 0..NOUT {
                dt[r] += dz[r][2] * dp_dt;
            }
            let mut we = 0.0;
            for k in 0..n {
                dfdt[n + k] = f.ue[k] * fr;
                we += f.ue[k] * y[n + k];
            }
            dfdt[a + 4] = fr * we;
        }
        for k in 0..n {
            dfdt[n + k] += self.u[k] * dt[0];
        }
        for j in 0..ne {
            dfdt[2 * n + j] = dt[1 + j];
        }
        dfdt[a + 1] = dt[3];
        dfdt[a + 2] = dt[4];
        dfdt[a + 3] = dt[5];
        // W0^-1 B
        let fe_now = self.force_at(t);
        let jac = &mut self.jac;
        jac.sigma = sigma;
        jac.dz = dz;
        let nu_now = &y[n..2 * n];
        for ((g, &dk), &v) in jac.nu[..n].iter_mut().zip(&self.damp[..n]).zip(nu_now) {
            // 2 D nu: the gradient of the structural loss rate sum d nu^2
            *g = 2.0 * dk * v;
        }
        match &self.forcing {
            Some(f) => {
                for (g, &ue) in jac.fe[..n].iter_mut().zip(&f.ue[..n]) {
                    *g = ue * fe_now;
                }
            }
            None => jac.fe[..n].iter_mut().for_each(|g| *g = 0.0),
        }
        let mut cy = [[0.0; 3]; NZ];
        let (ycol_e, ycol_n) = jac.ycol.split_at_mut(n);
        let modes = jac.blocks[..n]
            .iter_mut()
            .zip(ycol_e.iter_mut())
            .zip(ycol_n[..n].iter_mut())
            .zip(&self.u[..n])
            .zip(&self.damp[..n])
            .zip(&self.omega2[..n]);
        for (((((blk, ye), yn), &u), &dk), &w2) in modes {
            let det = sigma * (sigma + dk) + w2;
            *blk = [(sigma + dk) / det, 1.0 / det, -w2 / det, sigma / det];
            let xe = u / det;
            let xn = sigma * u / det;
            *ye = xe;
            *yn = xn;
            cy[0][0] += u * xe;
            cy[1][0] += u * xn;
            cy[2][0] += u * (-dk * xn - w2 * xe);
        }
        for j in 0..ne {
            cy[3 + j][1 + j] = 1.0 / sigma;
        }
        jac.cy = cy;
        let yn = &jac.ycol[n..2 * n];
        jac.nu_y = jac.nu[..n].iter().zip(yn).map(|(a, b)| a * b).sum();
        jac.fe_y = jac.fe[..n].iter().zip(yn).map(|(a, b)| a * b).sum();
        // S = I - G (C Y), G = dz rows of the coupling inputs, padded to 3 x 3
        let mut smat = nalgebra::Matrix3::<f64>::identity();
        for r in 0..nb {
            for c in 0..nb {
                for k in 0..nz {
                    smat[(r, c)] -= dz[r][k] * cy[k][c];
                }
            }
        }
        let inv = smat.try_inverse().ok_or(OutsideDomain)?;
        jac.s_inv = std::array::from_fn(|r| std::array::from_fn(|c| inv[(r, c)]));
        if jac.s_inv.iter().flatten().all(|v| v.is_finite()) {
            Ok(())
        } else {
            Err(OutsideDomain)
        }
    }

    /// `x <- (sigma I - J)^-1 x` with the parts [`Coupled::prepare_stage`] left.
    pub(super) fn solve_stage(&self, x: &mut [f64]) {
        let n = self.layout.n;
        let ne = self.layout.electrical;
        let jac = &self.jac;
        let sigma = jac.sigma;
        let (nb, nz) = (jac.nb, jac.nz);
        // x0 = W0^-1 x blockwise per mode, with C x0 and the quadratures' gradients
        let mut cx = [0.0; NZ];
        let mut ds = 0.0;
        let mut dw = 0.0;
        {
            // zipped slices of one length: no bounds checks in the loop
            let (xe_all, rest) = x.split_at_mut(n);
            let xn_all = &mut rest[..n];
            let modes = xe_all
                .iter_mut()
                .zip(xn_all.iter_mut())
                .zip(&jac.blocks[..n])
                .zip(&self.u[..n])
                .zip(&self.damp[..n])
                .zip(&self.omega2[..n])
                .zip(&jac.nu[..n]);
            for ((((((pe, pn), blk), &u), &dk), &w2), &nuk) in modes {
                let [a, b, c, d] = *blk;
                let (be, bn) = (*pe, *pn);
                let xe = a * be + b * bn;
                let xn = c * be + d * bn;
                *pe = xe;
                *pn = xn;
                cx[0] += u * xe;
                cx[1] += u * xn;
                cx[2] -= u * (dk * xn + w2 * xe);
                ds += nuk * xn;
            }
            if self.forcing.is_some() {
                for (fk, xn) in jac.fe[..n].iter().zip(xn_all.iter()) {
                    dw += fk * xn;
                }
            }
        }
        for j in 0..ne {
            x[2 * n + j] /= sigma;
            cx[3 + j] = x[2 * n + j];
        }
        // Woodbury correction: x += Y S^-1 G C x0
        let mut v = [0.0; 3];
        for (r, vr) in v.iter_mut().enumerate().take(nb) {
            for k in 0..nz {
                *vr += jac.dz[r][k] * cx[k];
            }
        }
        let corr: [f64; 3] = std::array::from_fn(|r| {
            jac.s_inv[r][0] * v[0] + jac.s_inv[r][1] * v[1] + jac.s_inv[r][2] * v[2]
        });
        for (xi, yi) in x[..2 * n].iter_mut().zip(&jac.ycol[..2 * n]) {
            *xi += yi * corr[0];
        }
        for j in 0..ne {
            x[2 * n + j] += corr[1 + j] / sigma;
        }
        // the quadratures: sigma x_Q - grad P . x_y = b_Q, with C x = C x0 + (C Y) corr
        let mut cz = cx;
        for (z, row) in cz.iter_mut().zip(&jac.cy) {
            *z += row[0] * corr[0] + row[1] * corr[1] + row[2] * corr[2];
        }
        ds += jac.nu_y * corr[0];
        dw += jac.fe_y * corr[0];
        let a = self.layout.audit;
        x[a] = (x[a] + ds) / sigma;
        for q in 0..3 {
            let mut g = 0.0;
            for k in 0..nz {
                g += jac.dz[3 + q][k] * cz[k];
            }
            x[a + 1 + q] = (x[a + 1 + q] + g) / sigma;
        }
        x[a + 4] = (x[a + 4] + dw) / sigma;
    }
}
