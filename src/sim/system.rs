//! The coupled beam-transmission-generator system as a first-order ODE in
//! the beam's modal coordinates.
//!
//! The transmission's coordinates are eliminated exactly: given the
//! attachment displacement `w_a` and the imposed arm length, the dyad's pose
//! follows in closed form (the gear's shaft angle is `G w_a`), and its
//! inertia, velocity forces, electric and friction torques reduce (by
//! d'Alembert's principle with virtual motions `delta phi = g delta w_a`) to
//! one added mass `m = g^T M_d g` and one force at the attachment coordinate.
//! In the bare beam's mass-normalised modes `eta` the equations are
//!
//! ```text
//! eta'' + D eta' + Omega^2 eta = u f_a(w, w', w'', e, t) + f_g + u_e f(t),    w = u . eta,
//! ```
//!
//! with `u` the modes' values at the attachment node, `u_e` at the
//! excitation node and `e` the electrical states. The whole nonlinearity
//! enters through a few linear functionals of the state (`w`, `w'`, the
//! beam's own attachment acceleration `p`, the electrical states), so the
//! Rosenbrock matrix is block-diagonal plus rank one to three and is solved
//! in O(n) per stage.
//!
//! State layout: `[eta (n), nu = eta' (n), I (if inductive), q_c (if a
//! capacitor), D_s, D_j, W_a, D_f, W_f]`; the last five are the
//! energy-audit quadratures (structural, Joule and friction losses, actuator
//! and excitation work), integrated with the same method.

use super::integrator::{OutsideDomain, StiffSystem};
use crate::control::{ArmState, Controller};
use crate::model::dyad::GeometryError;
use crate::model::generator::Generator;
use crate::model::mechanism::{Friction, Placement, Transmission};

/// Most functionals: w, w', p and two electrical states.
const NZ: usize = 5;
/// Outputs of the interaction: force, two electrical rates, P_j, P_a, P_f.
pub(crate) const NOUT: usize = 6;
/// Number of energy-audit quadratures.
pub const QUADRATURES: usize = 5;

/// The linear functionals through which the nonlinearity acts.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Probe {
    /// Attachment displacement w_a, m.
    pub w: f64,
    /// Its rate, m/s.
    pub wd: f64,
    /// The attachment acceleration the beam would have without the transmission, m/s^2.
    pub p: f64,
    /// The electrical states in state order (current if inductive, then charge), A and C.
    pub e: [f64; 2],
}

impl Probe {
    fn get(&self, k: usize) -> f64 {
        match k {
            0 => self.w,
            1 => self.wd,
            2 => self.p,
            _ => self.e[k - 3],
        }
    }
    fn set(&mut self, k: usize, v: f64) {
        match k {
            0 => self.w = v,
            1 => self.wd = v,
            2 => self.p = v,
            _ => self.e[k - 3] = v,
        }
    }
}

/// What the transmission and generator do at one instant.
#[derive(Debug, Clone, Copy)]
pub struct Interaction {
    /// Force of the transmission on the beam at the attachment coordinate, N.
    pub force: f64,
    /// Rates of the electrical states, in state order.
    pub state_rates: [f64; 2],
    /// Joule power in R_t + R, W.
    pub joule_power: f64,
    /// Power the arm-length actuator puts in, W.
    pub actuator_power: f64,
    /// Power the joint friction takes out, W (>= 0).
    pub friction_power: f64,
    /// Armature current, A.
    pub current: f64,
    /// Attachment acceleration w_a'', m/s^2.
    pub w_ddot: f64,
    /// Effective mass of the transmission (and rotor) at the attachment, g^T M_d g, kg.
    pub added_mass: f64,
    /// d force / d p and d(actuator power) / d p: the outputs are affine in p.
    pub d_dp: [f64; 2],
    /// Joint rates, rad/s.
    pub phi_dot: [f64; 2],
    /// Where the transmission is.
    pub placement: Placement,
    /// Kinetic energy of the arms, rotor and gear, J.
    pub kinetic: f64,
    /// Potential energy of the arms under gravity, J.
    pub potential: f64,
}

/// The transmission and circuit as the output grid records them.
#[derive(Debug, Clone, Copy)]
pub struct Observation {
    pub placement: Placement,
    /// Armature current, A.
    pub current: f64,
    /// Angular speed of the generator's joint, rad/s.
    pub generator_speed: f64,
    /// Kinetic energy of the arms, rotor and gear, J.
    pub kinetic: f64,
    /// Potential energy of the arms under gravity, J.
    pub potential: f64,
    /// Energy stored in the capacitor, J.
    pub capacitor: f64,
}

/// Indices of the parts of the state vector.
#[derive(Debug, Clone, Copy)]
pub struct Layout {
    /// Number of beam modes.
    pub n: usize,
    /// Number of electrical states (0 to 2), from index 2n.
    pub electrical: usize,
    /// Index of the current, if it is a state.
    pub current: Option<usize>,
    /// Index of the capacitor charge, if there is one.
    pub charge: Option<usize>,
    /// Index of the first quadrature (D_s; then D_j, W_a, D_f, W_f).
    pub audit: usize,
    /// Total number of states.
    pub len: usize,
}

/// The harmonic force on the beam, in modal form.
#[derive(Debug, Clone)]
pub struct Forcing {
    /// F, N.
    pub amplitude: f64,
    /// 2 pi f, rad/s.
    pub omega: f64,
    /// Mode values at the excitation node's w.
    pub ue: Vec<f64>,
    /// u . u_e: the force's share of p per newton, 1/kg.
    pub s_ue: f64,
}

impl Forcing {
    /// f(t), N.
    pub fn force(&self, t: f64) -> f64 {
        self.amplitude * (self.omega * t).sin()
    }
    /// f'(t), N/s.
    pub fn force_rate(&self, t: f64) -> f64 {
        self.amplitude * self.omega * (self.omega * t).cos()
    }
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
    pub transmission: Transmission,
    pub generator: Generator,
    pub friction: Friction,
    /// The harmonic force, if any.
    pub forcing: Option<Forcing>,
    /// x of the attachment node, m.
    pub x_a: f64,
    /// m/s^2
    pub gravity: f64,
    pub controller: Box<dyn Controller>,
    scale: Vec<f64>,
    jac: JacobianParts,
}

/// The prepared Rosenbrock matrix: W0 = sigma I - A (modal blocks and the
/// electrical states' diagonal) and the low-rank correction of the Woodbury
/// identity.
#[derive(Debug, Clone)]
struct JacobianParts {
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
        transmission: Transmission,
        generator: Generator,
        friction: Friction,
        forcing: Option<Forcing>,
        x_a: f64,
        gravity: f64,
        controller: Box<dyn Controller>,
    ) -> Coupled {
        let n = omega.len();
        let electrical = generator.states();
        let current = generator.current_is_state().then_some(2 * n);
        let charge = generator.charge_index().map(|j| 2 * n + j);
        let audit = 2 * n + electrical;
        let layout = Layout {
            n,
            electrical,
            current,
            charge,
            audit,
            len: audit + QUADRATURES,
        };
        let s = u.iter().map(|v| v * v).sum();
        let nb = 1 + electrical;
        let nz = 3 + electrical;
        let p_gravity = u.iter().zip(&fg).map(|(a, b)| a * b).sum();
        Coupled {
            p_gravity,
            layout,
            omega2: omega.iter().map(|w| w * w).collect(),
            damp,
            u,
            fg,
            s,
            transmission,
            generator,
            friction,
            forcing,
            x_a,
            gravity,
            controller,
            scale: vec![1.0; layout.len],
            jac: JacobianParts {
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
            },
        }
    }

    /// Set the absolute error allowance of every state.
    /// The error allowance of each state.
    pub fn error_scale_of(&self) -> &[f64] {
        &self.scale
    }

    pub fn set_error_scale(&mut self, scale: Vec<f64>) {
        assert_eq!(scale.len(), self.layout.len);
        self.scale = scale;
    }

    /// The harmonic force at time t, N (zero without one).
    pub fn force_at(&self, t: f64) -> f64 {
        self.forcing.as_ref().map_or(0.0, |f| f.force(t))
    }

    /// The functionals of a state at time t.
    pub fn probe(&self, t: f64, y: &[f64]) -> Probe {
        let mut pr = self.probe_linear(y);
        pr.p += self.p_gravity;
        if let Some(f) = &self.forcing {
            pr.p += f.s_ue * f.force(t);
        }
        pr
    }

    /// The linear part of the functionals (without the weight and the
    /// excitation), for increments such as dense-output coefficients.
    pub fn probe_linear(&self, v: &[f64]) -> Probe {
        let n = self.layout.n;
        let (eta, nu) = (&v[..n], &v[n..2 * n]);
        let mut pr = Probe::default();
        let modes = eta
            .iter()
            .zip(nu)
            .zip(&self.u[..n])
            .zip(&self.damp[..n])
            .zip(&self.omega2[..n]);
        for ((((&e, &w), &u), &dk), &w2) in modes {
            pr.w += u * e;
            pr.wd += u * w;
            pr.p -= u * (dk * w + w2 * e);
        }
        for j in 0..self.layout.electrical {
            pr.e[j] = v[2 * n + j];
        }
        pr
    }

    /// Rate of the excitation node's displacement, m/s.
    pub fn excitation_speed(&self, y: &[f64]) -> f64 {
        let n = self.layout.n;
        self.forcing
            .as_ref()
            .map_or(0.0, |f| (0..n).map(|k| f.ue[k] * y[n + k]).sum())
    }

    /// d(outputs)/d(functionals): central differences in w, w' and the
    /// electrical states; exact in p, in which every output is affine.
    pub fn interaction_gradient(
        &self,
        pr: &Probe,
        arm: &ArmState,
    ) -> Result<[[f64; NZ]; NOUT], OutsideDomain> {
        let typical = |k: usize| match k {
            0 => pr.w.abs().max(1e-6),
            1 => pr.wd.abs().max(1e-5),
            2 => pr.p.abs().max(1e-4),
            _ => pr.get(k).abs().max(1e-6),
        };
        let mut dz = [[0.0; NZ]; NOUT];
        let d_dp = self.p_sensitivity(pr, arm)?;
        dz[0][2] = d_dp[0];
        dz[4][2] = d_dp[1];
        for k in (0..self.jac.nz).filter(|&k| k != 2) {
            let h = 6.0e-6 * typical(k);
            let mut a = *pr;
            let mut b = *pr;
            a.set(k, pr.get(k) + h);
            b.set(k, pr.get(k) - h);
            let oa = self.outputs(&a, arm)?;
            let ob = self.outputs(&b, arm)?;
            for r in 0..NOUT {
                dz[r][k] = (oa[r] - ob[r]) / (2.0 * h);
            }
        }
        Ok(dz)
    }

    /// [`Interaction::d_dp`] alone: for the dyad, from its pose, rates and
    /// mass matrix without the joint angles and forces that
    /// [`Coupled::interact`] also forms (the same operations, so the same
    /// numbers); the gear's through the full interaction.
    fn p_sensitivity(&self, pr: &Probe, arm: &ArmState) -> Result<[f64; 2], OutsideDomain> {
        let tr = &self.transmission;
        let placement = match tr {
            Transmission::Dyad(d) => {
                let pose = d
                    .pose([self.x_a, pr.w], arm.l2)
                    .map_err(|_| OutsideDomain)?;
                Placement {
                    phi: [0.0; 2],
                    reach: pose.reach,
                    pose: Some(pose),
                }
            }
            Transmission::Gear(_) => {
                return Ok(self.interact(pr, arm).map_err(|_| OutsideDomain)?.d_dp);
            }
        };
        let gen = &self.generator;
        let rates = tr.rates(&placement, pr.wd, arm);
        let md = tr.mass_matrix(&placement, gen.joint, gen.rotor_inertia);
        let g = rates.g;
        let mg = [
            md[0][0] * g[0] + md[0][1] * g[1],
            md[1][0] * g[0] + md[1][1] * g[1],
        ];
        let added_mass = g[0] * mg[0] + g[1] * mg[1];
        let dwdd_dp = 1.0 / (1.0 + added_mass * self.s);
        let dpa_dp = if arm.l2_dot != 0.0 {
            tr.length_force(&placement, &rates, mg) * arm.l2_dot * dwdd_dp
        } else {
            0.0
        };
        Ok([-added_mass * dwdd_dp, dpa_dp])
    }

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

    /// The transmission and generator at one instant.
    pub fn interact(&self, pr: &Probe, arm: &ArmState) -> Result<Interaction, GeometryError> {
        let tr = &self.transmission;
        let gen = &self.generator;
        let placement = tr.place([self.x_a, pr.w], arm.l2)?;
        let rates = tr.rates(&placement, pr.wd, arm);
        let md = tr.mass_matrix(&placement, gen.joint, gen.rotor_inertia);
        let pd = rates.phi_dot;
        let cv = tr.velocity_forces(&placement, pd);
        let gv = tr.gravity_forces(&placement, self.gravity);
        let circuit = gen.circuit(pr.e, gen.omega(pd));
        let current = circuit.current;
        let qe = gen.joint_torque(current);
        let qf = self.friction.torques(pd);
        let q = [qe[0] + qf[0], qe[1] + qf[1]];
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
                tr.length_force(&placement, &rates, x) * arm.l2_dot,
                tr.length_force(&placement, &rates, mg) * arm.l2_dot * dwdd_dp,
            )
        } else {
            (0.0, 0.0)
        };
        let mpd = mv(pd);
        Ok(Interaction {
            force,
            state_rates: circuit.rates,
            joule_power: gen.joule_power(current),
            actuator_power,
            friction_power: -(qf[0] * pd[0] + qf[1] * pd[1]),
            current,
            w_ddot,
            added_mass,
            d_dp: [-added_mass * dwdd_dp, dpa_dp],
            phi_dot: pd,
            placement,
            kinetic: 0.5 * (pd[0] * mpd[0] + pd[1] * mpd[1]),
            potential: tr.potential(&placement, self.gravity),
        })
    }

    /// What the output grid records of the transmission and circuit: a
    /// lighter [`Coupled::interact`] without the accelerations and forces.
    pub fn observe(&self, pr: &Probe, arm: &ArmState) -> Result<Observation, GeometryError> {
        let tr = &self.transmission;
        let gen = &self.generator;
        let placement = tr.place([self.x_a, pr.w], arm.l2)?;
        let pd = tr.joint_rates(&placement, pr.wd, arm.l2_dot);
        let md = tr.mass_matrix(&placement, gen.joint, gen.rotor_inertia);
        let omega = gen.omega(pd);
        let current = gen.circuit(pr.e, omega).current;
        let kinetic = 0.5
            * (md[0][0] * pd[0] * pd[0]
                + 2.0 * md[0][1] * pd[0] * pd[1]
                + md[1][1] * pd[1] * pd[1]);
        let capacitor = gen
            .charge_index()
            .map_or(0.0, |j| gen.capacitor_energy(pr.e[j]));
        Ok(Observation {
            placement,
            current,
            generator_speed: omega,
            kinetic,
            potential: tr.potential(&placement, self.gravity),
            capacitor,
        })
    }

    /// `[force, electrical rates (2), P_j, P_a, P_f]`: what the right-hand
    /// side and the Jacobian need of the interaction.
    pub(crate) fn outputs(&self, pr: &Probe, arm: &ArmState) -> Result<[f64; NOUT], OutsideDomain> {
        match &self.transmission {
            Transmission::Dyad(d) => super::lean::dyad_outputs(
                d,
                &self.generator,
                &self.friction,
                self.x_a,
                self.gravity,
                self.s,
                pr,
                arm,
            )
            .ok_or(OutsideDomain),
            Transmission::Gear(_) => self.outputs_reference(pr, arm),
        }
    }

    /// [`Coupled::outputs`] through the full [`Coupled::interact`].
    pub(crate) fn outputs_reference(
        &self,
        pr: &Probe,
        arm: &ArmState,
    ) -> Result<[f64; NOUT], OutsideDomain> {
        let it = self.interact(pr, arm).map_err(|_| OutsideDomain)?;
        Ok([
            it.force,
            it.state_rates[0],
            it.state_rates[1],
            it.joule_power,
            it.actuator_power,
            it.friction_power,
        ])
    }

    /// Beam energy `q'^T M q' / 2 + q^T K q / 2` of a state, J.
    pub fn beam_energy(&self, y: &[f64]) -> f64 {
        let n = self.layout.n;
        y[..n]
            .iter()
            .zip(&y[n..2 * n])
            .zip(&self.omega2[..n])
            .map(|((&e, &v), &w2)| 0.5 * (v * v + w2 * e * e))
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

    fn solve(&self, x: &mut [f64]) {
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

    fn error_scale(&self) -> &[f64] {
        &self.scale
    }

    /// The friction and excitation quadratures stay zero when those are
    /// off; leaving them out keeps the step sequence of a model without
    /// them exactly as it was before they existed.
    fn error_states(&self) -> usize {
        self.layout.len
            - usize::from(!self.friction.is_active())
            - usize::from(self.forcing.is_none())
    }
}
