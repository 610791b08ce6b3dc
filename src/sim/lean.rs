//! The interaction of the dyad with the beam as the integrator needs it:
//! the force on the attachment coordinate, the electrical rates and the
//! audit's powers, in one pass and without the joint angles (whose
//! `atan2` the right-hand side never needs).
//!
//! The arithmetic is that of [`Coupled::interact`](super::system::Coupled::interact)
//! (the dyad's closed-form pose, its rates, mass matrix and velocity
//! forces), operation for operation, so both give the same bits; the unit
//! test below holds them to it.

use super::system::{Probe, NOUT};
use crate::control::ArmState;
use crate::model::dyad::Dyad;
use crate::model::generator::Generator;
use crate::model::mechanism::Friction;

/// Solve the 2x2 system with columns `a`, `b`.
#[inline(always)]
fn solve2(a: [f64; 2], b: [f64; 2], rhs: [f64; 2]) -> [f64; 2] {
    let det = a[0] * b[1] - b[0] * a[1];
    [
        (rhs[0] * b[1] - b[0] * rhs[1]) / det,
        (a[0] * rhs[1] - rhs[0] * a[1]) / det,
    ]
}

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
    // pose (Dyad::pose)
    let dv = [x_a - d.pivot[0], pr.w - d.pivot[1]];
    let r = (dv[0] * dv[0] + dv[1] * dv[1]).sqrt();
    let l1 = d.l1;
    let l2 = arm.l2;
    let cos_a = (l1 * l1 + r * r - l2 * l2) / (2.0 * l1 * r);
    if !(cos_a.abs() < 1.0) {
        return None;
    }
    let sin_a = d.branch * (1.0 - cos_a * cos_a).sqrt();
    let (dx, dy) = (dv[0] / r, dv[1] / r);
    let e1 = [dx * cos_a - dy * sin_a, dy * cos_a + dx * sin_a];
    let e12 = [(dv[0] - l1 * e1[0]) / l2, (dv[1] - l1 * e1[1]) / l2];
    let e1p = [-e1[1], e1[0]];
    let e12p = [-e12[1], e12[0]];
    // rates (Dyad::rates)
    let j1 = [l1 * e1p[0] + l2 * e12p[0], l1 * e1p[1] + l2 * e12p[1]];
    let j2 = [l2 * e12p[0], l2 * e12p[1]];
    let (l2d, l2dd) = (arm.l2_dot, arm.l2_ddot);
    let pd = solve2(j1, j2, [-e12[0] * l2d, pr.wd - e12[1] * l2d]);
    let g = solve2(j1, j2, [0.0, 1.0]);
    let th2d = pd[0] + pd[1];
    let p1 = pd[0] * pd[0];
    let p2 = th2d * th2d;
    let b = [
        -l1 * e1[0] * p1 + l2dd * e12[0] + 2.0 * l2d * e12p[0] * th2d - l2 * e12[0] * p2,
        -l1 * e1[1] * p1 + l2dd * e12[1] + 2.0 * l2d * e12p[1] * th2d - l2 * e12[1] * p2,
    ];
    let gb = solve2(j1, j2, b);
    let gamma = [-gb[0], -gb[1]];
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
    let cv = [
        -h * (2.0 * pd[0] * pd[1] + pd[1] * pd[1]),
        h * pd[0] * pd[0],
    ];
    let gv = if gravity != 0.0 {
        let a2 = gravity * m2 * c2 * e12[0];
        [gravity * (m1 * c1 + m2 * l1) * e1[0] + a2, a2]
    } else {
        [0.0; 2]
    };
    // generator and friction (Coupled::interact)
    let circuit = gen.circuit(pr.e, gen.omega(pd));
    let current = circuit.current;
    let qe = gen.joint_torque(current);
    let qf = friction.torques(pd);
    let q = [qe[0] + qf[0], qe[1] + qf[1]];
    let mv = |v: [f64; 2]| {
        [
            md[0][0] * v[0] + md[0][1] * v[1],
            md[1][0] * v[0] + md[1][1] * v[1],
        ]
    };
    let mg = mv(g);
    let added_mass = g[0] * mg[0] + g[1] * mg[1];
    let mgam = mv(gamma);
    let x0 = [
        mgam[0] + cv[0] + gv[0] - q[0],
        mgam[1] + cv[1] + gv[1] - q[1],
    ];
    let f = -(g[0] * x0[0] + g[1] * x0[1]);
    let w_ddot = (pr.p + s * f) / (1.0 + added_mass * s);
    let force = f - added_mass * w_ddot;
    let actuator_power = if l2d != 0.0 {
        // Dyad::length_force: J^T mu = x, F = -e12 . mu
        let x = [x0[0] + mg[0] * w_ddot, x0[1] + mg[1] * w_ddot];
        let det = j1[0] * j2[1] - j1[1] * j2[0];
        let mu = [
            (x[0] * j2[1] - j1[1] * x[1]) / det,
            (j1[0] * x[1] - x[0] * j2[0]) / det,
        ];
        -(e12[0] * mu[0] + e12[1] * mu[1]) * l2d
    } else {
        0.0
    };
    Some([
        force,
        circuit.rates[0],
        circuit.rates[1],
        gen.joule_power(current),
        actuator_power,
        -(qf[0] * pd[0] + qf[1] * pd[1]),
    ])
}

#[cfg(test)]
mod tests {
    use crate::cases::case;
    use crate::sim::run::assemble;

    /// The lean outputs are the full interaction's, bit for bit, over
    /// states near and far from rest, moving arms and every generator.
    #[test]
    fn same_bits_as_the_full_interaction() {
        let sets: [&[&str]; 5] = [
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
            &["mechanism.elbow=\"left\"", "mechanism.pivot_offset=0.05"],
        ];
        for name in ["inertial-control", "inertia-free-resistor"] {
            for set in sets {
                let m = case(name).unwrap().with_overrides(set).unwrap();
                let asm = assemble(&m).unwrap();
                let sys = &asm.system;
                let mut pr = sys.probe(0.0, &asm.y0);
                for k in 0..200 {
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
                    let a = sys.outputs(&pr, &arm);
                    let b = sys.outputs_reference(&pr, &arm);
                    match (a, b) {
                        (Ok(a), Ok(b)) => {
                            for (p, q) in a.iter().zip(&b) {
                                assert_eq!(
                                    p.to_bits(),
                                    q.to_bits(),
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
