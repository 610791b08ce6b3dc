//! Set-up of a run from a validated model: the beam (full or reduced), the
//! transmission and generator, the coupled system and its initial state.

use super::SimError;
use crate::config::{ExcitationKind, Model, ReductionKind};
use crate::control::{self, Controller};
use crate::model::beam::Beam;
use crate::model::generator::Generator;
use crate::model::mechanism::{Friction, Transmission};
use crate::sim::reduce::{reduce, Reduction, FORCED_COVER, MODES};
use crate::sim::system::{Coupled, Forcing};

/// The assembled model: beam, transmission, generator and the initial state.
pub struct Assembly {
    pub beam: Beam,
    pub system: Coupled,
    /// Initial state vector.
    pub y0: Vec<f64>,
    /// Initial beam energy, J.
    pub e0: f64,
    /// The energy scale of the run: E_b(0), or for a run from rest the
    /// static strain energy of the force amplitude at its node, J.
    pub energy_scale: f64,
    /// Initial joint-1 angle, rad.
    pub phi1_0: f64,
    /// Circular frequencies of the modes the system integrates, rad/s (the
    /// beam's own, or the reduced model's).
    pub omega: Vec<f64>,
    /// The reduction, if the system runs on a reduced beam.
    pub reduction: Option<Reduction>,
}

/// The reach margin of the mechanism in its initial position (the
/// attachment node at `initial.w_attach`, arm 2 at `mechanism.l2`), m, from
/// the geometry alone (no beam assembly): negative where the arms cannot
/// reach that position, infinite for the gear. The run refuses to start at
/// or below `simulation.limit_tolerance`.
pub fn initial_reach_margin(model: &Model) -> f64 {
    let m = &model.mechanism;
    let h = model.beam.length / model.beam.elements as f64;
    let x_a = (m.attach_node.max(1) - 1) as f64 * h;
    let transmission = Transmission::new(m, x_a);
    let reach = transmission.reach([x_a, model.initial.w_attach]);
    transmission.margin(reach, m.l2)
}

/// Build the coupled system and its initial state from a validated model,
/// on the full finite-element beam.
pub fn assemble(model: &Model) -> Result<Assembly, SimError> {
    assemble_as(model, ReductionKind::None, &control::from_model)
}

/// [`assemble`] on the beam model that `solver.reduction` names.
pub fn assemble_reduced(model: &Model) -> Result<Assembly, SimError> {
    assemble_as(model, model.solver.reduction, &control::from_model)
}

/// Makes a run's arm-length controller from the model and the initial
/// joint-1 angle, rad.
pub type MakeController<'a> = &'a dyn Fn(&Model, f64) -> Box<dyn Controller>;

/// [`assemble_reduced`] with the controller that `make` builds.
pub fn assemble_controlled(model: &Model, make: MakeController<'_>) -> Result<Assembly, SimError> {
    assemble_as(model, model.solver.reduction, make)
}

fn assemble_as(
    model: &Model,
    kind: ReductionKind,
    make: MakeController<'_>,
) -> Result<Assembly, SimError> {
    model.validate()?;
    let beam = Beam::new(&model.beam)?;
    let m = &model.mechanism;
    let a = beam
        .coordinate(m.attach_node, false)
        .ok_or_else(|| SimError::Setup("mechanism.attach_node has no free w".into()))?;
    let f = beam
        .coordinate(model.initial.force_node, false)
        .ok_or_else(|| SimError::Setup("initial.force_node has no free w".into()))?;
    let n = beam.len();
    let u: Vec<f64> = (0..n).map(|k| beam.shapes[(a, k)]).collect();
    let uf: Vec<f64> = (0..n).map(|k| beam.shapes[(f, k)]).collect();
    // static deflection under a unit force at the force node, in modes
    let unit: Vec<f64> = (0..n)
        .map(|k| uf[k] / (beam.omega[k] * beam.omega[k]))
        .collect();
    let w_unit: f64 = (0..n).map(|k| u[k] * unit[k]).sum();
    let force = model.initial.w_attach / w_unit;
    if w_unit.abs() < 1e-300 || !force.is_finite() {
        let b = &model.beam;
        return Err(SimError::Setup(format!(
            "initial.force_node = {} does not move the attachment node {}: a unit force there \
             deflects it by {w_unit:e} m, too little for f64 to scale to initial.w_attach = {} m \
             (is the beam too stiff? beam.youngs_modulus x beam.second_moment = {:e} N m^2)",
            model.initial.force_node,
            m.attach_node,
            model.initial.w_attach,
            b.youngs_modulus * b.second_moment
        )));
    }
    let forcing = match model.excitation.kind {
        ExcitationKind::None => None,
        ExcitationKind::Harmonic => {
            let e = &model.excitation;
            let c = beam.coordinate(e.node, false).ok_or_else(|| {
                SimError::Setup(format!("excitation.node = {} has no free w", e.node))
            })?;
            let ue: Vec<f64> = (0..n).map(|k| beam.shapes[(c, k)]).collect();
            let s_ue = u.iter().zip(&ue).map(|(a, b)| a * b).sum();
            Some(Forcing {
                amplitude: e.amplitude,
                omega: 2.0 * std::f64::consts::PI * e.frequency,
                ue,
                s_ue,
            })
        }
    };
    let g = model.simulation.gravity;
    let fg: Vec<f64> = if g != 0.0 {
        let load = beam.weight_load(&model.beam, g);
        (0..n).map(|k| beam.shapes.column(k).dot(&load)).collect()
    } else {
        vec![0.0; n]
    };
    let static_energy = forcing.as_ref().map_or(0.0, |f| {
        (0..n)
            .map(|k| 0.5 * (f.amplitude * f.ue[k] / beam.omega[k]).powi(2))
            .sum()
    });
    let x_a = beam.node_x[m.attach_node - 1];
    let transmission = Transmission::new(m, x_a);
    let w0 = model.initial.w_attach;
    let placement = transmission.place([x_a, w0], m.l2).map_err(|_| {
        let r = transmission.reach([x_a, w0]);
        SimError::Setup(format!(
            "the arms cannot reach the initial position: |P - O| = {r:.6} m from the pivot O \
             (mechanism.pivot_height = {} m, mechanism.pivot_offset = {} m) to the attachment P \
             (mechanism.attach_node = {} at x = {x_a:.6} m, initial.w_attach = {w0:.6} m), \
             but mechanism.l1 = {:.6} m and mechanism.l2 = {:.6} m reach only [{:.6}, {:.6}] m",
            m.pivot_height,
            m.pivot_offset,
            m.attach_node,
            m.l1,
            m.l2,
            (m.l1 - m.l2).abs(),
            m.l1 + m.l2
        ))
    })?;
    let mu0 = transmission.margin(placement.reach, m.l2);
    if mu0 <= model.simulation.limit_tolerance {
        return Err(SimError::Setup(format!(
            "the initial reach margin {mu0:.3e} m is already at the hard limit \
             (simulation.limit_tolerance = {} m)",
            model.simulation.limit_tolerance
        )));
    }
    let mut generator = Generator::new(&model.generator);
    if model.is_gear() {
        generator = generator.on_shaft();
    }
    let reduction = match kind {
        ReductionKind::None => None,
        ReductionKind::Modal => {
            let ue = forcing.as_ref().map_or(&[][..], |f| &f.ue[..]);
            let cover = forcing.as_ref().map_or(0.0, |f| FORCED_COVER * f.omega);
            Some(reduce(
                &beam.omega,
                &u,
                rest_added_mass(&transmission, &generator, x_a, m.l2, w0),
                &[&uf, ue, &fg],
                MODES,
                cover,
            ))
        }
    };
    let (omega, damp, u, fg, unit, forcing) = match &reduction {
        None => (
            beam.omega.clone(),
            beam.modal_damping(),
            u,
            fg,
            unit,
            forcing,
        ),
        Some(r) => {
            let (a, b) = beam.rayleigh;
            let u = r.project(&u);
            let forcing = forcing.map(|f| {
                let ue = r.project(&f.ue);
                let s_ue = u.iter().zip(&ue).map(|(a, b)| a * b).sum();
                Forcing { ue, s_ue, ..f }
            });
            (
                r.omega.clone(),
                r.omega.iter().map(|w| a + b * w * w).collect(),
                u,
                r.project(&fg),
                r.project(&unit),
                forcing,
            )
        }
    };
    let n = omega.len();
    let phi1_0 = placement.phi()[0];
    let controller = make(model, phi1_0);
    let mut system = Coupled::new(
        &omega,
        damp,
        u,
        fg,
        transmission,
        generator,
        Friction::new(m),
        forcing,
        x_a,
        g,
        controller,
    );
    // a reduced run is held to the full model's error norm (its left-out
    // modes count as exact states)
    system.truncated_states = 2 * (beam.omega.len() - n);
    let mut y0 = vec![0.0; system.layout.len];
    for k in 0..n {
        y0[k] = force * unit[k];
    }
    let e0 = system.beam_energy(&y0);
    let energy_scale = if e0 > 0.0 { e0 } else { static_energy };
    Ok(Assembly {
        beam,
        system,
        y0,
        e0,
        energy_scale,
        phi1_0,
        omega,
        reduction,
    })
}

/// The transmission's added mass at the attachment at rest (`w_a = 0`,
/// nothing moving), kg; at the initial position if rest is out of reach.
fn rest_added_mass(tr: &Transmission, gen: &Generator, x_a: f64, l2: f64, w0: f64) -> f64 {
    let arm = control::ArmState::fixed(l2);
    let at = |w: f64| {
        tr.place([x_a, w], l2).ok().map(|pl| {
            let g = tr.rates(&pl, 0.0, &arm).g;
            let md = tr.mass_matrix(&pl, gen.joint, gen.rotor_inertia);
            g[0] * (md[0][0] * g[0] + md[0][1] * g[1]) + g[1] * (md[1][0] * g[0] + md[1][1] * g[1])
        })
    };
    at(0.0).or_else(|| at(w0)).unwrap_or(0.0)
}
