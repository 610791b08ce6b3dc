//! The scores a study can ask of a run: one table of each score's name, its
//! unit and how to read it off a run's summary, so the list of scores and
//! the reading of one can never disagree.

use crate::sim::Summary;

/// A score: its name in study files and tables, its unit, and its value
/// for a run's summary (`None` where the run does not define it).
#[derive(Clone, Copy)]
pub struct Score {
    pub name: &'static str,
    pub unit: &'static str,
    pub of: fn(&Summary) -> Option<f64>,
}

/// Every score, in the order the tables list them.
pub const TABLE: [Score; 17] = [
    Score {
        name: "decay_rate_energy",
        unit: "1/s",
        of: |s| s.decay_rate_energy,
    },
    Score {
        name: "decay_rate_envelope",
        unit: "1/s",
        of: |s| s.decay_rate_envelope,
    },
    Score {
        name: "settling_time",
        unit: "s",
        of: |s| s.settling_time,
    },
    // the gear has no reach limit: no margin (infinite, written as null)
    Score {
        name: "min_reach_margin",
        unit: "m",
        of: |s| s.min_reach_margin.is_finite().then_some(s.min_reach_margin),
    },
    Score {
        name: "final_l2",
        unit: "m",
        of: |s| Some(s.final_l2),
    },
    Score {
        name: "peak_current_a",
        unit: "A",
        of: |s| Some(s.peak_current_a),
    },
    Score {
        name: "rms_current_a",
        unit: "A",
        of: |s| Some(s.rms_current_a),
    },
    Score {
        name: "peak_generator_power_w",
        unit: "W",
        of: |s| Some(s.peak_generator_power_w),
    },
    Score {
        name: "peak_joint_speed_rad_s",
        unit: "rad/s",
        of: |s| Some(s.peak_joint_speed_rad_s),
    },
    Score {
        name: "actuator_work_j",
        unit: "J",
        of: |s| Some(s.actuator_work_j),
    },
    Score {
        name: "peak_actuator_power_w",
        unit: "W",
        of: |s| Some(s.peak_actuator_power_w),
    },
    Score {
        name: "friction_loss_j",
        unit: "J",
        of: |s| Some(s.friction_loss_j),
    },
    Score {
        name: "excitation_work_j",
        unit: "J",
        of: |s| Some(s.excitation_work_j),
    },
    Score {
        name: "steady_amplitude_m",
        unit: "m",
        of: |s| Some(s.steady_amplitude_m),
    },
    Score {
        name: "steady_current_a",
        unit: "A",
        of: |s| Some(s.steady_current_a),
    },
    Score {
        name: "l2_travel_m",
        unit: "m",
        of: |s| Some(s.l2_travel_m),
    },
    Score {
        name: "energy_audit_residual",
        unit: "1",
        of: |s| Some(s.energy_audit_residual),
    },
];

/// Every score's (name, unit), in table order.
pub const NAMES_AND_UNITS: [(&str, &str); TABLE.len()] = {
    let mut out = [("", ""); TABLE.len()];
    let mut i = 0;
    while i < TABLE.len() {
        out[i] = (TABLE[i].name, TABLE[i].unit);
        i += 1;
    }
    out
};

/// The score of a name.
pub fn find(name: &str) -> Option<&'static Score> {
    TABLE.iter().find(|s| s.name == name)
}

/// The unit of a named score ("" for a name that is not a score).
pub fn unit(name: &str) -> &'static str {
    find(name).map_or("", |s| s.unit)
}

/// The value of a named score for a run's summary; `None` for a name that
/// is not a score.
pub fn value(s: &Summary, name: &str) -> Option<f64> {
    find(name).and_then(|score| (score.of)(s))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_and_found() {
        for (i, s) in TABLE.iter().enumerate() {
            assert_eq!(find(s.name).map(|f| f.name), Some(s.name));
            assert!(TABLE[..i].iter().all(|t| t.name != s.name), "{}", s.name);
            assert_eq!(NAMES_AND_UNITS[i], (s.name, s.unit));
            assert_eq!(unit(s.name), s.unit);
        }
        assert!(find("no_such_score").is_none());
        assert_eq!(unit("no_such_score"), "");
        assert_eq!(unit("peak_current_a"), "A");
    }
}
