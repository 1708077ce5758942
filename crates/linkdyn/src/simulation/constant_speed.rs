//! The mechanism with its crank prescribed at constant speed: the first-order system
//! `X = (y, ẏ)`, its drive torque and the torque's rate along the flow.

use super::energy::{PowerHistory, Powers};
use super::initial::initial_state;
use super::integrate::RunSystem;
use super::record::{Recorder, Sample};
use super::SimulationError;
use crate::dynamics::EquationsOfMotion;
use crate::integration::{OdeSystem, OscillatorSystem};
use crate::joint::ContactState;
use crate::kinematics::KinematicsError;
use crate::model::Model;
use nalgebra::DVector;

/// The mechanism with its crank prescribed at constant speed, as a first-order system in
/// `X = (y, ẏ)`.
#[derive(Clone)]
pub struct ConstantSpeed<'m> {
    pub(super) eom: EquationsOfMotion<'m>,
    pub(super) x: Vec<f64>,
    pub(super) v: Vec<f64>,
    pub(super) accel: Vec<f64>,
    pub(super) torque: f64,
    shifted: Vec<f64>,
    history: PowerHistory,
}

impl<'m> ConstantSpeed<'m> {
    /// The system for a model.
    pub fn new(model: &'m Model) -> Self {
        let eom = EquationsOfMotion::new(model);
        let n = eom.layout().len;
        ConstantSpeed {
            eom,
            x: vec![0.0; n],
            v: vec![0.0; n],
            accel: vec![0.0; n - 1],
            torque: 0.0,
            shifted: vec![0.0; 3 * (n - 1)],
            history: PowerHistory::default(),
        }
    }

    /// Number of free coordinates `y` (all but θ2).
    pub fn free_coordinates(&self) -> usize {
        self.accel.len()
    }

    /// The equations of motion (their buffers hold the last evaluation).
    pub fn equations(&self) -> &EquationsOfMotion<'m> {
        &self.eom
    }

    /// The contact state of joint law `site`, for integrators outside this crate that
    /// locate the law's events themselves (`tools/solver-comparison`'s exponential
    /// Rosenbrock study): a run switches it at each onset and separation.
    pub fn contact_state_mut(&mut self, site: usize) -> &mut ContactState {
        &mut self.eom.contacts[site]
    }

    /// Generalised coordinates and velocities of the last evaluation.
    pub fn generalised(&self) -> (&[f64], &[f64]) {
        (&self.x, &self.v)
    }

    /// Evaluate `ÿ` and τ at time `t` for free coordinates `y` and rates `ẏ`.
    pub fn evaluate(&mut self, t: f64, y: &[f64], ydot: &[f64]) -> Result<(), KinematicsError> {
        let drive = &self.eom.model().drive;
        self.x[0] = drive.crank_angle(t);
        self.v[0] = drive.speed;
        if !y.is_empty() {
            // (Rigid links with ideal joints have nothing free: no copy to call.)
            self.x[1..].copy_from_slice(y);
            self.v[1..].copy_from_slice(ydot);
        }
        self.eom.assemble(&self.x, &self.v)?;
        self.eom
            .solve_partitioned(1, &self.eom.force.as_slice()[1..], &mut self.accel);
        let m = &self.eom.mass;
        self.torque = (0..self.accel.len())
            .map(|k| m[(0, 1 + k)] * self.accel[k])
            .sum::<f64>()
            - self.eom.force[0];
        Ok(())
    }

    /// `dτ/dt` and `dp_θ/dt` along the flow at `(t, y, ẏ)` (p_θ the crank's generalised
    /// momentum, [`Self::crank_momentum`]): central differences of τ and p_θ over the
    /// states `(y + s ẏ, ẏ + s ÿ)` at `t + s` with the stencil `(s/h, weight)` and
    /// denominator `h · denominator` (N m/s). Call right after [`Self::evaluate`] at the
    /// same point (its `ÿ` is used).
    pub(super) fn torque_rate_from_evaluated(
        &mut self,
        t: f64,
        y: &[f64],
        ydot: &[f64],
        rule: &DerivativeRule,
    ) -> Result<(f64, f64), KinematicsError> {
        let h = rule.step;
        let n = y.len();
        let mut buf = std::mem::take(&mut self.shifted);
        let (centre, shifted) = buf.split_at_mut(n);
        centre.copy_from_slice(&self.accel);
        let (mut torque, mut momentum) = (0.0, 0.0);
        for &(offset, weight) in rule.stencil {
            let s = offset * h;
            for i in 0..n {
                shifted[i] = y[i] + s * ydot[i];
                shifted[n + i] = ydot[i] + s * centre[i];
            }
            let (ys, vs) = shifted.split_at(n);
            if let Err(e) = self.evaluate(t + s, ys, vs) {
                self.shifted = buf;
                return Err(e);
            }
            torque += weight * self.torque;
            momentum += weight * self.crank_momentum();
        }
        self.shifted = buf;
        let scale = rule.denominator * h;
        Ok((torque / scale, momentum / scale))
    }

    /// The crank's generalised momentum `p_θ = Σ_j M_θj ẋ_j` of the last evaluation
    /// (N m s): the drive torque is `τ = dp_θ/dt − ∂L/∂θ2`, so `∫ τ dt = Δp_θ + ∫ g dt`
    /// with `g = τ − dp_θ/dt` free of the modal accelerations (see [`HermiteWork`]).
    pub fn crank_momentum(&self) -> f64 {
        (0..self.v.len())
            .map(|j| self.eom.mass[(0, j)] * self.v[j])
            .sum()
    }

    /// The initial `(y, ẏ)` of a run by the rules of the model (see the module docs). A run
    /// starts from its plan's rigid counterpart; this builds one.
    pub fn initial_state(&mut self) -> Result<(Vec<f64>, Vec<f64>), SimulationError> {
        let rigid = self.eom.model().ideal_rigid_counterpart();
        initial_state(self, &rigid)
    }

    /// `ÿ` of the last evaluation.
    pub fn accelerations(&self) -> &[f64] {
        &self.accel
    }

    /// Drive torque on the crank τ of the last evaluation (N m).
    pub fn torque(&self) -> f64 {
        self.torque
    }

    /// Natural scale of each state component: modal coordinates in units of their static
    /// deflection under the link's weight, their rates in units of that deflection times
    /// the mode's frequency.
    pub fn state_scale(&self) -> DVector<f64> {
        let ny = self.free_coordinates();
        let mut scale = DVector::from_element(2 * ny, 1.0);
        let layout = self.eom.layout();
        // Joint angles in radians, eccentricities in units of the clearance; their rates
        // per radian of crank (JointLaw::rate_scale).
        let model = self.eom.model();
        let crank_rate = model.drive.speed.abs().max(1.0);
        for (site, joint) in model.joint_laws.iter().enumerate() {
            let law = joint.law.law();
            let position = law.coordinate_scale();
            let rate = law.rate_scale(crank_rate);
            for k in layout.joint_range(site) {
                scale[k - 1] = position;
                scale[ny + k - 1] = rate;
            }
        }
        for (j, link) in self.eom.model().links().iter().enumerate() {
            let r = layout.modal(j);
            for ((k, q), w) in r.zip(link.modal_scale()).zip(link.natural_frequencies()) {
                scale[k - 1] = q;
                scale[ny + k - 1] = q * w;
            }
        }
        scale
    }

    /// Largest rate in the system: crank speed, the joint's own rate or the highest modal
    /// frequency, at least 1 rad/s (rad/s).
    fn fastest_rate(&self) -> f64 {
        self.eom
            .model()
            .links()
            .iter()
            .flat_map(|l| l.natural_frequencies().iter().copied())
            .fold(self.non_modal_rate(), f64::max)
    }

    /// The fastest rate other than the modes' (rad/s): the crank's, and the joints' own
    /// rates: the clearance link's swing under the bearing body's weight, sqrt(g₀/c); the
    /// journal's vibration on the Hertz contact at 1 % of the clearance (at least 1).
    fn non_modal_rate(&self) -> f64 {
        let model = self.eom.model();
        let joints = (0..model.joint_laws.len()).map(|site| {
            let law = model.joint_laws[site].law.law();
            law.natural_rate(model.bearing_mass_at(site))
        });
        joints.fold(model.drive.speed.abs().max(1.0), f64::max)
    }

    /// The rule for `τ̇` of this system (see [`DerivativeRule`]).
    pub(super) fn derivative_rule(&self) -> DerivativeRule {
        DerivativeRule::new(
            self.fastest_rate(),
            self.non_modal_rate(),
            self.eom.model().drive.speed,
        )
    }

    /// Input power, dissipated power and |input power| at `(t, y, ẏ)` (W).
    pub(super) fn powers(
        &mut self,
        t: f64,
        y: &[f64],
        ydot: &[f64],
    ) -> Result<Powers, KinematicsError> {
        self.evaluate(t, y, ydot)?;
        Ok(self.powers_of_last())
    }

    /// [`Self::powers`] of the last evaluation.
    fn powers_of_last(&self) -> Powers {
        let p = self.torque * self.v[0];
        Powers {
            input: p,
            dissipated: self.eom.dissipation(&self.v),
            magnitude: p.abs(),
        }
    }
}

impl OdeSystem for ConstantSpeed<'_> {
    fn dimension(&self) -> usize {
        2 * self.free_coordinates()
    }

    /// `X = (y, ẏ)`.
    fn second_order(&self) -> usize {
        self.free_coordinates()
    }

    /// The joint laws' coordinates and rates: a contact law's force changes within a few
    /// steps, the modes' stiffness not at all.
    fn fast_components(&self) -> Vec<usize> {
        let ny = self.free_coordinates();
        let layout = self.eom.layout();
        let joints =
            (0..self.eom.model().joint_laws.len()).flat_map(|site| layout.joint_range(site));
        joints.flat_map(|k| [k - 1, ny + k - 1]).collect()
    }

    fn rhs(&mut self, t: f64, x: &DVector<f64>, dxdt: &mut DVector<f64>) -> Result<(), String> {
        let ny = self.free_coordinates();
        let (y, ydot) = x.as_slice().split_at(ny);
        self.evaluate(t, y, ydot).map_err(|e| e.to_string())?;
        self.history.record(t, self.powers_of_last());
        dxdt.as_mut_slice()[..ny].copy_from_slice(ydot);
        dxdt.as_mut_slice()[ny..].copy_from_slice(&self.accel);
        Ok(())
    }
}

/// A central-difference rule for `τ̇` along the flow. The error of a difference with step
/// `h` is truncation `(h Ω)^p` (Ω the fastest rate, p the order) plus the round-off of
/// shifting the crank angle, `ε_θ/(h |ω|)` with `ε_θ ≈ 1e-15` rad. The second-order rule at
/// its best step has an error `≈ (ε_θ Ω/|ω|)^{2/3}`: with rigid links (Ω = ω) 1.6e-10, so it
/// is used there (two evaluations); stiff modes need the fourth-order rule with
/// `h = 1e-3/Ω` (four evaluations, error ≈ 1e-13 + 1e-12 while Ω/ω ≤ 1e6).
///
/// Stiffer modes do not need that step. The differences are taken along the straight
/// path `(y + s ẏ, ẏ + s ÿ)`, not along the flow, and on that path a mode enters τ
/// linearly (`M_θq q̈` with `q̈ = −ω_q² (q + s q̇) + …`) or quadratically (gyroscopic
/// terms): polynomials of degree ≤ 2 in `s`, which the stencil differentiates exactly
/// whatever `h ω_q`. Only the crank's and the joint's rates (`Ω_s`, the journal's
/// contact is not polynomial) bound the step, so `h` is never below
/// `min(1e-3/Ω_s, 1e-6/|ω|)`: a crank-angle shift of 1e-6 rad, round-off 1e-9. Without
/// that floor the round-off `1e-12 Ω/ω` reached 8 % of `L di/dt` at EI = 1e17 N m²
/// (Ω/ω = 1e10); with it the peak voltage there is 31.50074 V against 31.50070 V at
/// 1e10, and a free vibration at hΩ ≫ 1 (an undeformed start) gives the same τ̇ to 1e-10.
pub(super) struct DerivativeRule {
    stencil: &'static [(f64, f64)],
    denominator: f64,
    step: f64,
}

impl DerivativeRule {
    fn new(fastest: f64, non_modal: f64, crank_speed: f64) -> Self {
        const ROUND_OFF: f64 = 1e-15;
        /// The smallest crank-angle shift of the fourth-order rule (rad).
        const MIN_SHIFT: f64 = 1e-6;
        let omega = crank_speed.abs();
        let second_order_error =
            (ROUND_OFF * fastest / omega.max(f64::MIN_POSITIVE)).powf(2.0 / 3.0);
        if omega > 0.0 && second_order_error < 1e-9 {
            DerivativeRule {
                stencil: &[(1.0, 1.0), (-1.0, -1.0)],
                denominator: 2.0,
                step: (3.0 * ROUND_OFF / (fastest * fastest * omega)).cbrt(),
            }
        } else {
            let floor = if omega > 0.0 {
                (1e-3 / non_modal).min(MIN_SHIFT / omega)
            } else {
                0.0
            };
            DerivativeRule {
                stencil: &[(1.0, 8.0), (-1.0, -8.0), (2.0, -1.0), (-2.0, 1.0)],
                denominator: 12.0,
                step: (1e-3 / fastest).max(floor),
            }
        }
    }
}

impl OscillatorSystem for ConstantSpeed<'_> {
    /// Mode i of link j: `w = ω_i² − θ̇_j(t)²` (the centrifugal softening of the modal
    /// equation `m (q̈ + ω_i² q) = m θ̇_j² q + F(t)` at a prescribed chord motion) and
    /// `c = 2 ζ ω_i`. Exact for the ideal joint, whose chords move with the crank alone.
    fn oscillators(&mut self, t: f64, w: &mut [f64], c: &mut [f64]) -> Result<(), String> {
        let drive = &self.eom.model().drive;
        self.x[0] = drive.crank_angle(t);
        self.v[0] = drive.speed;
        self.eom
            .solve_kinematics(&self.x, &self.v)
            .map_err(|e| e.to_string())?;
        let model = self.eom.model();
        let layout = self.eom.layout().clone();
        for (j, link) in model.links().iter().enumerate() {
            let rate = self.eom.frames()[j].rate;
            let modal_mass = link.modal_mass();
            for (i, k) in layout.modal(j).enumerate() {
                let omega = link.natural_frequencies()[i];
                w[k - 1] = omega * omega - rate * rate;
                c[k - 1] = link.modal_damping_coefficient(i) / modal_mass;
            }
        }
        Ok(())
    }
}

impl RunSystem for ConstantSpeed<'_> {
    fn equations(&self) -> &EquationsOfMotion<'_> {
        &self.eom
    }
    fn initial(&mut self, rigid: &Model) -> Result<DVector<f64>, SimulationError> {
        let (y, ydot) = initial_state(self, rigid)?;
        Ok(DVector::from_iterator(
            2 * y.len(),
            y.into_iter().chain(ydot),
        ))
    }
    fn scale(&self) -> DVector<f64> {
        self.state_scale()
    }
    fn coordinate_offsets(&self) -> (isize, isize) {
        (-1, self.free_coordinates() as isize - 1)
    }
    fn powers_at(&mut self, t: f64, state: &DVector<f64>) -> Result<Powers, KinematicsError> {
        let (y, ydot) = state.as_slice().split_at(self.free_coordinates());
        self.powers(t, y, ydot)
    }
    fn recorded_powers(&self, t: f64) -> Option<Powers> {
        self.history.find(t)
    }
    fn sample(
        &mut self,
        recorder: &mut Recorder,
        t: f64,
        state: &DVector<f64>,
    ) -> Result<Sample, SimulationError> {
        let (y, ydot) = state.as_slice().split_at(self.free_coordinates());
        recorder.measure(self, t, y, ydot)
    }
    fn joint_state_indices(&self) -> (usize, usize) {
        (0, self.free_coordinates())
    }
    /// A copy: its evaluations depend on the state and the contact states alone.
    fn output_system(&self) -> Option<Self> {
        Some(self.clone())
    }

    fn contact_mut(&mut self, site: usize) -> &mut ContactState {
        &mut self.eom.contacts[site]
    }
}
