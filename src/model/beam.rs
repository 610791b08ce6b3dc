//! The Euler-Bernoulli beam: Hermite-cubic finite elements, supports,
//! mass-normalised free modes and the Rayleigh damping fitted to them.

use crate::config::BeamConfig;
use nalgebra::{DMatrix, DVector};

/// The assembled, supported beam and its undamped modes.
///
/// Coordinates are the free nodal values (`w`, `theta` per node, fixed ones
/// removed). The modes are mass-normalised: `Phi^T M Phi = I`,
/// `Phi^T K Phi = diag(omega^2)`, so the beam is exactly a set of
/// independent oscillators in modal coordinates.
#[derive(Debug, Clone)]
pub struct Beam {
    /// x of every node, node 1 first, m.
    pub node_x: Vec<f64>,
    /// Global dof index (2*(node-1) + {0: w, 1: theta}) of each free coordinate.
    pub free_dofs: Vec<usize>,
    /// Consistent mass matrix over the free coordinates, kg.
    pub mass: DMatrix<f64>,
    /// Bending stiffness matrix over the free coordinates, N/m.
    pub stiffness: DMatrix<f64>,
    /// Undamped circular frequencies, ascending, rad/s.
    pub omega: Vec<f64>,
    /// Mass-normalised mode shapes, one column per mode.
    pub shapes: DMatrix<f64>,
    /// Rayleigh coefficients `C = a M + b K`.
    pub rayleigh: (f64, f64),
}

/// Why a beam could not be built.
#[derive(Debug, Clone, thiserror::Error, PartialEq)]
pub enum BeamError {
    #[error("beam.elements = {elements} with supports {supports} leaves {free} free coordinates; at least 2 are needed")]
    TooFewDofs {
        elements: usize,
        supports: String,
        free: usize,
    },
    #[error("the beam's mass or stiffness matrix is not positive definite (check beam.* values)")]
    NotPositiveDefinite,
}

impl Beam {
    /// Assemble the supported beam and compute its modes.
    pub fn new(cfg: &BeamConfig) -> Result<Beam, BeamError> {
        let ne = cfg.elements;
        let h = cfg.length / ne as f64;
        let nodes = ne + 1;
        let ndof = 2 * nodes;
        let ei = cfg.youngs_modulus * cfg.second_moment;
        let rho_a = cfg.density * cfg.area;
        let (ke, me) = element_matrices(h, ei, rho_a);
        let mut kg = DMatrix::<f64>::zeros(ndof, ndof);
        let mut mg = DMatrix::<f64>::zeros(ndof, ndof);
        for e in 0..ne {
            let base = 2 * e;
            for i in 0..4 {
                for j in 0..4 {
                    kg[(base + i, base + j)] += ke[i][j];
                    mg[(base + i, base + j)] += me[i][j];
                }
            }
        }
        let [left, right] = cfg.supports.ends();
        let mut fixed = vec![false; ndof];
        fixed[0] = left.0;
        fixed[1] = left.1;
        fixed[ndof - 2] = right.0;
        fixed[ndof - 1] = right.1;
        let free_dofs: Vec<usize> = (0..ndof).filter(|&d| !fixed[d]).collect();
        let n = free_dofs.len();
        if n < 2 {
            return Err(BeamError::TooFewDofs {
                elements: ne,
                supports: format!("{:?}", cfg.supports),
                free: n,
            });
        }
        let mass = DMatrix::from_fn(n, n, |i, j| mg[(free_dofs[i], free_dofs[j])]);
        let stiffness = DMatrix::from_fn(n, n, |i, j| kg[(free_dofs[i], free_dofs[j])]);
        let (omega, shapes) = generalized_modes(&mass, &stiffness)?;
        let zeta = cfg.damping_ratio;
        let (w1, w2) = (omega[0], omega[1]);
        let rayleigh = (2.0 * zeta * w1 * w2 / (w1 + w2), 2.0 * zeta / (w1 + w2));
        Ok(Beam {
            node_x: (0..nodes).map(|i| i as f64 * h).collect(),
            free_dofs,
            mass,
            stiffness,
            omega,
            shapes,
            rayleigh,
        })
    }

    /// Index among the free coordinates of `w` (`rotation = false`) or
    /// `theta` at a 1-based node, if that coordinate is free.
    pub fn coordinate(&self, node: usize, rotation: bool) -> Option<usize> {
        let dof = 2 * (node - 1) + usize::from(rotation);
        self.free_dofs.iter().position(|&d| d == dof)
    }

    /// Number of free coordinates (and of modes).
    pub fn len(&self) -> usize {
        self.free_dofs.len()
    }

    /// Whether the beam has no free coordinates (never true for a built beam).
    pub fn is_empty(&self) -> bool {
        self.free_dofs.is_empty()
    }

    /// Modal damping `2 zeta_k omega_k = a + b omega_k^2` of each mode, 1/s.
    pub fn modal_damping(&self) -> Vec<f64> {
        let (a, b) = self.rayleigh;
        self.omega.iter().map(|w| a + b * w * w).collect()
    }

    /// Consistent nodal load vector (free coordinates) of the beam's own
    /// weight under gravity `g` acting in -y, N.
    pub fn weight_load(&self, cfg: &BeamConfig, g: f64) -> DVector<f64> {
        let ne = cfg.elements;
        let h = cfg.length / ne as f64;
        let q = -cfg.density * cfg.area * g;
        let mut f = vec![0.0; 2 * (ne + 1)];
        for e in 0..ne {
            let fe = [
                q * h / 2.0,
                q * h * h / 12.0,
                q * h / 2.0,
                -q * h * h / 12.0,
            ];
            for (i, v) in fe.iter().enumerate() {
                f[2 * e + i] += v;
            }
        }
        DVector::from_iterator(self.len(), self.free_dofs.iter().map(|&d| f[d]))
    }
}

/// Hermite-cubic element stiffness and consistent mass, dofs (w1, th1, w2, th2).
fn element_matrices(h: f64, ei: f64, rho_a: f64) -> ([[f64; 4]; 4], [[f64; 4]; 4]) {
    let k = ei / (h * h * h);
    let ke = [
        [12.0 * k, 6.0 * h * k, -12.0 * k, 6.0 * h * k],
        [6.0 * h * k, 4.0 * h * h * k, -6.0 * h * k, 2.0 * h * h * k],
        [-12.0 * k, -6.0 * h * k, 12.0 * k, -6.0 * h * k],
        [6.0 * h * k, 2.0 * h * h * k, -6.0 * h * k, 4.0 * h * h * k],
    ];
    let m = rho_a * h / 420.0;
    let me = [
        [156.0 * m, 22.0 * h * m, 54.0 * m, -13.0 * h * m],
        [
            22.0 * h * m,
            4.0 * h * h * m,
            13.0 * h * m,
            -3.0 * h * h * m,
        ],
        [54.0 * m, 13.0 * h * m, 156.0 * m, -22.0 * h * m],
        [
            -13.0 * h * m,
            -3.0 * h * h * m,
            -22.0 * h * m,
            4.0 * h * h * m,
        ],
    ];
    (ke, me)
}

/// Solve `K phi = omega^2 M phi` for symmetric positive definite `M` and
/// symmetric `K`: frequencies ascending and mass-normalised shapes.
pub fn generalized_modes(
    mass: &DMatrix<f64>,
    stiffness: &DMatrix<f64>,
) -> Result<(Vec<f64>, DMatrix<f64>), BeamError> {
    let n = mass.nrows();
    let chol = mass
        .clone()
        .cholesky()
        .ok_or(BeamError::NotPositiveDefinite)?;
    let l = chol.l();
    // A = L^-1 K L^-T
    let linv_k = l
        .solve_lower_triangular(stiffness)
        .ok_or(BeamError::NotPositiveDefinite)?;
    let a_t = l
        .solve_lower_triangular(&linv_k.transpose())
        .ok_or(BeamError::NotPositiveDefinite)?;
    let a = (&a_t + a_t.transpose()) * 0.5;
    let eig = a.symmetric_eigen();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
    let mut omega = Vec::with_capacity(n);
    let mut psi = DMatrix::<f64>::zeros(n, n);
    for (col, &k) in order.iter().enumerate() {
        let lam = eig.eigenvalues[k];
        if !(lam > 0.0) {
            return Err(BeamError::NotPositiveDefinite);
        }
        omega.push(lam.sqrt());
        psi.set_column(col, &eig.eigenvectors.column(k));
    }
    // Phi = L^-T psi
    let shapes = l
        .transpose()
        .solve_upper_triangular(&psi)
        .ok_or(BeamError::NotPositiveDefinite)?;
    Ok((omega, shapes))
}
