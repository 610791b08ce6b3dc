//! Reduction of the beam to the few coordinates that carry the response.
//!
//! The transmission acts on the beam at one coordinate, the attachment `w_a`,
//! and the other loads (the releasing force, the harmonic force, the weight)
//! at fixed nodes. The reduced basis keeps, in the bare beam's modal
//! coordinates,
//!
//! - the lowest modes of the beam carrying the transmission's added mass at
//!   rest at the attachment (for the inertia-free dyad, the bare beam's own
//!   modes; as the added mass grows they approach the modes with `w_a`
//!   held, those of a Craig-Bampton basis);
//! - the static shape `K^-1 e_a` of a force at the attachment, so that the
//!   attachment's static flexibility is exact (the static correction of the
//!   truncated modes);
//! - the static shape of every other load, so that the initial deflection,
//!   the weight and the quasi-static part of the harmonic force are exact.
//!
//! The basis is mass-orthonormalised and the reduced stiffness diagonalised,
//! so the reduced beam is again a set of uncoupled mass-normalised modes
//! (`eta'' + D eta' + Omega^2 eta = ...`) with Rayleigh damping
//! `a + b omega^2`: the coupled system of [`super::system`] runs on it
//! unchanged, every key of the model included. Its energy, losses and audit
//! are those of the reduced beam, a Rayleigh-Ritz model of the full one. The
//! error against the full model is held below MODEL.md's accuracy by the
//! tests (`tests/reduction.rs`).

use nalgebra::{DMatrix, DVector, SymmetricEigen};

/// Fewest modes of the loaded beam kept.
pub const MODES: usize = 3;
/// Share of a load's static attachment displacement that the truncated
/// modes may carry. Their free vibration from the initial shape is what
/// the reduction loses: at 1.5e-4 it put `w_a` off by up to 8.5e-5 of its
/// peak (next to MODEL.md's 1e-4) and the current by 7e-3; at 5e-5, by
/// 1.6e-5 and 1.5e-3, for 4 to 11 % more instructions.
pub const TRUNCATION: f64 = 5.0e-5;
/// Every loaded mode below this multiple of a harmonic force's frequency
/// is kept: a truncated mode then responds to the force at most
/// `1 / (1 - 1/5^2) = 1.04` times its static share, which the static
/// correction carries, where a mode near the force's frequency is
/// amplified up to `1 / (2 zeta)` times and must be kept (a force at the
/// bare beam's fifth mode, 64 Hz, from rest: 1.3e-3 of the peak `w_a` with
/// three modes, 4e-6 with this cover).
pub const FORCED_COVER: f64 = 5.0;

/// A reduced beam: its modes as combinations of the full model's modes.
#[derive(Debug, Clone)]
pub struct Reduction {
    /// Circular frequencies of the reduced modes, ascending, rad/s.
    pub omega: Vec<f64>,
    /// Columns: the reduced modes in the full model's (mass-normalised)
    /// modal coordinates; mass-orthonormal and stiffness-orthogonal.
    pub basis: DMatrix<f64>,
}

impl Reduction {
    /// Number of reduced modes.
    pub fn len(&self) -> usize {
        self.omega.len()
    }

    /// Whether no mode is kept.
    pub fn is_empty(&self) -> bool {
        self.omega.is_empty()
    }

    /// A full modal vector (a load's or a state's modal components) in the
    /// reduced modes: `basis^T v` (the modal mass is the identity).
    pub fn project(&self, v: &[f64]) -> Vec<f64> {
        let v = DVector::from_column_slice(v);
        (self.basis.transpose() * v).iter().copied().collect()
    }

    /// The full modal vector of a reduced one: `basis x`.
    pub fn expand(&self, x: &[f64]) -> Vec<f64> {
        let x = DVector::from_column_slice(x);
        (&self.basis * x).iter().copied().collect()
    }
}

/// Reduction of a beam with modal frequencies `omega`, coupled at the
/// coordinate whose mode values are `u`, where the transmission adds the
/// mass `added_mass` at rest, loaded at coordinates whose modal loads are
/// `loads` (zero vectors are ignored). The basis: the static shape of a
/// force at the attachment, the lowest `modes` modes of the beam carrying
/// the added mass (and every one of them whose circular frequency is below
/// `cover`, rad/s: a harmonic force's band), and the static shapes of the
/// loads. When the basis would be as large as the beam, the beam is
/// returned unreduced (its own modes).
pub fn reduce(
    omega: &[f64],
    u: &[f64],
    added_mass: f64,
    loads: &[&[f64]],
    modes: usize,
    cover: f64,
) -> Reduction {
    let n = omega.len();
    let identity = || Reduction {
        omega: omega.to_vec(),
        basis: DMatrix::identity(n, n),
    };
    if modes + 1 >= n {
        return identity();
    }
    let w2 = DVector::from_iterator(n, omega.iter().map(|w| w * w));
    let statics = |v: &[f64]| DVector::from_iterator(n, (0..n).map(|k| v[k] / w2[k]));
    // the loaded beam's modes: K x = lambda (I + m u u^T) x, through the
    // Cholesky factor of the mass
    let uu = DVector::from_column_slice(u);
    let mass = DMatrix::identity(n, n) + &uu * uu.transpose() * added_mass.max(0.0);
    let chol = mass
        .clone()
        .cholesky()
        .expect("the loaded mass is positive definite");
    let l = chol.l();
    let linv = l
        .clone()
        .try_inverse()
        .expect("a Cholesky factor is invertible");
    let c = &linv * DMatrix::from_diagonal(&w2) * linv.transpose();
    let c = (&c + c.transpose()) * 0.5;
    let eig = SymmetricEigen::new(c);
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
    let modal = |i: usize| linv.transpose() * eig.eigenvectors.column(i);
    // how much of each load's static attachment displacement the loaded
    // modes beyond the first m carry: what a truncation after m modes
    // leaves to the static correction alone
    let modes = {
        let phis: Vec<DVector<f64>> = order.iter().map(|&i| modal(i)).collect();
        let below = order
            .iter()
            .filter(|&&i| eig.eigenvalues[i].max(0.0).sqrt() < cover)
            .count();
        let mut keep = modes.max(below).min(n - 1);
        for v in loads.iter().copied().chain(std::iter::once(u)) {
            if v.iter().all(|x| *x == 0.0) {
                continue;
            }
            let sv = statics(v);
            let msv = &mass * &sv;
            let c: Vec<f64> = phis
                .iter()
                .map(|p| (p.dot(&uu) * p.dot(&msv)).abs())
                .collect();
            let total: f64 = c.iter().sum();
            let mut tail = total;
            let mut m = 0;
            while m < c.len() && tail > TRUNCATION * total {
                tail -= c[m];
                m += 1;
            }
            keep = keep.max(m);
        }
        keep.min(n - 1)
    };
    let mut candidates: Vec<DVector<f64>> = vec![statics(u)];
    candidates.extend(order.iter().take(modes).map(|&i| modal(i)));
    for v in loads {
        if v.iter().any(|x| *x != 0.0) {
            candidates.push(statics(v));
        }
    }
    // mass-orthonormalise (the modal mass is the identity), dropping
    // dependent vectors (a load at the attachment node)
    let mut q: Vec<DVector<f64>> = Vec::new();
    for c in candidates {
        let norm0 = c.norm();
        let mut v = c;
        for _ in 0..2 {
            for b in &q {
                let d = b.dot(&v);
                v -= b * d;
            }
        }
        let norm = v.norm();
        if norm > 1.0e-10 * norm0 {
            q.push(v / norm);
        }
    }
    if q.len() >= n {
        return identity();
    }
    let qm = DMatrix::from_columns(&q);
    let kr = qm.transpose() * DMatrix::from_diagonal(&w2) * &qm;
    let kr = (&kr + kr.transpose()) * 0.5;
    let eig = SymmetricEigen::new(kr);
    let mut order: Vec<usize> = (0..q.len()).collect();
    order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
    let v = DMatrix::from_columns(
        &order
            .iter()
            .map(|&i| eig.eigenvectors.column(i).into_owned())
            .collect::<Vec<_>>(),
    );
    let basis = qm * v;
    Reduction {
        omega: order
            .iter()
            .map(|&i| eig.eigenvalues[i].max(0.0).sqrt())
            .collect(),
        basis,
    }
}
