//! The beam's deflected shape along x, for figures: the nodal values of the
//! finite-element model and the Hermite-cubic curve between the nodes.

use crate::config::Model;
use crate::model::beam::Beam;
use crate::sim::run::assemble;
use crate::sim::SimError;

/// A deflected beam: the smooth curve and its nodes.
#[derive(Debug, Clone, PartialEq)]
pub struct BeamShape {
    /// x along the curve, m.
    pub x: Vec<f64>,
    /// w along the curve, m.
    pub w: Vec<f64>,
    /// x of every node, node 1 first, m.
    pub node_x: Vec<f64>,
    /// w of every node, m.
    pub node_w: Vec<f64>,
}

impl BeamShape {
    /// The shape of nodal coordinates `q` over the beam's free coordinates
    /// (fixed ones are zero), with `samples` points per element.
    pub fn from_coordinates(beam: &Beam, q: &[f64], samples: usize) -> BeamShape {
        let nodes = beam.node_x.len();
        let mut full = vec![0.0; 2 * nodes];
        for (k, &dof) in beam.free_dofs.iter().enumerate() {
            full[dof] = q[k];
        }
        let samples = samples.max(1);
        let (mut x, mut w) = (Vec::new(), Vec::new());
        for e in 0..nodes.saturating_sub(1) {
            let (xa, xb) = (beam.node_x[e], beam.node_x[e + 1]);
            let h = xb - xa;
            let (w1, t1, w2, t2) = (
                full[2 * e],
                full[2 * e + 1],
                full[2 * e + 2],
                full[2 * e + 3],
            );
            let first = if e == 0 { 0 } else { 1 };
            for i in first..=samples {
                let s = i as f64 / samples as f64;
                let (s2, s3) = (s * s, s * s * s);
                let n1 = 1.0 - 3.0 * s2 + 2.0 * s3;
                let n2 = s - 2.0 * s2 + s3;
                let n3 = 3.0 * s2 - 2.0 * s3;
                let n4 = -s2 + s3;
                x.push(xa + s * h);
                w.push(n1 * w1 + n2 * h * t1 + n3 * w2 + n4 * h * t2);
            }
        }
        BeamShape {
            x,
            w,
            node_x: beam.node_x.clone(),
            node_w: (0..nodes).map(|i| full[2 * i]).collect(),
        }
    }
}

/// The initial beam deformation of a model (MODEL.md section 6): the state
/// the simulator starts from, mapped from modal to nodal coordinates.
pub fn initial_shape(model: &Model, samples: usize) -> Result<BeamShape, SimError> {
    let asm = assemble(model)?;
    let beam = &asm.beam;
    let n = beam.len();
    let q: Vec<f64> = (0..n)
        .map(|i| (0..n).map(|k| beam.shapes[(i, k)] * asm.y0[k]).sum())
        .collect();
    Ok(BeamShape::from_coordinates(beam, &q, samples))
}
