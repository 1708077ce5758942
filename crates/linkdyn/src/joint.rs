//! The crank–coupler joint A.
//!
//! The joint sets the eccentricity `ε = B − A` between the crank's pin centre A and the
//! coupler's bearing centre B, the joint coordinates it adds to the generalised
//! coordinates, and the generalised forces it applies.
//!
//! - **Ideal** revolute joint: `ε = 0`, no coordinates.
//! - **Clearance link** (after Earles and Wu): pin and bearing stay in contact, so
//!   `ε = c e(α2)` with the radial clearance `c` fixed and `α2` a generalised coordinate.
//!   The massless link transmits force only along itself; its dissipation is
//!   `D = ½ C_α (α̇2 − θ̇2)²` (relative to the crank that carries the pin), giving the
//!   generalised forces `Q_α = −C_α (α̇2 − θ̇2)` and `Q_θ2 = +C_α (α̇2 − θ̇2)`:
//!
//!   ```text
//!   ε̇ = c α̇2 n(α2),     ε̈ = c α̈2 n(α2) − c α̇2² e(α2)
//!   ```

use crate::kinematics::Eccentricity;
use crate::link::frame;

/// The clearance-link model of a worn joint.
#[derive(Clone, Debug, PartialEq)]
pub struct ClearanceLink {
    /// Radial clearance `c = r2` (m): the length of the clearance link.
    pub clearance: f64,
    /// Damping of the link's swing relative to the crank `C_α` (N m s).
    pub damping: f64,
    /// Given `α2(0)` (rad); by default the stable quasi-static root.
    pub initial_angle: Option<f64>,
    /// Given `α̇2(0)` (rad/s); by default the crank rate.
    pub initial_rate: Option<f64>,
}

/// Model of joint A.
#[derive(Clone, Debug, PartialEq)]
pub enum JointModel {
    /// Ideal revolute joint: `ε = 0`.
    Ideal,
    /// Constant-contact clearance link with the angle `α2` as coordinate.
    ClearanceLink(ClearanceLink),
}

impl JointModel {
    /// Number of generalised coordinates the joint adds.
    pub fn coordinates(&self) -> usize {
        match self {
            JointModel::Ideal => 0,
            JointModel::ClearanceLink(_) => 1,
        }
    }

    /// Largest `|ε|` the joint allows (m): how far B may be from A.
    pub fn max_eccentricity(&self) -> f64 {
        match self {
            JointModel::Ideal => 0.0,
            JointModel::ClearanceLink(c) => c.clearance,
        }
    }

    /// Eccentricity, its Jacobian and convective acceleration for joint coordinates
    /// `coords` and their rates `rates`.
    pub fn eccentricity(&self, coords: &[f64], rates: &[f64]) -> Eccentricity {
        match self {
            JointModel::Ideal => Eccentricity::default(),
            JointModel::ClearanceLink(link) => {
                let (e, n) = frame(coords[0]);
                let c = link.clearance;
                Eccentricity {
                    offset: e * c,
                    jacobian: [n * c, Default::default()],
                    convective: -e * (c * rates[0] * rates[0]),
                }
            }
        }
    }

    /// Add the joint's generalised forces to `force` (ordered like `x`: θ2, joint…)
    /// for generalised velocities `v`.
    pub fn add_forces(&self, v: &[f64], force: &mut [f64]) {
        match self {
            JointModel::Ideal => {}
            JointModel::ClearanceLink(link) => {
                let torque = link.damping * (v[1] - v[0]);
                force[0] += torque;
                force[1] -= torque;
            }
        }
    }

    /// Power the joint dissipates at generalised velocities `v` (W).
    pub fn dissipation(&self, v: &[f64]) -> f64 {
        match self {
            JointModel::Ideal => 0.0,
            JointModel::ClearanceLink(link) => link.damping * (v[1] - v[0]).powi(2),
        }
    }
}
