//! The crank–coupler joint A.
//!
//! The joint sets the eccentricity `ε = B − A` between the crank's pin and the coupler's
//! bearing, and the joint coordinates it adds to the generalised coordinates. The ideal
//! revolute joint has `ε = 0` and no coordinates.

use crate::kinematics::Eccentricity;

/// Model of joint A.
#[derive(Clone, Debug, PartialEq)]
pub enum JointModel {
    /// Ideal revolute joint: `ε = 0`.
    Ideal,
}

impl JointModel {
    /// Number of generalised coordinates the joint adds.
    pub fn coordinates(&self) -> usize {
        match self {
            JointModel::Ideal => 0,
        }
    }

    /// Eccentricity, its Jacobian and convective acceleration for joint coordinates
    /// `coords` and their rates `rates`.
    pub fn eccentricity(&self, _coords: &[f64], _rates: &[f64]) -> Eccentricity {
        match self {
            JointModel::Ideal => Eccentricity::default(),
        }
    }
}
