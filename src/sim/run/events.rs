//! Event location on an accepted step: the dense output of the functionals,
//! the hard limit (with interior minima of the margin), reach peaks and the
//! joint-1 extrema that drive the controller, then the step's output rows.

use super::stepper::Driver;
use crate::control::Extremum;
use crate::model::mechanism::Look;
use crate::sim::integrator::dense_value;
use crate::sim::system::Probe;
use crate::sim::Cause;

/// The most samples the event scan takes on one step: a step of ordinary
/// length takes a few dozen.
const MAX_SCAN_SAMPLES: usize = 1 << 16;

/// Scalar dense output of one functional over a step.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Dense4 {
    y0: f64,
    y1: f64,
    d2: f64,
    d3: f64,
}

impl Dense4 {
    fn at(&self, theta: f64) -> f64 {
        dense_value(self.y0, self.y1, self.d2, self.d3, theta)
    }
}

impl Driver {
    /// [`Driver::look`] without the joint-1 angle (zero, or NaN where the
    /// arms cannot reach): the event scan's samples.
    fn scan_look(&self, pr: &Probe, t: f64) -> Look {
        match self.system.transmission.dyad() {
            Some(d) => {
                let arm = self.system.controller.arm(t);
                crate::sim::lean::dyad_look(d, self.system.x_a, pr.w, pr.wd, &arm)
            }
            None => self.look(pr, t),
        }
    }

    /// Margin, reach and joint-1 motion from the functionals at time t.
    pub(super) fn look(&self, pr: &Probe, t: f64) -> Look {
        let arm = self.system.controller.arm(t);
        self.system
            .transmission
            .look(self.system.x_a, pr.w, pr.wd, &arm)
    }

    /// Scalar dense outputs of the functionals over the last step.
    fn dense_probe(&self, t1: f64) -> [Dense4; 5] {
        let sys = &self.system;
        let p0 = self.pr;
        let p1 = sys.probe(t1, &self.rodas.y1);
        // dense coefficients are increments: no constant term
        let d2 = sys.probe_linear(&self.rodas.dense[0]);
        let d3 = sys.probe_linear(&self.rodas.dense[1]);
        let f = |g: fn(&Probe) -> f64| Dense4 {
            y0: g(&p0),
            y1: g(&p1),
            d2: g(&d2),
            d3: g(&d3),
        };
        [
            f(|p| p.w),
            f(|p| p.wd),
            f(|p| p.p),
            f(|p| p.e[0]),
            f(|p| p.e[1]),
        ]
    }

    fn probe_at(d: &[Dense4; 5], theta: f64) -> Probe {
        Probe {
            w: d[0].at(theta),
            wd: d[1].at(theta),
            p: d[2].at(theta),
            e: [d[3].at(theta), d[4].at(theta)],
        }
    }

    /// Dense state at fraction theta of the last step, into `ydense`.
    fn dense_state(&mut self, theta: f64) {
        let (y1, [d2, d3]) = (&self.rodas.y1, &self.rodas.dense);
        if theta == 1.0 {
            self.ydense.copy_from_slice(y1);
            return;
        }
        let n = self.ydense.len();
        let states = self.ydense[..n]
            .iter_mut()
            .zip(&self.y[..n])
            .zip(&y1[..n])
            .zip(&d2[..n])
            .zip(&d3[..n]);
        for ((((o, &a), &b), &c), &d) in states {
            *o = dense_value(a, b, c, d, theta);
        }
    }

    /// Bisection for the root of `f(theta)` in [a, b] with f(a) f(b) <= 0.
    fn bisect(mut a: f64, mut b: f64, fa: f64, f: impl Fn(f64) -> f64) -> f64 {
        let mut sa = fa.signum();
        for _ in 0..60 {
            let m = 0.5 * (a + b);
            let fm = f(m);
            if fm == 0.0 {
                return m;
            }
            if fm.signum() == sa {
                a = m;
                sa = fm.signum();
            } else {
                b = m;
            }
            if b - a < 1e-15 {
                break;
            }
        }
        0.5 * (a + b)
    }

    /// Scan an accepted step for events, write its output rows and advance.
    pub(super) fn finish_step(&mut self, t: f64, t1: f64, watches: bool) {
        let h = t1 - t;
        let dp = self.dense_probe(t1);
        let look_at = |drv: &Driver, theta: f64| -> Look {
            drv.scan_look(&Self::probe_at(&dp, theta), t + theta * h)
        };
        // sample points: at most 1e-3 s and the output step apart
        let spacing = self.dt_out.min(1.0e-3);
        // (bounded, so that an absurdly long step cannot stall the scan)
        let m = ((h / spacing * (1.0 - 1e-12)).ceil() as usize).clamp(1, MAX_SCAN_SAMPLES);
        let mut prev_theta = 0.0;
        let mut prev = look_at(self, 0.0);
        let mut cut: Option<f64> = None; // truncate the step here (ramp start)
        let mut limit: Option<f64> = None;
        'scan: for j in 1..=m {
            let theta = j as f64 / m as f64;
            let cur = look_at(self, theta);
            // hard limit: at the sample, or at an interior minimum of the margin
            let mut lim_bracket = None;
            if cur.margin < self.limit_tol || !cur.phi1.is_finite() {
                lim_bracket = Some((prev_theta, theta));
            } else if prev.margin_rate < 0.0 && cur.margin_rate > 0.0 {
                let tm = Self::bisect(prev_theta, theta, prev.margin_rate, |th| {
                    look_at(self, th).margin_rate
                });
                let lm = look_at(self, tm);
                self.min_margin = self.min_margin.min(lm.margin);
                if lm.margin < self.limit_tol {
                    lim_bracket = Some((prev_theta, tm));
                }
            }
            if let Some((a, b)) = lim_bracket {
                let tol = self.limit_tol;
                let th = Self::bisect(a, b, prev.margin - tol, |th| look_at(self, th).margin - tol);
                limit = Some(th);
                break 'scan;
            }
            self.min_margin = self.min_margin.min(cur.margin);
            // reach peaks at turning points of w_a
            let mut turn: Option<(f64, f64)> = None;
            if prev.wd * cur.wd < 0.0 {
                let tr = Self::bisect(prev_theta, theta, prev.wd, |th| look_at(self, th).wd);
                turn = Some((tr, look_at(self, tr).reach));
            }
            // joint-1 extrema
            if watches && cur.phi1_dot != 0.0 {
                let s = cur.phi1_dot.signum();
                if self.phi1_sign != 0.0 && s != self.phi1_sign {
                    let te = Self::bisect(prev_theta, theta, prev.phi1_dot, |th| {
                        look_at(self, th).phi1_dot
                    });
                    let le = self.look(&Self::probe_at(&dp, te), t + te * h);
                    let mut peak = self.reach_peak.max(prev.reach).max(le.reach);
                    if let Some((tr, r)) = turn {
                        if tr <= te {
                            peak = peak.max(r);
                            turn = None;
                        }
                    }
                    let started = self.system.controller.on_extremum(Extremum {
                        time: t + te * h,
                        phi1: le.phi1,
                        reach_peak: peak,
                    });
                    self.reach_peak = le.reach;
                    self.phi1_sign = s;
                    if started {
                        cut = Some(te);
                        break 'scan;
                    }
                }
                self.phi1_sign = s;
            }
            if let Some((_, r)) = turn {
                self.reach_peak = self.reach_peak.max(r);
            }
            self.reach_peak = self.reach_peak.max(cur.reach);
            prev = cur;
            prev_theta = theta;
        }
        let end_theta = limit.or(cut).unwrap_or(1.0);
        let t_stop = if end_theta == 1.0 {
            t1
        } else {
            t + end_theta * h
        };
        // output rows in (t, t_stop]
        while self.next_out < self.n_out {
            let to = self.next_out as f64 * self.dt_out;
            if to > t_stop + 1e-9 * self.dt_out {
                break;
            }
            let theta = ((to - t) / h).clamp(0.0, 1.0);
            self.dense_state(theta);
            let pr = Self::probe_at(&dp, theta);
            let yd = std::mem::take(&mut self.ydense);
            self.record(to, Some(&yd), &pr);
            self.ydense = yd;
            self.next_out += 1;
        }
        if end_theta < 1.0 {
            self.dense_state(end_theta);
            std::mem::swap(&mut self.y, &mut self.ydense);
            self.t = t_stop;
            self.pr = Self::probe_at(&dp, end_theta);
            if let Some(_th) = limit {
                self.min_margin = self.min_margin.min(self.limit_tol);
                self.limit_time = Some(t_stop);
                self.fail(Cause::Limit {
                    time: t_stop,
                    tolerance: self.limit_tol,
                });
            }
        } else {
            std::mem::swap(&mut self.y, &mut self.rodas.y1);
            self.t = t1;
            self.pr = if self.flush_negligible() {
                self.system.probe(self.t, &self.y)
            } else {
                // the step's end, unchanged: its functionals were taken for the dense output
                Probe {
                    w: dp[0].y1,
                    wd: dp[1].y1,
                    p: dp[2].y1,
                    e: [dp[3].y1, dp[4].y1],
                }
            };
        }
        if self.y.iter().any(|v| !v.is_finite()) {
            self.fail(Cause::NonFinite { time: self.t });
        }
    }
}
