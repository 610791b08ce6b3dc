//! The range-threshold controller: its decisions from known extrema, the
//! cycloidal ramp, and its guarantees over whole controlled runs; and a
//! caller's own controller injected into the simulator.

use vamp::cases::case;
use vamp::config::ControllerConfig;
use vamp::control::{ArmState, Controller, Extremum, Fixed, RangeThreshold};
use vamp::sim::{simulate, simulate_controlled, RunOptions, Status};
use vamp::Model;

fn controller() -> RangeThreshold {
    let c = ControllerConfig::default(); // threshold 0.16, step 0.002, rate 0.01, margin 0.001, l2_min 0.201
    RangeThreshold::new(0.2, 0.224, &c, 0.0)
}

fn ext(time: f64, phi1: f64, reach_peak: f64) -> Extremum {
    Extremum {
        time,
        phi1,
        reach_peak,
    }
}

#[test]
fn no_ramp_while_the_swing_is_above_the_threshold() {
    let mut c = controller();
    assert!(!c.on_extremum(ext(0.3, 0.2, 0.40)));
    assert!(!c.on_extremum(ext(0.6, 0.0, 0.40)));
    // swing 0.15 < 0.16 starts a ramp
    assert!(c.on_extremum(ext(0.9, 0.15, 0.40)));
    assert_eq!(c.ramp_starts(), &[0.9]);
}

#[test]
fn the_ramp_is_cycloidal_and_one_at_a_time() {
    let mut c = controller();
    assert!(c.on_extremum(ext(1.0, 0.1, 0.40)));
    let tr = 0.002 / 0.01;
    let a = c.arm(1.0);
    assert_eq!((a.l2, a.l2_dot, a.l2_ddot), (0.224, 0.0, 0.0));
    let mid = c.arm(1.0 + tr / 2.0);
    assert!((mid.l2 - 0.223).abs() < 1e-15);
    // peak rate of the cycloid: twice the mean
    assert!((mid.l2_dot + 2.0 * 0.01).abs() < 1e-12);
    let end = c.arm(1.0 + tr);
    assert!((end.l2 - 0.222).abs() < 1e-15 && end.l2_dot == 0.0);
    // rate and acceleration are continuous at both ends
    let e = 1e-7;
    assert!(c.arm(1.0 + e).l2_dot.abs() < 1e-8 && c.arm(1.0 + tr - e).l2_dot.abs() < 1e-8);
    assert!(c.arm(1.0 + e).l2_ddot.abs() < 1e-4 && c.arm(1.0 + tr - e).l2_ddot.abs() < 1e-4);
    // extrema during the ramp are recorded but take no decision
    assert!(c.is_moving(1.05));
    assert!(!c.on_extremum(ext(1.1, 0.1, 0.40)));
    // ... and serve as the previous extremum of the next decision
    assert!(!c.on_extremum(ext(1.3, 0.3, 0.40)));
    assert!(c.on_extremum(ext(1.5, 0.35, 0.40)));
    assert_eq!(c.ramp_starts().len(), 2);
}

#[test]
fn never_below_l2_min() {
    let mut c = controller();
    let mut t = 0.0;
    for _ in 0..40 {
        t += 0.5;
        c.on_extremum(ext(t, 0.0, 0.30));
    }
    // (0.224 - 0.201) / 0.002 = 11.5: eleven ramps, then no more
    assert_eq!(c.ramp_starts().len(), 11);
    assert!(c.arm(t + 1.0).l2 >= 0.201);
}

#[test]
fn keeps_the_margin_against_the_peak_reach_of_the_last_cycle() {
    let mut c = controller();
    // after a step the arms reach 0.2 + 0.222 = 0.422; margin 0.001 allows a peak of 0.421
    assert!(!c.on_extremum(ext(0.3, 0.0, 0.4215)));
    // the peak of the interval before the previous one still counts
    assert!(!c.on_extremum(ext(0.6, 0.0, 0.41)));
    assert!(c.on_extremum(ext(0.9, 0.0, 0.41)));
}

#[test]
fn controlled_runs_respect_threshold_l2_min_and_margin() {
    for (name, threshold) in [("inertial-control", 0.12), ("inertia-free-control", 0.16)] {
        let m = case(name).unwrap();
        let r = simulate(&m).unwrap();
        assert_eq!(r.summary.status, Status::Ok);
        let s = &r.series;
        let starts = &r.summary.ramp_starts;
        assert!(!starts.is_empty(), "{name} never ramps");
        assert!(s.l2.iter().all(|&l| l >= m.controller.l2_min));
        // l2 never grows
        assert!(s.l2.windows(2).all(|w| w[1] <= w[0] + 1e-15));
        let tr = m.controller.step / m.controller.rate;
        assert!(starts.windows(2).all(|w| w[1] - w[0] >= tr));
        let dt = m.simulation.output_step;
        for &t0 in starts {
            // the joint-1 extrema before the start, from the output grid
            let k0 = (t0 / dt).round() as usize;
            let mut ext = vec![k0];
            let mut k = k0;
            while ext.len() < 3 && k > 1 {
                k -= 1;
                if (s.phi1[k] - s.phi1[k - 1]) * (s.phi1[k + 1] - s.phi1[k]) <= 0.0 && k + 2 < k0 {
                    ext.push(k);
                }
            }
            if ext.len() < 2 {
                continue;
            }
            let swing = (s.phi1[ext[0]] - s.phi1[ext[1]]).abs();
            assert!(
                swing < threshold + 1e-4,
                "{name}: ramp at {t0} with swing {swing}"
            );
            // the reach over the previous cycle, and the arms after the step
            let from = *ext.last().unwrap();
            let reach_peak = (from..=k0)
                .map(|k| {
                    m.mechanism
                        .pivot_offset
                        .hypot(s.w_attach[k] - m.mechanism.pivot_height)
                })
                .fold(0.0, f64::max);
            let l2_after = s.l2[k0] - m.controller.step;
            assert!(
                m.mechanism.l1 + l2_after - reach_peak >= m.controller.margin - 1e-6,
                "{name}: ramp at {t0} leaves margin {}",
                m.mechanism.l1 + l2_after - reach_peak
            );
        }
    }
}

/// A caller's own controller: one cycloidal ramp of `step` metres over
/// `duration` seconds from `start`, watching no extrema.
struct OneRamp {
    l2: f64,
    step: f64,
    start: f64,
    duration: f64,
    starts: Vec<f64>,
}

impl Controller for OneRamp {
    fn arm(&self, t: f64) -> ArmState {
        let s = ((t - self.start) / self.duration).clamp(0.0, 1.0);
        let tau = std::f64::consts::TAU;
        let moving = t > self.start && t < self.start + self.duration;
        ArmState {
            l2: self.l2 - self.step * (s - (tau * s).sin() / tau),
            l2_dot: if moving {
                -self.step / self.duration * (1.0 - (tau * s).cos())
            } else {
                0.0
            },
            l2_ddot: if moving {
                -self.step / (self.duration * self.duration) * tau * (tau * s).sin()
            } else {
                0.0
            },
        }
    }
    fn is_moving(&self, t: f64) -> bool {
        t >= self.start && t < self.start + self.duration
    }
    fn next_breakpoint(&self, t: f64) -> Option<f64> {
        [self.start, self.start + self.duration]
            .into_iter()
            .find(|&b| b > t)
    }
    fn watches_extrema(&self) -> bool {
        false
    }
    fn on_extremum(&mut self, _ext: Extremum) -> bool {
        false
    }
    fn ramp_starts(&self) -> &[f64] {
        &self.starts
    }
}

fn short(name: &str) -> Model {
    case(name)
        .unwrap()
        .with_overrides(&["simulation.duration=2.0"])
        .unwrap()
}

/// The built-in controllers, made by the caller, give the runs that
/// `controller.kind` gives, to the last bit.
#[test]
fn built_in_controllers_injected_by_the_caller_run_as_the_model_names_them() {
    let fixed = short("inertia-free-resistor");
    let own = simulate_controlled(&fixed, RunOptions::default(), &|m: &Model, _| {
        Box::new(Fixed { l2: m.mechanism.l2 })
    })
    .unwrap();
    assert_eq!(
        own.series.w_attach,
        simulate(&fixed).unwrap().series.w_attach
    );

    let ctl = short("inertia-free-control");
    let own = simulate_controlled(&ctl, RunOptions::default(), &|m: &Model, phi1_0| {
        Box::new(RangeThreshold::new(
            m.mechanism.l1,
            m.mechanism.l2,
            &m.controller,
            phi1_0,
        ))
    })
    .unwrap();
    let reference = simulate(&ctl).unwrap();
    assert!(!reference.summary.ramp_starts.is_empty());
    assert_eq!(own.summary.ramp_starts, reference.summary.ramp_starts);
    assert_eq!(own.series.w_attach, reference.series.w_attach);
}

/// A controller of the caller's own runs under the same audit: its length
/// schedule is what the series records, the actuator does work, and the
/// energy balance closes below MODEL.md's 1e-6 of E(0).
#[test]
fn a_callers_own_controller_is_followed_and_audited() {
    let m = short("inertia-free-resistor");
    let l2 = m.mechanism.l2;
    let make = |_: &Model, _| -> Box<dyn Controller> {
        Box::new(OneRamp {
            l2,
            step: 0.002,
            start: 0.5,
            duration: 0.2,
            starts: vec![0.5],
        })
    };
    let run = simulate_controlled(&m, RunOptions::default(), &make).unwrap();
    let s = &run.summary;
    assert_eq!(s.status, Status::Ok, "{:?}", s.reason);
    assert!((s.final_l2 - (l2 - 0.002)).abs() < 1e-15, "{}", s.final_l2);
    assert!(s.actuator_work_j.abs() > 1e-6, "{}", s.actuator_work_j);
    assert!(
        s.energy_audit_residual < 1e-6,
        "{}",
        s.energy_audit_residual
    );
    let schedule = make(&m, 0.0);
    for (t, l) in run.series.t.iter().zip(&run.series.l2) {
        assert!((l - schedule.arm(*t).l2).abs() < 1e-15, "l2 {l} at t = {t}");
    }
}
