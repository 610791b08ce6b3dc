//! The coupled beam-dyad-generator system as a first-order ODE in the
//! beam's modal coordinates.
//!
//! The dyad's coordinates are eliminated exactly: given the attachment
//! displacement `w_a` and the imposed arm length, the pose follows in closed
//! form, and the dyad's inertia, velocity forces and electric torque reduce
//! (by d'Alembert's principle with virtual motions `delta phi = g delta w_a`)
//! to one added mass `m = g^T M_d g` and one force at the attachment
//! coordinate. In the bare beam's mass-normalised modes `eta` the equations are
//!
//! ```text
//! eta'' + D eta' + Omega^2 eta = u f_a(w, w', w'', I, t) + f_g,    w = u . eta,
//! ```
//!
//! with `u` the modes' values at the attachment node. The whole nonlinearity
//! enters through four linear functionals of the state (`w`, `w'`, the beam's
//! own attachment acceleration `p`, the current), so the Rosenbrock matrix is
//! block-diagonal plus rank two and is solved in O(n) per stage.
//!
//! State layout: `[eta (n), nu = eta' (n), I (if inductive), D_s, D_j, W_a]`;
//! the last three are the energy-audit quadratures (structural loss, Joule
//! loss, actuator work), integrated with the same method.

use super::integrator::{OutsideDomain, StiffSystem};
use crate::control::{ArmState, Controller};
use crate::model::dyad::{Dyad, GeometryError, Pose};
use crate::model::generator::{Circuit, Generator};

/// The four linear functionals through which the nonlinearity acts.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Probe {
    /// Attachment displacement w_a, m.
    pub w: f64,
    /// Its rate, m/s.
    pub wd: f64,
    /// The attachment acceleration the beam would have without the dyad, m/s^2.
    pub p: f64,
    /// Armature current (inductive circuit only), A.
    pub i: f64,
}

impl Probe {
    fn get(&self, k: usize) -> f64 {
        [self.w, self.wd, self.p, self.i][k]
    }
    fn set(&mut self, k: usize, v: f64) {
        match k {
            0 => self.w = v,
            1 => self.wd = v,
            2 => self.p = v,
            _ => self.i = v,
        }
    }
}

/// What the dyad and generator do at one instant.
#[derive(Debug, Clone, Copy)]
pub struct Interaction {
    /// Force of the dyad on the beam at the attachment coordinate, N.
    pub force: f64,
    /// dI/dt, A/s (zero unless inductive).
    pub current_rate: f64,
    /// Joule power in R_t + R, W.
    pub joule_power: f64,
    /// Power the arm-length actuator puts in, W.
    pub actuator_power: f64,
    /// Armature current, A.
    pub current: f64,
    /// Attachment acceleration w_a'', m/s^2.
    pub w_ddot: f64,
    /// Effective mass of the dyad (and rotor) at the attachment, g^T M_d g, kg.
    pub added_mass: f64,
    /// d force / d p and d(actuator power) / d p: the outputs are affine in p.
    pub d_dp: [f64; 2],
    /// Joint rates, rad/s.
    pub phi_dot: [f64; 2],
    /// Pose of the dyad.
    pub pose: Pose,
    /// Kinetic energy of the arms and rotor, J.
    pub kinetic: f64,
    /// Potential energy of the arms under gravity, J.
    pub potential: f64,
}

/// The dyad and circuit as the output grid records them.
#[derive(Debug, Clone, Copy)]
pub struct Observation {
    pub pose: Pose,
    /// Armature current, A.
    pub current: f64,
    /// Kinetic energy of the arms and rotor, J.
    pub kinetic: f64,
    /// Potential energy of the arms under gravity, J.
    pub potential: f64,
}

/// Indices of the parts of the state vector.
#[derive(Debug, Clone, Copy)]
pub struct Layout {
    /// Number of beam modes.
    pub n: usize,
    /// Index of the current, if it is a state.
    pub current: Option<usize>,
    /// Index of the first quadrature (D_s; then D_j, W_a).
    pub audit: usize,
    /// Total number of states.
    pub len: usize,
}

/// The coupled system, ready to integrate.
pub struct Coupled {
    pub layout: Layout,
    /// omega_k^2, 1/s^2.
    pub omega2: Vec<f64>,
    /// Modal damping 2 zeta_k omega_k, 1/s.
    pub damp: Vec<f64>,
    /// Mode values at the attachment w coordinate.
    pub u: Vec<f64>,
    /// Modal gravity load (zero without gravity).
    pub fg: Vec<f64>,
    /// u . f_g, the weight's share of p, m/s^2.
    p_gravity: f64,
    /// sum u_k^2 = (M^-1)_aa, 1/kg.
    pub s: f64,
    pub dyad: Dyad,
    pub generator: Generator,
    /// x of the attachment node, m.
    pub x_a: f64,
    /// m/s^2
    pub gravity: f64,
    pub controller: Box<dyn Controller>,
    scale: Vec<f64>,
    jac: JacobianParts,
}

/// The prepared Rosenbrock matrix: W0 = sigma I - A (modal blocks) and the
/// rank-two correction of the Woodbury identity.
#[derive(Debug, Clone)]
struct JacobianParts {
    sigma: f64,
    /// d(force, I', P_j, P_a)/d(w, w', p, I)
    dz: [[f64; 4]; 4],
    /// W0^-1 B, one column per coupling input (force, current rate).
    ycols: [Vec<f64>; 2],
    /// (I - G C W0^-1 B)^-1, nb x nb.
    s_inv: [[f64; 2]; 2],
    /// 2 D nu at the linearisation point (the structural-loss gradient).
    nu: Vec<f64>,
    /// Per mode, the inverse of the 2x2 block [[s, -1], [w^2, s + d]].
    blocks: Vec<[f64; 4]>,
    /// C W0^-1 B: the functionals of each correction column.
    cy: [[f64; 2]; 4],
    /// (2 D nu) . (nu part of W0^-1 B, first column).
    nu_y: f64,
    nb: usize,
    nz: usize,
}

impl Coupled {
    /// Assemble the system from its parts. `scale` is the absolute error
    /// allowance per state.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        omega: &[f64],
        damp: Vec<f64>,
        u: Vec<f64>,
        fg: Vec<f64>,
        dyad: Dyad,
        generator: Generator,
        x_a: f64,
        gravity: f64,
        controller: Box<dyn Controller>,
    ) -> Coupled {
        let n = omega.len();
        let current = (generator.circuit == Circuit::Inductive).then_some(2 * n);
        let audit = 2 * n + usize::from(current.is_some());
        let layout = Layout {
            n,
            current,
            audit,
            len: audit + 3,
        };
        let s = u.iter().map(|v| v * v).sum();
        let nb = 1 + usize::from(current.is_some());
        let nz = 3 + usize::from(current.is_some());
        let p_gravity = u.iter().zip(&fg).map(|(a, b)| a * b).sum();
        Coupled {
            p_gravity,
            layout,
            omega2: omega.iter().map(|w| w * w).collect(),
            damp,
            u,
            fg,
            s,
            dyad,
            generator,
            x_a,
            gravity,
            controller,
            scale: vec![1.0; layout.len],
            jac: JacobianParts {
                sigma: 0.0,
                dz: [[0.0; 4]; 4],
                ycols: [vec![0.0; layout.len], vec![0.0; layout.len]],
                s_inv: [[0.0; 2]; 2],
                nu: vec![0.0; n],
                blocks: vec![[0.0; 4]; n],
                cy: [[0.0; 2]; 4],
                nu_y: 0.0,
                nb,
                nz,
            },
        }
    }

    /// Set the absolute error allowance of every state.
    pub fn set_error_scale(&mut self, scale: Vec<f64>) {
        assert_eq!(scale.len(), self.layout.len);
        self.scale = scale;
    }

    /// The four functionals of a state.
    pub fn probe(&self, y: &[f64]) -> Probe {
        let mut pr = self.probe_linear(y);
        pr.p += self.p_gravity;
        pr
    }

    /// The linear part of the functionals (without the constant weight
    /// term), for increments such as dense-output coefficients.
    pub fn probe_linear(&self, v: &[f64]) -> Probe {
        let n = self.layout.n;
        let (eta, nu) = (&v[..n], &v[n..2 * n]);
        let mut pr = Probe::default();
        for k in 0..n {
            let (e, w, u) = (eta[k], nu[k], self.u[k]);
            pr.w += u * e;
            pr.wd += u * w;
            pr.p -= u * (self.damp[k] * w + self.omega2[k] * e);
        }
        if let Some(ic) = self.layout.current {
            pr.i = v[ic];
        }
        pr
    }

    /// d(force, I', P_j, P_a)/d(w, w', p, I): central differences in w, w'
    /// and I; exact in p, in which every output is affine.
    pub fn interaction_gradient(
        &self,
        pr: &Probe,
        arm: &ArmState,
    ) -> Result<[[f64; 4]; 4], OutsideDomain> {
        let typical = [
            pr.w.abs().max(1e-6),
            pr.wd.abs().max(1e-5),
            pr.p.abs().max(1e-4),
            pr.i.abs().max(1e-6),
        ];
        let mut dz = [[0.0; 4]; 4];
        let base = self.interact(pr, arm).map_err(|_| OutsideDomain)?;
        dz[0][2] = base.d_dp[0];
        dz[3][2] = base.d_dp[1];
        for k in (0..self.jac.nz).filter(|&k| k != 2) {
            let h = 6.0e-6 * typical[k];
            let mut a = *pr;
            let mut b = *pr;
            a.set(k, pr.get(k) + h);
            b.set(k, pr.get(k) - h);
            let oa = self.outputs(&a, arm)?;
            let ob = self.outputs(&b, arm)?;
            for r in 0..4 {
                dz[r][k] = (oa[r] - ob[r]) / (2.0 * h);
            }
        }
        Ok(dz)
    }

    /// The dense Jacobian of the mechanical and electrical states
    /// `(eta, nu, I)` at `y` (used by the linear modal analysis).
    pub fn jacobian_dense(
        &self,
        t: f64,
        y: &[f64],
    ) -> Result<nalgebra::DMatrix<f64>, OutsideDomain> {
        let n = self.layout.n;
        let ny = 2 * n + usize::from(self.layout.current.is_some());
        let pr = self.probe(y);
        let dz = self.interaction_gradient(&pr, &self.controller.arm(t))?;
        let mut j = nalgebra::DMatrix::<f64>::zeros(ny, ny);
        // d(functional)/d(state) rows: w, wd, p, I
        let mut c = nalgebra::DMatrix::<f64>::zeros(4, ny);
        for k in 0..n {
            c[(0, k)] = self.u[k];
            c[(1, n + k)] = self.u[k];
            c[(2, k)] = -self.u[k] * self.omega2[k];
            c[(2, n + k)] = -self.u[k] * self.damp[k];
        }
        if let Some(ic) = self.layout.current {
            c[(3, ic)] = 1.0;
        }
        for k in 0..n {
            j[(k, n + k)] = 1.0;
            j[(n + k, k)] -= self.omega2[k];
            j[(n + k, n + k)] -= self.damp[k];
            for col in 0..ny {
                let mut g = 0.0;
                for z in 0..4 {
                    g += dz[0][z] * c[(z, col)];
                }
                j[(n + k, col)] += self.u[k] * g;
            }
        }
        if let Some(ic) = self.layout.current {
            for col in 0..ny {
                let mut g = 0.0;
                for z in 0..4 {
                    g += dz[1][z] * c[(z, col)];
                }
                j[(ic, col)] += g;
            }
        }
        Ok(j)
    }

    /// The dyad and generator at one instant.
    pub fn interact(&self, pr: &Probe, arm: &ArmState) -> Result<Interaction, GeometryError> {
        let dyad = &self.dyad;
        let gen = &self.generator;
        let pose = dyad.pose([self.x_a, pr.w], arm.l2)?;
        let rates = dyad.rates(&pose, pr.wd, arm.l2_dot, arm.l2_ddot);
        let md = dyad.mass_matrix(&pose, gen.joint, gen.rotor_inertia);
        let cv = dyad.velocity_forces(&pose, rates.phi_dot);
        let gv = if self.gravity != 0.0 {
            dyad.gravity_forces(&pose, self.gravity)
        } else {
            [0.0; 2]
        };
        let (current, current_rate) = self.current(pr, gen.omega(rates.phi_dot));
        let q = gen.joint_torque(current);
        let mv = |v: [f64; 2]| {
            [
                md[0][0] * v[0] + md[0][1] * v[1],
                md[1][0] * v[0] + md[1][1] * v[1],
            ]
        };
        let g = rates.g;
        let mg = mv(g);
        let added_mass = g[0] * mg[0] + g[1] * mg[1];
        let mgam = mv(rates.gamma);
        let x0 = [
            mgam[0] + cv[0] + gv[0] - q[0],
            mgam[1] + cv[1] + gv[1] - q[1],
        ];
        let f = -(g[0] * x0[0] + g[1] * x0[1]);
        let w_ddot = (pr.p + self.s * f) / (1.0 + added_mass * self.s);
        let force = f - added_mass * w_ddot;
        let x = [x0[0] + mg[0] * w_ddot, x0[1] + mg[1] * w_ddot];
        let dwdd_dp = 1.0 / (1.0 + added_mass * self.s);
        let (actuator_power, dpa_dp) = if arm.l2_dot != 0.0 {
            (
                dyad.length_force(&pose, &rates, x) * arm.l2_dot,
                dyad.length_force(&pose, &rates, mg) * arm.l2_dot * dwdd_dp,
            )
        } else {
            (0.0, 0.0)
        };
        let pd = rates.phi_dot;
        let mpd = mv(pd);
        Ok(Interaction {
            force,
            current_rate,
            joule_power: gen.joule_power(current),
            actuator_power,
            current,
            w_ddot,
            added_mass,
            d_dp: [-added_mass * dwdd_dp, dpa_dp],
            phi_dot: pd,
            pose,
            kinetic: 0.5 * (pd[0] * mpd[0] + pd[1] * mpd[1]),
            potential: if self.gravity != 0.0 {
                dyad.potential(&pose, self.gravity)
            } else {
                0.0
            },
        })
    }

    /// The armature current and its rate at rotor rate `omega`.
    fn current(&self, pr: &Probe, omega: f64) -> (f64, f64) {
        let gen = &self.generator;
        match gen.circuit {
            Circuit::Inductive => (pr.i, gen.current_rate(pr.i, omega)),
            _ => (gen.algebraic_current(omega), 0.0),
        }
    }

    /// What the output grid records of the dyad and circuit: a lighter
    /// [`Coupled::interact`] without the accelerations and forces.
    pub fn observe(&self, pr: &Probe, arm: &ArmState) -> Result<Observation, GeometryError> {
        let dyad = &self.dyad;
        let gen = &self.generator;
        let pose = dyad.pose([self.x_a, pr.w], arm.l2)?;
        let pd = dyad.joint_rates(&pose, pr.wd, arm.l2_dot);
        let md = dyad.mass_matrix(&pose, gen.joint, gen.rotor_inertia);
        let (current, _) = self.current(pr, gen.omega(pd));
        let kinetic = 0.5
            * (md[0][0] * pd[0] * pd[0]
                + 2.0 * md[0][1] * pd[0] * pd[1]
                + md[1][1] * pd[1] * pd[1]);
        Ok(Observation {
            pose,
            current,
            kinetic,
            potential: if self.gravity != 0.0 {
                dyad.potential(&pose, self.gravity)
            } else {
                0.0
            },
        })
    }

    fn outputs(&self, pr: &Probe, arm: &ArmState) -> Result<[f64; 4], OutsideDomain> {
        let it = self.interact(pr, arm).map_err(|_| OutsideDomain)?;
        Ok([it.force, it.current_rate, it.joule_power, it.actuator_power])
    }

    /// Beam energy `q'^T M q' / 2 + q^T K q / 2` of a state, J.
    pub fn beam_energy(&self, y: &[f64]) -> f64 {
        let n = self.layout.n;
        (0..n)
            .map(|k| 0.5 * (y[n + k] * y[n + k] + self.omega2[k] * y[k] * y[k]))
            .sum()
    }

    /// Potential of the beam's weight, `-f_g . eta`, J.
    pub fn beam_weight_potential(&self, y: &[f64]) -> f64 {
        -(0..self.layout.n).map(|k| self.fg[k] * y[k]).sum::<f64>()
    }
}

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
        // the beam's own accelerations and the four functionals in one pass
        let mut pr = Probe::default();
        let mut ps = 0.0;
        for k in 0..n {
            let (e, v, u) = (eta[k], nu[k], self.u[k]);
            let acc = self.fg[k] - self.damp[k] * v - self.omega2[k] * e;
            d_eta[k] = v;
            d_nu[k] = acc;
            pr.w += u * e;
            pr.wd += u * v;
            pr.p += u * acc;
            ps += self.damp[k] * v * v;
        }
        if let Some(ic) = self.layout.current {
            pr.i = y[ic];
        }
        let arm = self.controller.arm(t);
        let [force, di, pj, pa] = self.outputs(&pr, &arm)?;
        for (a, u) in d_nu.iter_mut().zip(&self.u) {
            *a += u * force;
        }
        if let Some(ic) = self.layout.current {
            dy[ic] = di;
        }
        let a = self.layout.audit;
        dy[a] = ps;
        dy[a + 1] = pj;
        dy[a + 2] = pa;
        Ok(())
    }

    fn prepare(
        &mut self,
        t: f64,
        y: &[f64],
        sigma: f64,
        dfdt: &mut [f64],
    ) -> Result<(), OutsideDomain> {
        let n = self.layout.n;
        let pr = self.probe(y);
        let arm = self.controller.arm(t);
        let nz = self.jac.nz;
        let nb = self.jac.nb;
        let dz = self.interaction_gradient(&pr, &arm)?;
        // time derivative through the imposed arm motion
        dfdt.iter_mut().for_each(|v| *v = 0.0);
        let ht = 1.0e-7;
        if self.controller.is_moving(t + ht) {
            let o0 = self.outputs(&pr, &arm)?;
            let o1 = self.outputs(&pr, &self.controller.arm(t + ht))?;
            let dt: [f64; 4] = std::array::from_fn(|r| (o1[r] - o0[r]) / ht);
            for k in 0..n {
                dfdt[n + k] = self.u[k] * dt[0];
            }
            if let Some(ic) = self.layout.current {
                dfdt[ic] = dt[1];
            }
            let a = self.layout.audit;
            dfdt[a + 1] = dt[2];
            dfdt[a + 2] = dt[3];
        }
        // W0^-1 B
        let jac = &mut self.jac;
        jac.sigma = sigma;
        jac.dz = dz;
        // 2 D nu: the gradient of the structural loss rate sum d nu^2
        for k in 0..n {
            jac.nu[k] = 2.0 * self.damp[k] * y[n + k];
        }
        for col in jac.ycols.iter_mut() {
            col.iter_mut().for_each(|v| *v = 0.0);
        }
        let mut cy = [[0.0; 2]; 4];
        for k in 0..n {
            let det = sigma * (sigma + self.damp[k]) + self.omega2[k];
            jac.blocks[k] = [
                (sigma + self.damp[k]) / det,
                1.0 / det,
                -self.omega2[k] / det,
                sigma / det,
            ];
            let xe = self.u[k] / det;
            let xn = sigma * self.u[k] / det;
            jac.ycols[0][k] = xe;
            jac.ycols[0][n + k] = xn;
            let u = self.u[k];
            cy[0][0] += u * xe;
            cy[1][0] += u * xn;
            cy[2][0] += u * (-self.damp[k] * xn - self.omega2[k] * xe);
        }
        if let Some(ic) = self.layout.current {
            jac.ycols[1][ic] = 1.0 / sigma;
            cy[3][1] = 1.0 / sigma;
        }
        jac.cy = cy;
        jac.nu_y = (0..n).map(|k| jac.nu[k] * jac.ycols[0][n + k]).sum();
        // S = I - G (C Y), G = dz rows of the coupling inputs
        let mut smat = [[0.0; 2]; 2];
        for r in 0..nb {
            for c in 0..nb {
                let mut acc = if r == c { 1.0 } else { 0.0 };
                for k in 0..nz {
                    acc -= dz[r][k] * cy[k][c];
                }
                smat[r][c] = acc;
            }
        }
        jac.s_inv = if nb == 1 {
            [[1.0 / smat[0][0], 0.0], [0.0, 0.0]]
        } else {
            let det = smat[0][0] * smat[1][1] - smat[0][1] * smat[1][0];
            [
                [smat[1][1] / det, -smat[0][1] / det],
                [-smat[1][0] / det, smat[0][0] / det],
            ]
        };
        if jac.s_inv.iter().flatten().all(|v| v.is_finite()) {
            Ok(())
        } else {
            Err(OutsideDomain)
        }
    }

    fn solve(&self, x: &mut [f64]) {
        let n = self.layout.n;
        let jac = &self.jac;
        let sigma = jac.sigma;
        // x0 = W0^-1 x blockwise per mode, with C x0 and the structural-loss gradient
        let mut cx = [0.0; 4];
        let mut ds = 0.0;
        for k in 0..n {
            let [a, b, c, d] = jac.blocks[k];
            let (be, bn) = (x[k], x[n + k]);
            let xe = a * be + b * bn;
            let xn = c * be + d * bn;
            x[k] = xe;
            x[n + k] = xn;
            let u = self.u[k];
            cx[0] += u * xe;
            cx[1] += u * xn;
            cx[2] -= u * (self.damp[k] * xn + self.omega2[k] * xe);
            ds += jac.nu[k] * xn;
        }
        if let Some(ic) = self.layout.current {
            x[ic] /= sigma;
            cx[3] = x[ic];
        }
        // Woodbury correction: x += Y S^-1 G C x0
        let mut v = [0.0; 2];
        for (r, vr) in v.iter_mut().enumerate().take(jac.nb) {
            for k in 0..jac.nz {
                *vr += jac.dz[r][k] * cx[k];
            }
        }
        let corr = [
            jac.s_inv[0][0] * v[0] + jac.s_inv[0][1] * v[1],
            jac.s_inv[1][0] * v[0] + jac.s_inv[1][1] * v[1],
        ];
        let y0 = &jac.ycols[0];
        for i in 0..2 * n {
            x[i] += y0[i] * corr[0];
        }
        if let Some(ic) = self.layout.current {
            x[ic] += corr[1] / sigma;
        }
        // the quadratures: sigma x_Q - grad P . x_y = b_Q, with C x = C x0 + (C Y) corr
        let mut cz = cx;
        for (z, row) in cz.iter_mut().zip(&jac.cy) {
            *z += row[0] * corr[0] + row[1] * corr[1];
        }
        ds += jac.nu_y * corr[0];
        let a = self.layout.audit;
        x[a] = (x[a] + ds) / sigma;
        for q in 0..2 {
            let mut g = 0.0;
            for k in 0..jac.nz {
                g += jac.dz[2 + q][k] * cz[k];
            }
            x[a + 1 + q] = (x[a + 1 + q] + g) / sigma;
        }
    }

    fn error_scale(&self) -> &[f64] {
        &self.scale
    }
}
