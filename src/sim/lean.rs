//! The interaction of the dyad with the beam as the integrator needs it:
//! the force on the attachment coordinate, the electrical rates and the
//! audit's powers, in one pass and without the joint angles (whose
//! `atan2` the right-hand side never needs).
//!
//! The arithmetic is that of [`Coupled::interact`](super::system::Coupled::interact)
//! (the dyad's closed-form pose, its rates, mass matrix and velocity
//! forces), with each divisor inverted once; the unit test below holds the
//! two to round-off.

use super::system::{Probe, NOUT};
use crate::control::ArmState;
use crate::model::dyad::Dyad;
use crate::model::generator::Generator;
use crate::model::mechanism::{Friction, Look};

/// `[force, electrical rates (2), P_j, P_a, P_f]` of a dyad at the
/// functionals `pr`, or `None` where the arms cannot reach the beam.
#[allow(clippy::too_many_arguments)]
#[inline]
pub fn dyad_outputs(
    d: &Dyad,
    gen: &Generator,
    friction: &Friction,
    x_a: f64,
    gravity: f64,
    s: f64,
    pr: &Probe,
    arm: &ArmState,
) -> Option<[f64; NOUT]> {
    let posed = Posed::new(d, gen, x_a, gravity, pr.w, arm)?;
    let moving = posed.moving(friction, pr.wd, arm);
    Some(posed.outputs(&moving, gen, s, pr.p, pr.e, arm))
}

/// The dyad at one attachment displacement and arm length: its pose, the
/// Jacobian's inverse, the mass matrix and the weight's forces. It is all
/// that the rate and the electrical states leave unchanged, so that the
/// Jacobian's differences in those directions form it once.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Posed {
    l1: f64,
    e1: [f64; 2],
    e12: [f64; 2],
    e12p: [f64; 2],
    j1: [f64; 2],
    j2: [f64; 2],
    inv_det: f64,
    /// d phi / d w
    g: [f64; 2],
    md: [[f64; 2]; 2],
    /// m2 l1 c2 sin(phi2), the velocity forces' factor
    h: f64,
    gv: [f64; 2],
    mg: [f64; 2],
    added_mass: f64,
}

/// What the rate adds to a [`Posed`] dyad: joint rates, the velocity
/// forces and the friction torques.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Moving {
    pd: [f64; 2],
    mgam: [f64; 2],
    cv: [f64; 2],
    qf: [f64; 2],
}

impl Posed {
    /// The pose at `w` (Dyad::pose), with one reciprocal per divisor, or
    /// `None` where the arms cannot reach.
    #[inline(always)]
    pub(crate) fn new(
        d: &Dyad,
        gen: &Generator,
        x_a: f64,
        gravity: f64,
        w: f64,
        arm: &ArmState,
    ) -> Option<Posed> {
        let dv = [x_a - d.pivot[0], w - d.pivot[1]];
        let r = (dv[0] * dv[0] + dv[1] * dv[1]).sqrt();
        let l1 = d.l1;
        let l2 = arm.l2;
        let inv_r = 1.0 / r;
        let cos_a = (l1 * l1 + r * r - l2 * l2) * (0.5 / l1) * inv_r;
        if cos_a.is_nan() || cos_a.abs() >= 1.0 {
            return None;
        }
        let sin_a = d.branch * (1.0 - cos_a * cos_a).sqrt();
        let (dx, dy) = (dv[0] * inv_r, dv[1] * inv_r);
        let e1 = [dx * cos_a - dy * sin_a, dy * cos_a + dx * sin_a];
        let inv_l2 = 1.0 / l2;
        let e12 = [(dv[0] - l1 * e1[0]) * inv_l2, (dv[1] - l1 * e1[1]) * inv_l2];
        let e1p = [-e1[1], e1[0]];
        let e12p = [-e12[1], e12[0]];
        // the Jacobian of the rates (Dyad::rates)
        let j1 = [l1 * e1p[0] + l2 * e12p[0], l1 * e1p[1] + l2 * e12p[1]];
        let j2 = [l2 * e12p[0], l2 * e12p[1]];
        let inv_det = 1.0 / (j1[0] * j2[1] - j2[0] * j1[1]);
        let g = [-j2[0] * inv_det, j1[0] * inv_det];
        // mass matrix (Dyad::mass_matrix)
        let [m1, m2] = d.mass;
        let [ji1, ji2] = d.inertia;
        let [c1, c2] = d.com;
        let cos2 = e1[0] * e12[0] + e1[1] * e12[1];
        let mut m11 = m1 * c1 * c1 + ji1 + m2 * (l1 * l1 + c2 * c2 + 2.0 * l1 * c2 * cos2) + ji2;
        let m12 = m2 * (c2 * c2 + l1 * c2 * cos2) + ji2;
        let mut m22 = m2 * c2 * c2 + ji2;
        if gen.joint == 1 {
            m11 += gen.rotor_inertia;
        } else {
            m22 += gen.rotor_inertia;
        }
        let md = [[m11, m12], [m12, m22]];
        // velocity and gravity forces
        let sin2 = e1[0] * e12[1] - e1[1] * e12[0];
        let h = m2 * l1 * c2 * sin2;
        let gv = if gravity != 0.0 {
            let a2 = gravity * m2 * c2 * e12[0];
            [gravity * (m1 * c1 + m2 * l1) * e1[0] + a2, a2]
        } else {
            [0.0; 2]
        };
        let mg = mv(&md, g);
        let added_mass = g[0] * mg[0] + g[1] * mg[1];
        Some(Posed {
            l1,
            e1,
            e12,
            e12p,
            j1,
            j2,
            inv_det,
            g,
            md,
            h,
            gv,
            mg,
            added_mass,
        })
    }

    /// `J x = rhs`.
    #[inline(always)]
    fn solve(&self, rhs: [f64; 2]) -> [f64; 2] {
        let (j1, j2, inv_det) = (self.j1, self.j2, self.inv_det);
        [
            (rhs[0] * j2[1] - j2[0] * rhs[1]) * inv_det,
            (j1[0] * rhs[1] - rhs[0] * j1[1]) * inv_det,
        ]
    }

    /// The rates at attachment rate `wd` (Dyad::rates: the joint rates and
    /// the acceleration's offset), the velocity forces and friction.
    #[inline(always)]
    pub(crate) fn moving(&self, friction: &Friction, wd: f64, arm: &ArmState) -> Moving {
        let (l1, l2) = (self.l1, arm.l2);
        let (e1, e12, e12p) = (self.e1, self.e12, self.e12p);
        let (l2d, l2dd) = (arm.l2_dot, arm.l2_ddot);
        let pd = self.solve([-e12[0] * l2d, wd - e12[1] * l2d]);
        let th2d = pd[0] + pd[1];
        let p1 = pd[0] * pd[0];
        let p2 = th2d * th2d;
        let b = [
            -l1 * e1[0] * p1 + l2dd * e12[0] + 2.0 * l2d * e12p[0] * th2d - l2 * e12[0] * p2,
            -l1 * e1[1] * p1 + l2dd * e12[1] + 2.0 * l2d * e12p[1] * th2d - l2 * e12[1] * p2,
        ];
        let gb = self.solve(b);
        let gamma = [-gb[0], -gb[1]];
        let h = self.h;
        let cv = [
            -h * (2.0 * pd[0] * pd[1] + pd[1] * pd[1]),
            h * pd[0] * pd[0],
        ];
        Moving {
            pd,
            mgam: mv(&self.md, gamma),
            cv,
            qf: friction.torques(pd),
        }
    }

    /// The outputs at beam acceleration `p` and electrical states `e`: the
    /// generator's torque, the attachment force and the powers.
    #[inline(always)]
    pub(crate) fn outputs(
        &self,
        mo: &Moving,
        gen: &Generator,
        s: f64,
        p: f64,
        e: [f64; 2],
        arm: &ArmState,
    ) -> [f64; NOUT] {
        let (pd, qf, mg, added_mass) = (mo.pd, mo.qf, self.mg, self.added_mass);
        // generator and friction (Coupled::interact)
        let circuit = gen.circuit(e, gen.omega(pd));
        let current = circuit.current;
        let qe = gen.joint_torque(current);
        let q = [qe[0] + qf[0], qe[1] + qf[1]];
        let x0 = [
            mo.mgam[0] + mo.cv[0] + self.gv[0] - q[0],
            mo.mgam[1] + mo.cv[1] + self.gv[1] - q[1],
        ];
        let g = self.g;
        let f = -(g[0] * x0[0] + g[1] * x0[1]);
        let w_ddot = (p + s * f) / (1.0 + added_mass * s);
        let force = f - added_mass * w_ddot;
        let l2d = arm.l2_dot;
        let actuator_power = if l2d != 0.0 {
            // Dyad::length_force: J^T mu = x, F = -e12 . mu
            let (j1, j2, inv_det, e12) = (self.j1, self.j2, self.inv_det, self.e12);
            let x = [x0[0] + mg[0] * w_ddot, x0[1] + mg[1] * w_ddot];
            let mu = [
                (x[0] * j2[1] - j1[1] * x[1]) * inv_det,
                (j1[0] * x[1] - x[0] * j2[0]) * inv_det,
            ];
            -(e12[0] * mu[0] + e12[1] * mu[1]) * l2d
        } else {
            0.0
        };
        [
            force,
            circuit.rates[0],
            circuit.rates[1],
            gen.joule_power(current),
            actuator_power,
            -(qf[0] * pd[0] + qf[1] * pd[1]),
        ]
    }
}

/// `M v` for a symmetric 2 x 2 mass matrix.
#[inline(always)]
fn mv(md: &[[f64; 2]; 2], v: [f64; 2]) -> [f64; 2] {
    [
        md[0][0] * v[0] + md[0][1] * v[1],
        md[1][0] * v[0] + md[1][1] * v[1],
    ]
}

/// [`Transmission::look`](crate::model::mechanism::Transmission::look) of a
/// dyad without the joint-1 angle (NaN where the arms cannot reach, zero
/// otherwise): what the event scan needs at every sample.
#[inline]
pub fn dyad_look(d: &Dyad, x_a: f64, w: f64, w_dot: f64, arm: &ArmState) -> Look {
    let dv = [x_a - d.pivot[0], w - d.pivot[1]];
    let reach = (dv[0] * dv[0] + dv[1] * dv[1]).sqrt();
    let margin = d.margin(reach, arm.l2);
    let margin_rate = d.margin_rate(reach, w, w_dot, arm.l2, arm.l2_dot);
    let (l1, l2) = (d.l1, arm.l2);
    let cos_a = (l1 * l1 + reach * reach - l2 * l2) / (2.0 * l1 * reach);
    let (phi1, phi1_dot) = if cos_a.abs() < 1.0 {
        let sin_a = d.branch * (1.0 - cos_a * cos_a).sqrt();
        let (dx, dy) = (dv[0] / reach, dv[1] / reach);
        let e1 = [dx * cos_a - dy * sin_a, dy * cos_a + dx * sin_a];
        let e12 = [(dv[0] - l1 * e1[0]) / l2, (dv[1] - l1 * e1[1]) / l2];
        let e1p = [-e1[1], e1[0]];
        let e12p = [-e12[1], e12[0]];
        let j1 = [l1 * e1p[0] + l2 * e12p[0], l1 * e1p[1] + l2 * e12p[1]];
        let j2 = [l2 * e12p[0], l2 * e12p[1]];
        let rhs = [-e12[0] * arm.l2_dot, w_dot - e12[1] * arm.l2_dot];
        let det = j1[0] * j2[1] - j2[0] * j1[1];
        (0.0, (rhs[0] * j2[1] - j2[0] * rhs[1]) / det)
    } else {
        (f64::NAN, f64::NAN)
    };
    Look {
        margin,
        margin_rate,
        reach,
        phi1,
        phi1_dot,
        wd: w_dot,
    }
}

/// Model variants (`--set` lines) over which the interaction's unit tests
/// sweep: the default, the rotor at the elbow, joint friction, and gravity
/// with a capacitor and no inductance. Each test adds its own last one.
#[cfg(test)]
pub(crate) const SAMPLE_VARIANTS: [&[&str]; 4] = [
    &[],
    &["generator.joint=2", "generator.rotor_inertia=0.01"],
    &[
        "mechanism.friction_coulomb=[0.01, 0.002]",
        "mechanism.friction_viscous=[0.001, 0.003]",
    ],
    &[
        "simulation.gravity=9.81",
        "generator.capacitance=0.05",
        "generator.inductance=0.0",
    ],
];

/// States near and far from rest, with the arm held at even indices and
/// moving at odd ones: the sweep over which the interaction's unit tests
/// compare two ways of computing the same thing.
#[cfg(test)]
pub(crate) fn sample_states(
    sys: &super::system::Coupled,
    y0: &[f64],
    count: usize,
) -> Vec<(Probe, ArmState)> {
    let mut pr = sys.probe(0.0, y0);
    (0..count)
        .map(|k| {
            let x = k as f64 * 0.37;
            pr.w = -0.03 + 0.05 * (x.sin() * 0.5 + 0.5);
            pr.wd = 0.4 * (1.3 * x).cos();
            pr.p = 30.0 * (0.7 * x).sin();
            pr.e = [0.2 * (0.9 * x).cos(), 0.01 * x.sin()];
            let mut arm = sys.controller.arm(0.0);
            if k % 2 == 1 {
                arm.l2 -= 0.001;
                arm.l2_dot = -0.01 * x.sin();
                arm.l2_ddot = 0.3 * x.cos();
            }
            (pr, arm)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use crate::cases::case;
    use crate::sim::run::assemble;

    /// The lean outputs are the full interaction's to round-off (the force
    /// is a difference of larger terms), over
    /// states near and far from rest, moving arms and every generator.
    #[test]
    fn same_outputs_as_the_full_interaction() {
        let other_branch: &[&str] = &["mechanism.elbow=\"left\"", "mechanism.pivot_offset=0.05"];
        let sets: Vec<&[&str]> = super::SAMPLE_VARIANTS
            .into_iter()
            .chain([other_branch])
            .collect();
        for name in ["inertial-control", "inertia-free-resistor"] {
            for &set in &sets {
                let m = case(name).unwrap().with_overrides(set).unwrap();
                let asm = assemble(&m).unwrap();
                let sys = &asm.system;
                for (k, (pr, arm)) in super::sample_states(sys, &asm.y0, 200)
                    .into_iter()
                    .enumerate()
                {
                    if let Some(d) = sys.transmission.dyad() {
                        let fast = super::dyad_look(d, sys.x_a, pr.w, pr.wd, &arm);
                        let full = sys.transmission.look(sys.x_a, pr.w, pr.wd, &arm);
                        for (p, q) in [
                            (fast.margin, full.margin),
                            (fast.margin_rate, full.margin_rate),
                            (fast.reach, full.reach),
                            (fast.wd, full.wd),
                        ] {
                            assert_eq!(p.to_bits(), q.to_bits());
                        }
                        assert!(
                            fast.phi1_dot == full.phi1_dot
                                || fast.phi1_dot.is_nan() && full.phi1_dot.is_nan()
                        );
                        assert_eq!(fast.phi1.is_finite(), full.phi1.is_finite());
                    }
                    let a = sys.outputs(&pr, &arm);
                    let b = sys.outputs_reference(&pr, &arm);
                    match (a, b) {
                        (Ok(a), Ok(b)) => {
                            for (p, q) in a.iter().zip(&b) {
                                let scale = p.abs().max(q.abs()).max(1e-300);
                                assert!(
                                    (p - q).abs() <= 1e-9 * scale,
                                    "{name} {set:?} {k}: {a:?} {b:?}"
                                );
                            }
                        }
                        (a, b) => assert_eq!(a.is_ok(), b.is_ok(), "{name} {set:?} {k}"),
                    }
                }
            }
        }
    }
}
