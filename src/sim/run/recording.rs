//! Recording of the uniform output grid: the rows of the time series, the
//! energy audit and the rating scores, from the dense state at each output time.

use super::stepper::Driver;
use crate::control::ArmState;
use crate::model::mechanism::Placement;
use crate::sim::system::Probe;

/// What the output grid records of one state.
#[derive(Debug, Clone, Copy)]
pub(super) struct Recorded {
    /// Total energy E, J.
    pub(super) total: f64,
    /// A
    current: f64,
    /// rad/s
    generator_speed: f64,
    /// Beam energy E_b, J.
    beam: f64,
    /// Where the transmission is (None where the arms cannot reach).
    placement: Option<Placement>,
}

impl Driver {
    /// Room for every row of the columns this run records.
    pub(super) fn reserve(&mut self) {
        let s = &mut self.series;
        for v in [
            &mut s.t,
            &mut s.w_attach,
            &mut s.current,
            &mut s.beam_energy,
        ] {
            v.reserve(self.n_out);
        }
        if !self.scores_only {
            for v in [&mut s.phi1, &mut s.phi2, &mut s.l2, &mut s.reach_margin] {
                v.reserve(self.n_out);
            }
        }
    }

    /// Total energy and what the output grid records at a state.
    pub(super) fn total_energy(&self, y: &[f64], pr: &Probe, t: f64) -> Recorded {
        self.total_energy_at(y, pr, &self.system.controller.arm(t))
    }

    /// [`Driver::total_energy`] with the arm's state at that time given.
    fn total_energy_at(&self, y: &[f64], pr: &Probe, arm: &ArmState) -> Recorded {
        let eb = self.system.beam_energy(y);
        // the weight's potential is identically zero without gravity
        let weight = if self.system.gravity != 0.0 {
            self.system.beam_weight_potential(y)
        } else {
            0.0
        };
        match self.system.observe(pr, arm) {
            Ok(it) => Recorded {
                total: eb
                    + it.kinetic
                    + it.potential
                    + it.capacitor
                    + weight
                    + 0.5 * self.inductance * it.current * it.current,
                current: it.current,
                generator_speed: it.generator_speed,
                beam: eb,
                placement: Some(it.placement),
            },
            Err(_) => Recorded {
                total: f64::NAN,
                current: f64::NAN,
                generator_speed: f64::NAN,
                beam: eb,
                placement: None,
            },
        }
    }

    pub(super) fn record(&mut self, t: f64, y_at: Option<&[f64]>, pr: &Probe) {
        let y_owned;
        let y = match y_at {
            Some(y) => y,
            None => {
                y_owned = self.y.clone();
                &y_owned
            }
        };
        let arm = self.system.controller.arm(t);
        let rec = self.total_energy_at(y, pr, &arm);
        let a = self.system.layout.audit;
        let residual = self.total0 - rec.total - y[a] - y[a + 1] - y[a + 3] + y[a + 2] + y[a + 4];
        if residual.is_finite() {
            self.audit_max = self.audit_max.max(residual.abs());
        }
        self.max_work = self.max_work.max(y[a + 4].abs());
        self.max_energy = self.max_energy.max(rec.total.abs());
        if arm.l2_dot != 0.0 {
            // the actuator's power needs the accelerations: the full interaction
            let full = self.system.probe(t, y);
            if let Ok(it) = self.system.interact(&full, &arm) {
                self.peak_actuator_power = self.peak_actuator_power.max(it.actuator_power.abs());
            }
        }
        let current = rec.current;
        self.peak_current = self.peak_current.max(current.abs());
        self.sum_current2 += current * current;
        self.peak_joint_speed = self.peak_joint_speed.max(rec.generator_speed.abs());
        let power = (self.system.generator.k_phi * rec.generator_speed * current).abs();
        self.peak_generator_power = self.peak_generator_power.max(power);
        let s = &mut self.series;
        s.t.push(t);
        s.w_attach.push(pr.w);
        s.current.push(current);
        s.beam_energy.push(rec.beam);
        if !self.scores_only {
            let tr = &self.system.transmission;
            let margin = tr.margin(tr.reach([self.system.x_a, pr.w]), arm.l2);
            let phi = rec.placement.map_or([f64::NAN; 2], |p| p.phi());
            s.phi1.push(phi[0]);
            s.phi2.push(phi[1]);
            s.l2.push(arm.l2);
            s.reach_margin.push(margin);
        }
    }
}
