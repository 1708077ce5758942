//! Closing the loop, below the mechanism: why a loop cannot be solved at a crank angle
//! ([`KinematicsError`]) and the four-bar's closed-form closure, the two-circle
//! intersection of [`FourBarGeometry`], which a four-bar [`crate::mechanism::Mechanism`]
//! keeps as its template. [`crate::kinematics`] solves any mechanism's loops and
//! re-exports both.

use crate::link::frame;
use crate::scenario::Assembly;
use nalgebra::Vector2;
use std::fmt;

/// Check that two circles of radii whose difference and sum are `min` and `max`, with
/// centres `d` apart, intersect away from a toggle: `d` within `[min, max]` and not 0
/// (coincident centres). A toggle (`d` at a bound) makes the velocity problem singular: a
/// relative margin of 1e-9 counts as reaching it.
pub(crate) fn check_reach(
    crank_angle: f64,
    d: f64,
    min: f64,
    max: f64,
) -> Result<(), KinematicsError> {
    let margin = 1e-9 * max.abs().max(min.abs());
    if !(d > min - margin && d < max + margin) || d == 0.0 {
        return Err(KinematicsError::CannotAssemble {
            crank_angle,
            distance: d,
            min,
            max,
        });
    }
    if d < min + margin || d > max - margin {
        return Err(KinematicsError::Toggle { crank_angle });
    }
    Ok(())
}

/// Why the loop cannot be solved at a crank angle.
#[derive(Clone, Debug, PartialEq)]
pub enum KinematicsError {
    /// `|O4 − B|` lies outside `[|L3 − L4|, L3 + L4]`.
    CannotAssemble {
        crank_angle: f64,
        distance: f64,
        min: f64,
        max: f64,
    },
    /// Coupler and rocker are aligned: the velocity problem is singular.
    Toggle { crank_angle: f64 },
    /// The loop equations lose rank (a toggle or dead point) or the solution would change
    /// the assembly branch.
    Singular { crank_angle: f64 },
    /// A slider-crank's rod cannot reach the guide line (or reaches it at right angles to
    /// the guide: a dead point).
    CannotReachGuide {
        crank_angle: f64,
        distance: f64,
        reach: f64,
    },
    /// Newton's method on the loop equations does not converge (the loop cannot close).
    NoClosure { crank_angle: f64, residual: f64 },
}

impl fmt::Display for KinematicsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            KinematicsError::CannotAssemble {
                crank_angle,
                distance,
                min,
                max,
            } => write!(
                f,
                "the loop cannot close at crank angle θ2 = {crank_angle:.6} rad ({:.3}°): |O4 − B| = {distance:.6} m is outside [|L3 − L4|, L3 + L4] = [{min:.6}, {max:.6}] m",
                crank_angle.to_degrees()
            ),
            KinematicsError::Toggle { crank_angle } => write!(
                f,
                "toggle at crank angle θ2 = {crank_angle:.6} rad ({:.3}°): coupler and rocker are aligned and the crank cannot drive the loop",
                crank_angle.to_degrees()
            ),
            KinematicsError::Singular { crank_angle } => write!(
                f,
                "singular position at crank angle θ2 = {crank_angle:.6} rad ({:.3}°): the loop-closure equations lose rank (a toggle, or a change of assembly branch) and the crank cannot drive the mechanism",
                crank_angle.to_degrees()
            ),
            KinematicsError::CannotReachGuide {
                crank_angle,
                distance,
                reach,
            } => write!(
                f,
                "the rod cannot reach the guide at crank angle θ2 = {crank_angle:.6} rad ({:.3}°): its pin at the crank is {distance:.6} m from the guide line (offset and clearance included), and the rod is {reach:.6} m long (at that length the rod stands across the guide: a dead point)",
                crank_angle.to_degrees()
            ),
            KinematicsError::NoClosure { crank_angle, residual } => write!(
                f,
                "the loop cannot close at crank angle θ2 = {crank_angle:.6} rad ({:.3}°): Newton's method on the loop equations stops {residual:.3e} m short",
                crank_angle.to_degrees()
            ),
        }
    }
}

impl std::error::Error for KinematicsError {}

/// Ground and chord lengths of the loop, and its assembly branch.
#[derive(Clone, Debug, PartialEq)]
pub struct FourBarGeometry {
    /// `L1` (m).
    pub ground_length: f64,
    /// `θ1` (rad).
    pub ground_angle: f64,
    /// Ground pivot O4 (m).
    pub o4: Vector2<f64>,
    /// `L2` (m).
    pub crank: f64,
    /// `L3` (m).
    pub coupler: f64,
    /// `L4` (m).
    pub rocker: f64,
    /// Branch.
    pub assembly: Assembly,
}

impl FourBarGeometry {
    /// Loop geometry from the ground length and angle and the chord lengths `[L2, L3, L4]`.
    pub fn new(
        ground_length: f64,
        ground_angle: f64,
        lengths: [f64; 3],
        assembly: Assembly,
    ) -> Self {
        let (e1, _) = frame(ground_angle);
        FourBarGeometry {
            ground_length,
            ground_angle,
            o4: e1 * ground_length,
            crank: lengths[0],
            coupler: lengths[1],
            rocker: lengths[2],
            assembly,
        }
    }

    /// Check that the distance `d = |O4 − B|` lets the loop close away from a toggle.
    fn check_distance(&self, crank_angle: f64, d: f64) -> Result<(), KinematicsError> {
        let (l3, l4) = (self.coupler, self.rocker);
        check_reach(crank_angle, d, (l3 - l4).abs(), l3 + l4)
    }

    /// Solve the loop for C given B.
    pub fn close(
        &self,
        crank_angle: f64,
        b: Vector2<f64>,
    ) -> Result<Vector2<f64>, KinematicsError> {
        let (l3, l4) = (self.coupler, self.rocker);
        let to_o4 = self.o4 - b;
        let d = to_o4.norm();
        self.check_distance(crank_angle, d)?;
        let u = to_o4 / d;
        let a = (l3 * l3 - l4 * l4 + d * d) / (2.0 * d);
        let h = (l3 * l3 - a * a).max(0.0).sqrt();
        let perp = Vector2::new(-u.y, u.x);
        let side = match self.assembly {
            Assembly::Open => 1.0,
            Assembly::Crossed => -1.0,
        };
        Ok(b + u * a + perp * (side * h))
    }

    /// Check that the loop closes away from a toggle at this crank angle for every joint
    /// point B within `slack` of the crank tip A (the joint's largest eccentricity).
    pub fn check_assembles(&self, crank_angle: f64, slack: f64) -> Result<(), KinematicsError> {
        let (e2, _) = frame(crank_angle);
        let d = (self.o4 - e2 * self.crank).norm();
        // The nearest B comes to O4 (at O4 itself when the slack exceeds d).
        self.check_distance(crank_angle, (d - slack).max(0.0))?;
        self.check_distance(crank_angle, d + slack)
    }
}
