//! The transmission and generator at one instant: the full interaction, the
//! output grid's lighter observation, the outputs the integrator needs and
//! their gradient in the functionals.

use super::{Coupled, Interaction, Observation, Probe, NOUT, NZ};
use crate::control::ArmState;
use crate::model::dyad::GeometryError;
use crate::model::mechanism::{Placement, Transmission};
use crate::sim::integrator::OutsideDomain;
use crate::sim::lean::Posed;

impl Coupled {
    /// electrical states; exact in p, in which every output is affine.
    pub fn interaction_gradient(
        &self,
        pr: &Probe,
        arm: &ArmState,
    ) -> Result<[[f64; NZ]; NOUT], OutsideDomain> {
        let mut dz = [[0.0; NZ]; NOUT];
        let d_dp = self.p_sensitivity(pr, arm)?;
        dz[0][2] = d_dp[0];
        dz[4][2] = d_dp[1];
        // the dyad's pose does not move with the rate or the electrical
        // states, nor its rates with the electrical states: those
        // differences form them once (the same numbers as whole calls)
        let dyad = match &self.transmission {
            Transmission::Dyad(d) => {
                let posed = Posed::new(d, &self.generator, self.x_a, self.gravity, pr.w, arm)
                    .ok_or(OutsideDomain)?;
                let moving = posed.moving(&self.friction, pr.wd, arm);
                Some((posed, moving))
            }
            _ => None,
        };
        for k in (0..self.jac.nz).filter(|&k| k != 2) {
            let h = difference_step(pr, k);
            let mut a = *pr;
            let mut b = *pr;
            a.set(k, pr.get(k) + h);
            b.set(k, pr.get(k) - h);
            let (oa, ob) = match &dyad {
                // every direction but w (k = 0) keeps the pose, and the
                // electrical ones (k >= 3) keep the rates too
                Some((posed, moving)) if k != 0 => {
                    let (ma, mb) = if k == 1 {
                        (
                            posed.moving(&self.friction, a.wd, arm),
                            posed.moving(&self.friction, b.wd, arm),
                        )
                    } else {
                        (*moving, *moving)
                    };
                    let gen = &self.generator;
                    (
                        posed.outputs(&ma, gen, self.s, a.p, a.e, arm),
                        posed.outputs(&mb, gen, self.s, b.p, b.e, arm),
                    )
                }
                _ => (self.outputs(&a, arm)?, self.outputs(&b, arm)?),
            };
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
                    shaft: [0.0; 2],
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
            Transmission::Dyad(d) => crate::sim::lean::dyad_outputs(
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
}

/// The central difference's half step in functional `k` at `pr`: a small
/// share of its size, floored where it passes through zero.
fn difference_step(pr: &Probe, k: usize) -> f64 {
    let typical = match k {
        0 => pr.w.abs().max(1e-6),
        1 => pr.wd.abs().max(1e-5),
        2 => pr.p.abs().max(1e-4),
        _ => pr.get(k).abs().max(1e-6),
    };
    6.0e-6 * typical
}

#[cfg(test)]
mod tests {
    use crate::cases::case;
    use crate::sim::lean::{sample_states, SAMPLE_VARIANTS};
    use crate::sim::run::assemble;

    /// The gradient's staged differences (the pose formed once for the
    /// rate and the electrical states) are whole calls' differences to the
    /// last bit, for every generator, friction, gravity and a moving arm.
    #[test]
    fn staged_gradient_is_the_whole_calls_difference_bit_for_bit() {
        let capacitor: &[&str] = &["generator.capacitance=0.02"];
        let sets: Vec<&[&str]> = SAMPLE_VARIANTS.into_iter().chain([capacitor]).collect();
        let mut compared = 0;
        for name in ["inertial-control", "inertia-free-resistor", "inertial-open"] {
            for &set in &sets {
                let m = case(name).unwrap().with_overrides(set).unwrap();
                let asm = assemble(&m).unwrap();
                let sys = &asm.system;
                for (k, (pr, arm)) in sample_states(sys, &asm.y0, 60).into_iter().enumerate() {
                    let Ok(staged) = sys.interaction_gradient(&pr, &arm) else {
                        assert!(sys.outputs(&pr, &arm).is_err(), "{name} {set:?} {k}");
                        continue;
                    };
                    for kk in (0..sys.jac.nz).filter(|&kk| kk != 2) {
                        let h = super::difference_step(&pr, kk);
                        let (mut a, mut b) = (pr, pr);
                        a.set(kk, pr.get(kk) + h);
                        b.set(kk, pr.get(kk) - h);
                        let oa = sys.outputs(&a, &arm).unwrap();
                        let ob = sys.outputs(&b, &arm).unwrap();
                        for r in 0..super::NOUT {
                            let whole = (oa[r] - ob[r]) / (2.0 * h);
                            assert_eq!(
                                staged[r][kk].to_bits(),
                                whole.to_bits(),
                                "{name} {set:?} {k}: output {r}, direction {kk}"
                            );
                            compared += 1;
                        }
                    }
                }
            }
        }
        assert!(compared > 5000, "{compared}");
    }
}
