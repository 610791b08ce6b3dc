//! Stiff time integration: the L-stable, stiffly accurate Rosenbrock method
//! RODAS (order 4, embedded order 3, dense output of order 3) of Hairer and
//! Wanner, "Solving ODEs II", section VI.4, with the coefficients of their
//! `rodas.f`.
//!
//! A Rosenbrock method needs one linear solve with `W = I/(h gamma) - J` per
//! stage and no Newton iteration. The system supplies the Jacobian
//! factorisation through [`StiffSystem::prepare`], so structure (here: a
//! block-diagonal modal part plus a low-rank coupling) can be exploited.

/// The failure of one right-hand-side evaluation (the state is outside the
/// domain of the model, for example a dyad that cannot be assembled).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OutsideDomain;

/// A stiff ODE `y' = f(t, y)` with a solver for `(I/(h gamma) - df/dy) x = b`.
pub trait StiffSystem {
    /// Number of states.
    fn len(&self) -> usize;
    /// Whether the system has no states.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Evaluate `dy = f(t, y)`.
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), OutsideDomain>;
    /// Form and factorise `W = sigma I - df/dy` at `(t, y)` and write `df/dt` into `dfdt`.
    fn prepare(
        &mut self,
        t: f64,
        y: &[f64],
        sigma: f64,
        dfdt: &mut [f64],
    ) -> Result<(), OutsideDomain>;
    /// Overwrite `x` with `W^-1 x` for the last prepared `W`.
    fn solve(&self, x: &mut [f64]);
    /// Absolute error scale of each state (the local error allowed per step).
    fn error_scale(&self) -> &[f64];
    /// How many states the RMS error norm averages over: states that are
    /// identically zero (an unused quadrature) may be left out of the count.
    fn error_states(&self) -> usize {
        self.len()
    }
}

/// RODAS coefficients (Hairer & Wanner, rodas.f, METH = 1).
mod tableau {
    pub const GAMMA: f64 = 0.25;
    pub const C: [f64; 3] = [0.386, 0.21, 0.63];
    pub const D: [f64; 4] = [0.25, -0.1043, 0.1035, -0.03620000000000023];
    pub const A: [[f64; 4]; 4] = [
        [1.544, 0.0, 0.0, 0.0],
        [0.9466785280815826, 0.2557011698983284, 0.0, 0.0],
        [
            3.314825187068521,
            2.896124015972201,
            0.9986419139977817,
            0.0,
        ],
        [
            1.221224509226641,
            6.019134481288629,
            12.53708332932087,
            -0.687886036105895,
        ],
    ];
    pub const CC: [[f64; 5]; 5] = [
        [-5.6688, 0.0, 0.0, 0.0, 0.0],
        [-2.430093356833875, -0.2063599157091915, 0.0, 0.0, 0.0],
        [
            -0.1073529058151375,
            -9.594562251023355,
            -20.47028614809616,
            0.0,
            0.0,
        ],
        [
            7.496443313967647,
            -10.24680431464352,
            -33.99990352819905,
            11.7089089320616,
            0.0,
        ],
        [
            8.083246795921522,
            -7.981132988064893,
            -31.52159432874371,
            16.31930543123136,
            -6.058818238834054,
        ],
    ];
    pub const H2: [f64; 5] = [
        10.12623508344586,
        -7.487995877610167,
        -34.80091861555747,
        -7.992771707568823,
        1.025137723295662,
    ];
    pub const H3: [f64; 5] = [
        -0.6762803392801253,
        6.087714651680015,
        16.43084320892478,
        24.76722511418386,
        -6.594389125716872,
    ];
}

/// Work space and statistics of the RODAS integrator. All buffers are sized
/// once, so a step allocates nothing.
#[derive(Debug, Clone)]
pub struct Rodas {
    k: [Vec<f64>; 6],
    u: Vec<f64>,
    du: Vec<f64>,
    dfdt: Vec<f64>,
    /// Solution at the end of the last attempted step.
    pub y1: Vec<f64>,
    /// Dense-output coefficients of the last attempted step.
    pub dense: [Vec<f64>; 2],
    /// Right-hand-side evaluations so far.
    pub evaluations: usize,
}

impl Rodas {
    pub fn new(n: usize) -> Rodas {
        let v = || vec![0.0; n];
        Rodas {
            k: [v(), v(), v(), v(), v(), v()],
            u: v(),
            du: v(),
            dfdt: v(),
            y1: v(),
            dense: [v(), v()],
            evaluations: 0,
        }
    }

    /// Attempt one step of size `h` from `(t, y)`. On success `y1` and
    /// `dense` hold the result and the scaled RMS local error is returned.
    pub fn attempt<S: StiffSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &[f64],
        h: f64,
    ) -> Result<f64, OutsideDomain> {
        use tableau::*;
        let n = y.len();
        let sigma = 1.0 / (h * GAMMA);
        sys.prepare(t, y, sigma, &mut self.dfdt)?;
        sys.rhs(t, y, &mut self.du)?;
        self.evaluations += 1;
        for ((k, du), ft) in self.k[0].iter_mut().zip(&self.du).zip(&self.dfdt) {
            *k = du + h * D[0] * ft;
        }
        sys.solve(&mut self.k[0]);
        // stages 2..6: u_s = y + sum_j a_sj k_j (stage 6: u_5 + k_5); each
        // combination is one pass over the states, its terms added in the
        // order of the stages
        for s in 1..6 {
            let (done, rest) = self.k.split_at_mut(s);
            let ks = &mut rest[0];
            match s {
                1 => lincomb(&mut self.u, y, [A[0][0]], [&done[0]]),
                2 => lincomb(&mut self.u, y, [A[1][0], A[1][1]], [&done[0], &done[1]]),
                3 => lincomb(
                    &mut self.u,
                    y,
                    [A[2][0], A[2][1], A[2][2]],
                    [&done[0], &done[1], &done[2]],
                ),
                4 => lincomb(
                    &mut self.u,
                    y,
                    A[3],
                    [&done[0], &done[1], &done[2], &done[3]],
                ),
                _ => axpy(1.0, &done[4], &mut self.u),
            }
            let ts = if s < 4 { t + C[s - 1] * h } else { t + h };
            sys.rhs(ts, &self.u, &mut self.du)?;
            self.evaluations += 1;
            let c = |j: usize| CC[s - 1][j] / h;
            let hd = if s < 4 { Some(h * D[s]) } else { None };
            let du = &self.du;
            match (s, hd) {
                (1, Some(d)) => lincomb(ks, du, [d, c(0)], [&self.dfdt, &done[0]]),
                (2, Some(d)) => lincomb(ks, du, [d, c(0), c(1)], [&self.dfdt, &done[0], &done[1]]),
                (3, Some(d)) => lincomb(
                    ks,
                    du,
                    [d, c(0), c(1), c(2)],
                    [&self.dfdt, &done[0], &done[1], &done[2]],
                ),
                (4, _) => lincomb(
                    ks,
                    du,
                    [c(0), c(1), c(2), c(3)],
                    [&done[0], &done[1], &done[2], &done[3]],
                ),
                _ => lincomb(
                    ks,
                    du,
                    [c(0), c(1), c(2), c(3), c(4)],
                    [&done[0], &done[1], &done[2], &done[3], &done[4]],
                ),
            }
            sys.solve(ks);
        }
        // the solution adds k6; k6 itself is the error estimate
        let scale = sys.error_scale();
        let mut err = 0.0;
        for i in 0..n {
            self.y1[i] = self.u[i] + self.k[5][i];
            let e = self.k[5][i] / scale[i];
            err += e * e;
        }
        let [d2, d3] = &mut self.dense;
        let [k0, k1, k2, k3, k4, _] = &self.k;
        let ks = [&k0[..n], &k1[..n], &k2[..n], &k3[..n], &k4[..n]];
        for (i, (a, b)) in d2[..n].iter_mut().zip(d3[..n].iter_mut()).enumerate() {
            let (mut s2, mut s3) = (0.0, 0.0);
            for j in 0..5 {
                s2 += H2[j] * ks[j][i];
                s3 += H3[j] * ks[j][i];
            }
            *a = s2;
            *b = s3;
        }
        let err = (err / sys.error_states() as f64).sqrt();
        if err.is_finite() && self.y1.iter().all(|v| v.is_finite()) {
            Ok(err)
        } else {
            Err(OutsideDomain)
        }
    }
}

/// `out = base + sum_j a_j x_j`, the terms added in order (the same
/// rounding as a sequence of [`axpy`] calls), in one pass.
#[inline]
fn lincomb<const M: usize>(out: &mut [f64], base: &[f64], a: [f64; M], x: [&[f64]; M]) {
    let n = out.len();
    let base = &base[..n];
    let x: [&[f64]; M] = std::array::from_fn(|j| &x[j][..n]);
    for (i, (o, b)) in out.iter_mut().zip(base).enumerate() {
        let mut acc = *b;
        for j in 0..M {
            acc += a[j] * x[j][i];
        }
        *o = acc;
    }
}

/// `y += a x`
#[inline]
fn axpy(a: f64, x: &[f64], y: &mut [f64]) {
    for (yi, xi) in y.iter_mut().zip(x) {
        *yi += a * xi;
    }
}

/// Evaluate the dense output of a step `y0 -> y1` at fraction `theta` of it:
/// `y = (1 - theta) y0 + theta (y1 + (1 - theta)(d2 + theta d3))`.
#[inline]
pub fn dense_value(y0: f64, y1: f64, d2: f64, d3: f64, theta: f64) -> f64 {
    let t1 = 1.0 - theta;
    t1 * y0 + theta * (y1 + t1 * (d2 + theta * d3))
}
