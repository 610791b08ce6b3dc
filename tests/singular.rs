//! Near the singular position: results converge as the reach margin at the
//! start shrinks, and a run that reaches the hard limit reports it at the
//! right time.

use vamp::config::Model;
use vamp::sim::simulate;
use vamp::Status;

/// `case` with mechanism.l2 chosen so that the reach margin at the released
/// initial state (the beam at rest in its deflection, the nearest the dyad
/// comes to its extended singular position) is `margin`.
fn at_margin(case: &str, margin: f64, extra: &[&str]) -> Model {
    let m = vamp::cases::case(case).unwrap();
    let mech = &m.mechanism;
    let reach =
        (mech.pivot_offset.powi(2) + (mech.pivot_height - m.initial.w_attach).powi(2)).sqrt();
    let l2 = reach + margin - mech.l1;
    let mut sets = vec![format!("mechanism.l2={l2:?}")];
    sets.extend(extra.iter().map(|s| s.to_string()));
    let m = m.with_overrides(&sets).unwrap();
    m.validate().unwrap();
    m
}

fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
}

/// Margins 10 mm, 1 mm and 0.1 mm at the start (the dyad's nearest approach
/// to the singularity: the beam is released from rest there and the
/// resistor damps every later swing). At each margin the run is converged
/// in the sense of MODEL.md section 6 (a 10x tighter tolerance moves w_a by
/// less than 1e-4 of its peak), the audit closes and the least margin is
/// the one at the start; and as the margin shrinks the result converges:
/// each tenfold step changes the decay rate by less than half as much as
/// the step before. (The w_a histories themselves are not compared across
/// margins: l2 sets the dyad's ratio at rest and so the frequency, and the
/// phase drift over a run says nothing about convergence.)
#[test]
fn results_converge_as_the_margin_at_the_start_shrinks() {
    for case in ["inertial-resistor", "inertia-free-resistor"] {
        let mut runs = Vec::new();
        for margin in [1e-2, 1e-3, 1e-4] {
            // the limit well below the smallest margin, so every run is free
            let m = at_margin(
                case,
                margin,
                &["simulation.duration=2", "simulation.limit_tolerance=1e-7"],
            );
            let r = simulate(&m).unwrap();
            let fine = simulate(&m.with_overrides(&["solver.tolerance=1e-8"]).unwrap()).unwrap();
            assert_eq!(r.summary.status, Status::Ok, "{case} at {margin} m");
            let peak = r.series.w_attach.iter().fold(0.0f64, |a, b| a.max(b.abs()));
            let moved = max_abs_diff(&r.series.w_attach, &fine.series.w_attach);
            assert!(
                moved < 1e-4 * peak,
                "{case} at {margin} m: not converged, w_a moved {moved:e} of peak {peak:e}"
            );
            assert!(
                r.summary.energy_audit_residual < 1e-6,
                "{case} at {margin} m"
            );
            assert!(
                (r.summary.min_reach_margin - margin).abs() < 1e-9,
                "{case}: least margin {} for a start at {margin}",
                r.summary.min_reach_margin
            );
            runs.push(r);
        }
        let rate = |k: usize| runs[k].summary.decay_rate_energy.unwrap();
        let (d1, d2) = ((rate(1) - rate(0)).abs(), (rate(2) - rate(1)).abs());
        assert!(
            d2 < 0.5 * d1,
            "{case}: decay rate {} -> {} -> {} does not settle",
            rate(0),
            rate(1),
            rate(2)
        );
    }
}

/// A dyad released away from the singularity (the beam lifted, rest margin
/// 10 mm) swings into the hard limit on its first downward swing. The run
/// stops there with status `limit`, its least margin is the limit
/// tolerance, and the limit time agrees with a run at a 100x tighter
/// solver.tolerance to 1e-6 s, a thousandth of the output step and a
/// hundredth of MODEL.md's event resolution (1e-4 s).
#[test]
fn a_run_reaching_the_limit_reports_it_at_the_right_time() {
    for case in [
        "inertia-free-open",
        "inertia-free-resistor",
        "inertial-open",
        "inertial-resistor",
    ] {
        let m = vamp::cases::case(case)
            .unwrap()
            .with_overrides(&[
                "mechanism.l2=0.21",
                "initial.w_attach=0.02",
                "simulation.duration=2",
            ])
            .unwrap();
        m.validate().unwrap();
        let tight = m
            .with_overrides(&[format!("solver.tolerance={:?}", m.solver.tolerance / 100.0)])
            .unwrap();
        let (r, t) = (simulate(&m).unwrap(), simulate(&tight).unwrap());
        for run in [&r, &t] {
            assert_eq!(run.summary.status, Status::Limit, "{case}");
            assert!(
                (run.summary.min_reach_margin - m.simulation.limit_tolerance).abs() < 1e-12,
                "{case}: stopped at margin {}",
                run.summary.min_reach_margin
            );
        }
        let (a, b) = (r.summary.limit_time.unwrap(), t.summary.limit_time.unwrap());
        assert!(a > 0.0 && a < 1.0, "{case}: limit at {a} s");
        assert!(
            (a - b).abs() < 1e-6,
            "{case}: limit at {a} s, at a 100x tighter tolerance {b} s"
        );
    }
}
