//! The RODAS integrator on problems with exact solutions: its order of
//! accuracy and its stability on stiff modes.

use vamp::sim::integrator::{dense_value, OutsideDomain, Rodas, StiffSystem};

/// y'' + 2 zeta w y' + w^2 y = 0 plus a stiff decoupled mode z' = -lambda z,
/// with a dense 3x3 solve for W.
struct Oscillator {
    w: f64,
    zeta: f64,
    lambda: f64,
    winv: [[f64; 3]; 3],
    scale: Vec<f64>,
}

impl StiffSystem for Oscillator {
    fn len(&self) -> usize {
        3
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), OutsideDomain> {
        dy[0] = y[1];
        dy[1] = -self.w * self.w * y[0] - 2.0 * self.zeta * self.w * y[1];
        dy[2] = -self.lambda * y[2];
        Ok(())
    }
    fn prepare(
        &mut self,
        _t: f64,
        _y: &[f64],
        s: f64,
        dfdt: &mut [f64],
    ) -> Result<(), OutsideDomain> {
        dfdt.iter_mut().for_each(|v| *v = 0.0);
        let (a, b) = (self.w * self.w, 2.0 * self.zeta * self.w);
        // W = [[s, -1, 0], [a, s + b, 0], [0, 0, s + lambda]]
        let det = s * (s + b) + a;
        self.winv = [
            [(s + b) / det, 1.0 / det, 0.0],
            [-a / det, s / det, 0.0],
            [0.0, 0.0, 1.0 / (s + self.lambda)],
        ];
        Ok(())
    }
    fn solve(&self, x: &mut [f64]) {
        let v = [x[0], x[1], x[2]];
        for i in 0..3 {
            x[i] = (0..3).map(|j| self.winv[i][j] * v[j]).sum();
        }
    }
    fn error_scale(&self) -> &[f64] {
        &self.scale
    }
}

fn exact(o: &Oscillator, t: f64) -> f64 {
    let wd = o.w * (1.0 - o.zeta * o.zeta).sqrt();
    let s = o.zeta * o.w;
    (-s * t).exp() * ((wd * t).cos() + s / wd * (wd * t).sin())
}

fn error_with_steps(steps: usize) -> (f64, f64) {
    let mut o = Oscillator {
        w: 2.0 * std::f64::consts::PI,
        zeta: 0.05,
        lambda: 1.0e7,
        winv: [[0.0; 3]; 3],
        scale: vec![1.0; 3],
    };
    let mut r = Rodas::new(3);
    let mut y = vec![1.0, 0.0, 1.0];
    let h = 1.0 / steps as f64;
    let mut t = 0.0;
    let mut dense_err: f64 = 0.0;
    for _ in 0..steps {
        r.attempt(&mut o, t, &y, h).unwrap();
        let mid = dense_value(y[0], r.y1[0], r.dense[0][0], r.dense[1][0], 0.5);
        dense_err = dense_err.max((mid - exact(&o, t + 0.5 * h)).abs());
        y.copy_from_slice(&r.y1);
        t += h;
    }
    // the stiff mode is damped out (L-stability), not amplified
    assert!(y[2].abs() < 1e-6, "stiff component {}", y[2]);
    ((y[0] - exact(&o, 1.0)).abs(), dense_err)
}

#[test]
fn fourth_order_accuracy_and_third_order_dense_output() {
    let (e1, d1) = error_with_steps(50);
    let (e2, d2) = error_with_steps(100);
    let (e3, d3) = error_with_steps(200);
    let p1 = (e1 / e2).log2();
    let p2 = (e2 / e3).log2();
    assert!(
        p1 > 3.7 && p2 > 3.7,
        "observed orders {p1}, {p2} (errors {e1:e} {e2:e} {e3:e})"
    );
    // the interpolant's local error falls at least like h^3
    assert!(
        (d1 / d2).log2() > 2.7 && (d2 / d3).log2() > 2.7,
        "dense {d1:e} {d2:e} {d3:e}"
    );
}
