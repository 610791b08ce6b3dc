//! The two-arm dyad: closed-form assembly on a fixed elbow branch, its
//! velocity and acceleration kinematics, and its mass properties.
//!
//! Arm 1 runs from the ground pivot `O` at absolute angle `phi1`, arm 2 from
//! the elbow at relative angle `phi2` to its end `P`, which the beam carries.
//! Given `P` and the arm-2 length, the pose follows in closed form, so the
//! dyad adds no coordinates of its own: the constraint `P = (x_a, w_a)` is
//! satisfied exactly.

use crate::config::{Elbow, MechanismConfig};

/// A 2-D vector.
pub type V2 = [f64; 2];

/// Why a pose does not exist.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum GeometryError {
    /// The end point is outside the annulus the arms can reach.
    #[error(
        "the arms cannot reach the attachment point (reach {reach} m, arms {l1} m and {l2} m)"
    )]
    OutOfReach { reach: f64, l1: f64, l2: f64 },
}

/// The dyad's fixed data.
#[derive(Debug, Clone, Copy)]
pub struct Dyad {
    /// Ground pivot O, m.
    pub pivot: V2,
    /// Arm 1 length, m.
    pub l1: f64,
    /// Arm masses, kg.
    pub mass: [f64; 2],
    /// Centroidal moments of inertia, kg m^2.
    pub inertia: [f64; 2],
    /// Mass-centre distances from the proximal joints, m.
    pub com: [f64; 2],
    /// +1 for the "right" branch, -1 for "left".
    pub branch: f64,
}

/// A pose of the dyad: angles and the unit vectors of both arms.
#[derive(Debug, Clone, Copy)]
pub struct Pose {
    /// Distance |P - O|, m.
    pub reach: f64,
    e1: V2,
    e1p: V2,
    e12: V2,
    e12p: V2,
    l2: f64,
}

impl Pose {
    /// Absolute angle of arm 1, rad, in (-pi, pi].
    pub fn phi1(&self) -> f64 {
        self.e1[1].atan2(self.e1[0])
    }

    /// Elbow angle of arm 2 relative to arm 1, rad, in (-pi, pi].
    pub fn phi2(&self) -> f64 {
        let s = self.e1[0] * self.e12[1] - self.e1[1] * self.e12[0];
        let c = self.e1[0] * self.e12[0] + self.e1[1] * self.e12[1];
        s.atan2(c)
    }
}

/// Velocity-level kinematics at a pose.
#[derive(Debug, Clone, Copy)]
pub struct Rates {
    /// Joint rates (phi1', phi2'), rad/s.
    pub phi_dot: V2,
    /// d phi / d w_a: how the joints move per unit beam displacement, rad/m.
    pub g: V2,
    /// The joint accelerations that do not come from w_a'' (rad/s^2):
    /// phi'' = g w_a'' + gamma.
    pub gamma: V2,
    /// Columns of the end-point Jacobian dP/dphi.
    jac: [V2; 2],
}

impl Rates {
    /// The rates of a constant-ratio transmission: `phi1 = ratio w_a`,
    /// no second joint, no velocity-dependent acceleration.
    pub fn constant_ratio(ratio: f64, w_dot: f64) -> Rates {
        Rates {
            phi_dot: [ratio * w_dot, 0.0],
            g: [ratio, 0.0],
            gamma: [0.0, 0.0],
            jac: [[0.0; 2]; 2],
        }
    }
}

impl Dyad {
    /// The dyad of a configuration, with the pivot placed relative to the attachment node at `x_a`.
    pub fn new(m: &MechanismConfig, x_a: f64) -> Dyad {
        Dyad {
            pivot: [x_a + m.pivot_offset, m.pivot_height],
            l1: m.l1,
            mass: m.mass,
            inertia: m.inertia,
            com: m.com,
            branch: match m.elbow {
                Elbow::Right => 1.0,
                Elbow::Left => -1.0,
            },
        }
    }

    /// Distance |P - O| for an end point P.
    pub fn reach(&self, p: V2) -> f64 {
        let (dx, dy) = (p[0] - self.pivot[0], p[1] - self.pivot[1]);
        (dx * dx + dy * dy).sqrt()
    }

    /// d mu / dt at reach `reach` of the end point at height `w` moving at
    /// `w_dot`, with arm 2 of length `l2` changing at `l2_dot`, m/s.
    #[inline]
    pub fn margin_rate(&self, reach: f64, w: f64, w_dot: f64, l2: f64, l2_dot: f64) -> f64 {
        let reach_rate = (w - self.pivot[1]) * w_dot / reach;
        let outer = self.l1 + l2 - reach;
        let inner = reach - (self.l1 - l2).abs();
        if outer <= inner {
            l2_dot - reach_rate
        } else {
            reach_rate - (self.l1 - l2).signum() * -l2_dot
        }
    }

    /// Reach margin `mu = min(l1 + l2 - r, r - |l1 - l2|)`, m.
    pub fn margin(&self, reach: f64, l2: f64) -> f64 {
        (self.l1 + l2 - reach).min(reach - (self.l1 - l2).abs())
    }

    /// Assemble the dyad with its end at `p` and arm 2 of length `l2`.
    /// Trigonometry-free: the arm directions follow from the law of cosines
    /// by a rotation of the unit vector O -> P.
    pub fn pose(&self, p: V2, l2: f64) -> Result<Pose, GeometryError> {
        let d = [p[0] - self.pivot[0], p[1] - self.pivot[1]];
        let r = (d[0] * d[0] + d[1] * d[1]).sqrt();
        let l1 = self.l1;
        let cos_a = (l1 * l1 + r * r - l2 * l2) / (2.0 * l1 * r);
        if !(cos_a.abs() < 1.0) {
            return Err(GeometryError::OutOfReach { reach: r, l1, l2 });
        }
        let sin_a = self.branch * (1.0 - cos_a * cos_a).sqrt();
        let (dx, dy) = (d[0] / r, d[1] / r);
        let e1 = [dx * cos_a - dy * sin_a, dy * cos_a + dx * sin_a];
        let e12 = [(d[0] - l1 * e1[0]) / l2, (d[1] - l1 * e1[1]) / l2];
        Ok(Pose {
            reach: r,
            e1,
            e1p: [-e1[1], e1[0]],
            e12,
            e12p: [-e12[1], e12[0]],
            l2,
        })
    }

    /// Joint rates alone (no accelerations) for beam-end rate `w_dot` and arm-2 rate `l2_dot`.
    pub fn joint_rates(&self, pose: &Pose, w_dot: f64, l2_dot: f64) -> V2 {
        solve2(
            &self.jacobian(pose),
            [-pose.e12[0] * l2_dot, w_dot - pose.e12[1] * l2_dot],
        )
    }

    /// Columns of the end-point Jacobian dP/dphi at a pose.
    fn jacobian(&self, pose: &Pose) -> [V2; 2] {
        let (l1, l2) = (self.l1, pose.l2);
        [
            [
                l1 * pose.e1p[0] + l2 * pose.e12p[0],
                l1 * pose.e1p[1] + l2 * pose.e12p[1],
            ],
            [l2 * pose.e12p[0], l2 * pose.e12p[1]],
        ]
    }

    /// Velocity and acceleration kinematics for beam-end rate `w_dot` and the
    /// imposed arm-2 rate and acceleration. The end point moves only in y.
    pub fn rates(&self, pose: &Pose, w_dot: f64, l2_dot: f64, l2_ddot: f64) -> Rates {
        let l1 = self.l1;
        let l2 = pose.l2;
        let jac = self.jacobian(pose);
        // J phi' = (0, w') - e12 l2'
        let rhs = [-pose.e12[0] * l2_dot, w_dot - pose.e12[1] * l2_dot];
        let phi_dot = solve2(&jac, rhs);
        let g = solve2(&jac, [0.0, 1.0]);
        let th2d = phi_dot[0] + phi_dot[1];
        let p1 = phi_dot[0] * phi_dot[0];
        let p2 = th2d * th2d;
        // the velocity-product and imposed-length part of P''
        let b = [
            -l1 * pose.e1[0] * p1 + l2_ddot * pose.e12[0] + 2.0 * l2_dot * pose.e12p[0] * th2d
                - l2 * pose.e12[0] * p2,
            -l1 * pose.e1[1] * p1 + l2_ddot * pose.e12[1] + 2.0 * l2_dot * pose.e12p[1] * th2d
                - l2 * pose.e12[1] * p2,
        ];
        let gb = solve2(&jac, b);
        Rates {
            phi_dot,
            g,
            gamma: [-gb[0], -gb[1]],
            jac,
        }
    }

    /// Joint-space mass matrix (phi1, phi2), with a rotor inertia on `rotor_joint` (1 or 2).
    pub fn mass_matrix(&self, pose: &Pose, rotor_joint: u8, rotor_inertia: f64) -> [[f64; 2]; 2] {
        let [m1, m2] = self.mass;
        let [j1, j2] = self.inertia;
        let [c1, c2] = self.com;
        let l1 = self.l1;
        let cos2 = pose.e1[0] * pose.e12[0] + pose.e1[1] * pose.e12[1];
        let mut m11 = m1 * c1 * c1 + j1 + m2 * (l1 * l1 + c2 * c2 + 2.0 * l1 * c2 * cos2) + j2;
        let m12 = m2 * (c2 * c2 + l1 * c2 * cos2) + j2;
        let mut m22 = m2 * c2 * c2 + j2;
        if rotor_joint == 1 {
            m11 += rotor_inertia;
        } else {
            m22 += rotor_inertia;
        }
        [[m11, m12], [m12, m22]]
    }

    /// Velocity-product (Coriolis and centrifugal) joint forces, N m.
    pub fn velocity_forces(&self, pose: &Pose, phi_dot: V2) -> V2 {
        let sin2 = pose.e1[0] * pose.e12[1] - pose.e1[1] * pose.e12[0];
        let h = self.mass[1] * self.l1 * self.com[1] * sin2;
        [
            -h * (2.0 * phi_dot[0] * phi_dot[1] + phi_dot[1] * phi_dot[1]),
            h * phi_dot[0] * phi_dot[0],
        ]
    }

    /// Gradient of the arms' potential energy under gravity `g` in -y, N m.
    pub fn gravity_forces(&self, pose: &Pose, g: f64) -> V2 {
        let [m1, m2] = self.mass;
        let [c1, c2] = self.com;
        let a2 = g * m2 * c2 * pose.e12[0];
        [g * (m1 * c1 + m2 * self.l1) * pose.e1[0] + a2, a2]
    }

    /// Potential energy of the arms under gravity `g`, relative to the pivot height, J.
    pub fn potential(&self, pose: &Pose, g: f64) -> f64 {
        let [m1, m2] = self.mass;
        let [c1, c2] = self.com;
        g * (m1 * c1 * pose.e1[1] + m2 * (self.l1 * pose.e1[1] + c2 * pose.e12[1]))
    }

    /// Generalised force along the arm-2 length (N) that the actuator must
    /// apply, given the joint-space reaction `x = M phi'' + c + grad V - Q`
    /// that the end-point constraint carries.
    pub fn length_force(&self, pose: &Pose, rates: &Rates, x: V2) -> f64 {
        // constraint force mu solves J^T mu = x; F_act = -e12 . mu
        let jt = [
            [rates.jac[0][0], rates.jac[0][1]],
            [rates.jac[1][0], rates.jac[1][1]],
        ];
        let mu = solve2_rows(&jt, x);
        -(pose.e12[0] * mu[0] + pose.e12[1] * mu[1])
    }
}

/// Solve the 2x2 system whose columns are `cols`.
fn solve2(cols: &[V2; 2], rhs: V2) -> V2 {
    let [a, b] = *cols;
    let det = a[0] * b[1] - b[0] * a[1];
    [
        (rhs[0] * b[1] - b[0] * rhs[1]) / det,
        (a[0] * rhs[1] - rhs[0] * a[1]) / det,
    ]
}

/// Solve the 2x2 system whose rows are `rows`.
fn solve2_rows(rows: &[V2; 2], rhs: V2) -> V2 {
    let det = rows[0][0] * rows[1][1] - rows[0][1] * rows[1][0];
    [
        (rhs[0] * rows[1][1] - rows[0][1] * rhs[1]) / det,
        (rows[0][0] * rhs[1] - rhs[0] * rows[1][0]) / det,
    ]
}
