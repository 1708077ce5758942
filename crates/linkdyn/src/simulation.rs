//! A run: the initial state, the integration and the sampling of the outputs.
//!
//! # Constant crank speed
//!
//! The crank is prescribed, `θ2 = θ2(0) + ω t`, `θ̇2 = ω`, `θ̈2 = 0`. With
//! `x = (θ2, y)` the rows of `M ẍ = Q + τ e_θ2` without θ2 give the motion of the other
//! coordinates and the θ2 row gives the drive torque:
//!
//! ```text
//! M_yy ÿ = Q_y,        τ = M_θy ÿ − Q_θ
//! ```
//!
//! The first-order state `X = (y, ẏ)` is integrated by the Radau IIA method of
//! [`crate::integration`]; with rigid links and an ideal joint `y` is empty and τ is an
//! algebraic function of time, evaluated at each sample without integrating.
//!
//! # Current and voltage
//!
//! `i = (τ + n TL + n² B ω)/(n Km)` and `V = R i + L di/dt + n Kg ω`. The current rate is
//! `di/dt = τ̇/(n Km)`, and `τ̇` is the derivative of τ along the flow: a central difference
//! of the torque function over the states `X + s Ẋ` at `t + s`. With stiff modes it is the
//! fourth-order rule, `s ∈ {±h, ±2h}`, `h = 10⁻³/ω_max` (`ω_max` the largest rate: crank,
//! joint or highest mode) with a floor of a 10⁻⁶ rad crank shift: the modes enter the
//! differenced path polynomially, so only the crank's and the joint's rates bound the step
//! (see `DerivativeRule`). With rigid links the second-order rule at its optimal step is
//! as accurate (≈ 2e-10) for half the evaluations.
//!
//! # Initial state
//!
//! - quasi-static: `y(0)` solves `ÿ(0, y, ẏ) = 0` (every generalised force on `y` balanced
//!   with zero accelerations; Newton's method) and `ẏ(0)` is the rate of that solution,
//!   a central difference of the balanced `y` at `t = ±h_qs`, `h_qs = 10⁻⁴` of a crank
//!   period, iterated twice so that the velocity-dependent terms use the final `ẏ`;
//! - undeformed: `y = 0`, `ẏ = 0`.
//!
//! # Energy
//!
//! The input work `∫ τ θ̇2 dt`, the dissipated energy and the throughput `∫ |τ θ̇2| dt` are
//! quadratures integrated with the collocation formula of each accepted step (the stage
//! values; the Radau IIA weights at the step end, the collocation polynomial at samples
//! inside a step). For the algebraic rigid case they use 4-point Gauss–Legendre on each
//! output interval.

use crate::analysis::dominant_frequency;
use crate::dynamics::{Energies, EquationsOfMotion};
use crate::integration::{
    radau_b, Etdrk4, OdeSystem, OscillatorSystem, Radau5, RadauOptions, SolverError, Time, RADAU_C,
};
use crate::joint::{ContactState, JointLoad, JointModel};
use crate::kinematics::KinematicsError;
use crate::mechanism::{BodyKind, Connection, Template};
use crate::model::{stiffness_ratio, Model, RIGID_STIFFNESS_RATIO};
use crate::output::{
    quantiles, ClearanceLinkSummary, ColumnSet, ContactSummary, EnergySummary, FreeDriveSummary,
    LinkFrequency, SignalStats, SolverSummary, Summary, TimeSeries,
};
use crate::scenario::{DriveMode, DriveStart, InitialDeflection, IntegratorChoice};
use crate::structural::{ModeMonitor, StructuralPlan};
use nalgebra::{DMatrix, DVector};
use std::f64::consts::PI;
use std::fmt;
use std::ops::ControlFlow;
use std::time::Instant;

/// Why a run failed.
#[derive(Clone, Debug, PartialEq)]
pub enum SimulationError {
    /// The loop could not be solved at time `t`.
    Kinematics { t: f64, source: KinematicsError },
    /// The integrator failed (its message names the time).
    Solver(SolverError),
    /// The quasi-static start did not converge.
    QuasiStatic { t: f64, reason: String },
    /// An output became NaN or infinite (the first such column and sample time): the
    /// run's scales are beyond what f64 carries.
    NonFinite { column: String, t: f64 },
    /// The integrator used up `simulation.max_steps` at time `t`; `reason` says what set
    /// the step size and which key would help.
    StepLimit {
        t: f64,
        max_steps: usize,
        reason: String,
        impacts: usize,
    },
    /// The caller cancelled the run at time `t` ([`simulate_cancellable`]).
    Cancelled { t: f64 },
}

impl SimulationError {
    /// The simulated time at which the run failed, where one is known.
    pub fn time(&self) -> Option<f64> {
        match self {
            SimulationError::Kinematics { t, .. }
            | SimulationError::QuasiStatic { t, .. }
            | SimulationError::NonFinite { t, .. }
            | SimulationError::StepLimit { t, .. }
            | SimulationError::Cancelled { t } => Some(*t),
            SimulationError::Solver(e) => e.time(),
        }
    }
}

impl fmt::Display for SimulationError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SimulationError::Kinematics { t, source } => {
                write!(f, "at t = {}: {source}", Time(*t))
            }
            SimulationError::Solver(e) => write!(f, "integrator failed: {e}"),
            SimulationError::NonFinite { column, t } => write!(
                f,
                "the output `{column}` is not finite at t = {}: the scenario's values are \
                 beyond what 64-bit floating point carries (check their scales)",
                Time(*t)
            ),
            SimulationError::StepLimit {
                t,
                max_steps,
                reason,
                impacts,
            } => {
                write!(
                    f,
                    "integrator failed: simulation.max_steps = {max_steps} steps used up at t = {}",
                    Time(*t)
                )?;
                if *impacts > 0 {
                    write!(f, " ({impacts} impacts so far)")?;
                }
                write!(f, "; {reason}")
            }
            SimulationError::Cancelled { t } => write!(f, "cancelled at t = {}", Time(*t)),
            SimulationError::QuasiStatic { t, reason } => write!(
                f,
                "quasi-static start failed at t = {}: {reason}; try initial.deflection = \"undeformed\"",
                Time(*t)
            ),
        }
    }
}

impl std::error::Error for SimulationError {}

/// Tell `progress` that the run is at `t` of `end`; its [`ControlFlow::Break`] cancels.
fn report(
    progress: &mut dyn FnMut(f64) -> ControlFlow<()>,
    t: f64,
    end: f64,
) -> Result<(), SimulationError> {
    match progress(t / end) {
        ControlFlow::Continue(()) => Ok(()),
        ControlFlow::Break(()) => Err(SimulationError::Cancelled { t }),
    }
}

impl From<SolverError> for SimulationError {
    fn from(e: SolverError) -> Self {
        SimulationError::Solver(e)
    }
}

/// The result of a run.
#[derive(Clone, Debug, PartialEq)]
pub struct Run {
    /// Sampled outputs.
    pub series: TimeSeries,
    /// Summary statistics.
    pub summary: Summary,
    /// The Poincaré section after the transient: every output column at each crossing
    /// of `analysis.poincare_angle` (see [`crate::poincare`]).
    pub poincare: TimeSeries,
}

/// The mechanism with its crank prescribed at constant speed, as a first-order system in
/// `X = (y, ẏ)`.
pub struct ConstantSpeed<'m> {
    eom: EquationsOfMotion<'m>,
    x: Vec<f64>,
    v: Vec<f64>,
    accel: Vec<f64>,
    torque: f64,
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

    /// Generalised coordinates and velocities of the last evaluation.
    pub fn generalised(&self) -> (&[f64], &[f64]) {
        (&self.x, &self.v)
    }

    /// Evaluate `ÿ` and τ at time `t` for free coordinates `y` and rates `ẏ`.
    pub fn evaluate(&mut self, t: f64, y: &[f64], ydot: &[f64]) -> Result<(), KinematicsError> {
        let drive = &self.eom.model().drive;
        self.x[0] = drive.crank_angle(t);
        self.v[0] = drive.speed;
        self.x[1..].copy_from_slice(y);
        self.v[1..].copy_from_slice(ydot);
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
    fn torque_rate_from_evaluated(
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

    /// The initial `(y, ẏ)` of a run by the rules of the model (see the module docs).
    pub fn initial_state(&mut self) -> Result<(Vec<f64>, Vec<f64>), SimulationError> {
        initial_state(self)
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
        // in those units per radian of crank.
        let position = match &self.eom.model().joint {
            JointModel::Contact(c) => c.clearance,
            _ => 1.0,
        };
        for k in 0..layout.joint {
            scale[k] = position;
            scale[ny + k] = position * self.eom.model().drive.speed.abs().max(1.0);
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

    /// The fastest rate other than the modes' (rad/s): the crank's, and the joint's own
    /// rate: the clearance link's swing under the coupler's weight, sqrt(g₀/c); the
    /// journal's vibration on the Hertz contact at 1 % of the clearance (at least 1).
    fn non_modal_rate(&self) -> f64 {
        let model = self.eom.model();
        let mass = model.bearing_mass();
        let joint = match &model.joint {
            JointModel::Ideal => 0.0,
            JointModel::ClearanceLink(l) => (9.81 / l.clearance).sqrt(),
            JointModel::Contact(c) => c.natural_rate(mass),
        };
        model.drive.speed.abs().max(joint).max(1.0)
    }

    /// The rule for `τ̇` of this system (see [`DerivativeRule`]).
    fn derivative_rule(&self) -> DerivativeRule {
        DerivativeRule::new(
            self.fastest_rate(),
            self.non_modal_rate(),
            self.eom.model().drive.speed,
        )
    }

    /// Input power, dissipated power and |input power| at `(t, y, ẏ)` (W).
    fn powers(&mut self, t: f64, y: &[f64], ydot: &[f64]) -> Result<[f64; 3], KinematicsError> {
        self.evaluate(t, y, ydot)?;
        Ok(self.powers_of_last())
    }

    /// [`Self::powers`] of the last evaluation.
    fn powers_of_last(&self) -> [f64; 3] {
        let p = self.torque * self.v[0];
        [p, self.eom.dissipation(&self.v), p.abs()]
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
struct DerivativeRule {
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

/// Quadratures carried along the run: input work, dissipated energy, throughput (J).
type Work = [f64; 3];

/// `∫₀^θ ℓ_i(s) ds` for the Lagrange basis on the Radau nodes.
fn collocation_weights(theta: f64) -> [f64; 3] {
    let c = RADAU_C;
    let mut w = [0.0; 3];
    for i in 0..3 {
        let (j, k) = ((i + 1) % 3, (i + 2) % 3);
        let den = (c[i] - c[j]) * (c[i] - c[k]);
        w[i] =
            (theta.powi(3) / 3.0 - (c[j] + c[k]) * theta * theta / 2.0 + c[j] * c[k] * theta) / den;
    }
    w
}

/// Appends samples to a time series.
struct Recorder<'m> {
    series: TimeSeries,
    /// Rigid counterpart for the reference current (none when the model is rigid).
    rigid: Option<ConstantSpeed<'m>>,
    derivative: DerivativeRule,
    initial_energy: Option<f64>,
    throughput: f64,
    modal_values: Vec<f64>,
    /// Rates of the joint's and the modal coordinates of the last sample.
    rate_values: Vec<f64>,
    full_accel: Vec<f64>,
    /// Contact onsets after t = 0.
    impacts: usize,
    /// Armature resistance, for the copper loss (Ω).
    resistance: f64,
    /// What each pushed sample is, in push order (outputs only when empty).
    roles: Vec<Role>,
    pushed: usize,
    /// The Poincaré section: the outputs at each crossing of the section angle.
    section: TimeSeries,
}

/// What a sample of the schedule is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Role {
    output: bool,
    section: bool,
}

impl<'m> Recorder<'m> {
    fn new(model: &Model, rigid_model: &'m Model, system: &ConstantSpeed) -> Self {
        let mut series = TimeSeries::default();
        for (name, link) in model.body_names().zip(model.links()) {
            for i in 0..link.modes() {
                series
                    .modal
                    .push((format!("q_{name}_{}", i + 1), Vec::new()));
            }
        }
        series.set = match model.mechanism.template {
            Template::FourBar(_) => ColumnSet::FourBar,
            Template::SliderCrank { .. } => ColumnSet::SliderCrank,
            Template::Custom => ColumnSet::Custom,
        };
        series.extra = mechanism_columns(model)
            .into_iter()
            .map(|(name, unit)| (name, unit, Vec::new()))
            .collect();
        let mut section = series.clone();
        let joint: &[&str] = match model.joint {
            JointModel::Ideal => &[],
            JointModel::ClearanceLink(_) => &["alpha2"],
            JointModel::Contact(_) => &["ex", "ey"],
        };
        section.rates = joint
            .iter()
            .map(|n| n.to_string())
            .chain(series.modal.iter().map(|(n, _)| n.clone()))
            .map(|n| (format!("{n}_rate"), Vec::new()))
            .collect();
        Recorder {
            section,
            roles: Vec::new(),
            pushed: 0,
            series,
            rigid: (!model.is_ideal_rigid() || model.drive.is_free())
                .then(|| ConstantSpeed::new(rigid_model)),
            derivative: system.derivative_rule(),
            initial_energy: None,
            throughput: 0.0,
            modal_values: Vec::new(),
            rate_values: Vec::new(),
            full_accel: Vec::new(),
            impacts: 0,
            resistance: model.motor.resistance,
        }
    }

    /// The mechanism's part of a sample from an evaluated system (`eom` holds the state
    /// `x, v`; `self.full_accel` holds `ẍ`). The modal coordinates go to `self.modal_values`.
    fn mechanism_part(
        &mut self,
        eom: &mut EquationsOfMotion,
        x: &[f64],
        v: &[f64],
        t: f64,
    ) -> Sample {
        let model = eom.model();
        self.modal_values.clear();
        self.modal_values
            .extend_from_slice(&x[1 + eom.layout().joint..]);
        self.rate_values.clear();
        self.rate_values.extend_from_slice(&v[1..]);
        Sample {
            t,
            kinematics: Pose::of(eom, x[0]),
            torque: 0.0,
            torque_rate: 0.0,
            crank_momentum: 0.0,
            momentum_rate: 0.0,
            current: 0.0,
            voltage: 0.0,
            current_rigid: 0.0,
            deflections: (0..model.links().len())
                .map(|j| eom.mid_span_deflection(j, x))
                .collect(),
            energies: eom.energies_of_last(x, v),
            drive_energy: 0.0,
            controller_integral: None,
            joint_force: eom.joint_force_on_coupler(x, &self.full_accel),
            extra: mechanism_values(eom, x, &self.full_accel),
            joint_angle: matches!(model.joint, JointModel::ClearanceLink(_)).then(|| x[1]),
            journal: matches!(model.joint, JointModel::Contact(_)).then(|| Journal {
                eccentricity: [x[1], x[2]],
                load: eom.joint_load,
                in_contact: eom.contact.active,
            }),
        }
    }

    /// The current rigid links with an ideal joint need at constant speed at this crank
    /// angle (at the time the prescribed crank reaches it).
    fn reference_current(
        &mut self,
        model: &Model,
        crank_angle: f64,
        t: f64,
    ) -> Result<Option<f64>, SimulationError> {
        let Some(rigid) = &mut self.rigid else {
            return Ok(None);
        };
        let drive = &model.drive;
        let t_ref = if drive.speed == 0.0 {
            t
        } else {
            (crank_angle - drive.initial_angle) / drive.speed
        };
        rigid
            .evaluate(t_ref, &[], &[])
            .map_err(|source| SimulationError::Kinematics { t, source })?;
        Ok(Some(model.motor.current_for_torque(
            rigid.torque,
            drive.speed,
            0.0,
        )))
    }

    /// Evaluate every output of the prescribed-crank system at `(t, y, ẏ)`.
    fn measure(
        &mut self,
        sys: &mut ConstantSpeed,
        t: f64,
        y: &[f64],
        ydot: &[f64],
    ) -> Result<Sample, SimulationError> {
        let kin_err = |source| SimulationError::Kinematics { t, source };
        let model = sys.eom.model();
        let omega = model.drive.speed;
        sys.evaluate(t, y, ydot).map_err(kin_err)?;
        self.full_accel.clear();
        self.full_accel.push(0.0);
        self.full_accel.extend_from_slice(&sys.accel);
        let mut sample = self.mechanism_part(&mut sys.eom, &sys.x, &sys.v, t);
        sample.torque = sys.torque;
        sample.crank_momentum = sys.crank_momentum();
        // τ̇ and ṗ_θ along the flow (this moves the system's buffers off the sample state).
        (sample.torque_rate, sample.momentum_rate) = if omega == 0.0 && y.is_empty() {
            (0.0, 0.0)
        } else {
            sys.torque_rate_from_evaluated(t, y, ydot, &self.derivative)
                .map_err(kin_err)?
        };
        let motor = &model.motor;
        sample.current = motor.current_for_torque(sample.torque, omega, 0.0);
        sample.voltage = motor.voltage(
            sample.current,
            motor.current_rate_for_torque_rate(sample.torque_rate),
            omega,
        );
        sample.current_rigid = self
            .reference_current(model, sample.kinematics.crank_angle, t)?
            .unwrap_or(sample.current);
        Ok(sample)
    }

    /// Evaluate every output of the free-crank system at state `X`.
    fn measure_free(
        &mut self,
        sys: &mut FreeCrank,
        t: f64,
        state: &DVector<f64>,
    ) -> Result<Sample, SimulationError> {
        sys.evaluate(t, state.as_slice())
            .map_err(|source| SimulationError::Kinematics { t, source })?;
        self.full_accel.clear();
        self.full_accel.extend_from_slice(&sys.accel);
        let n = sys.accel.len();
        let (x, v) = state.as_slice()[..2 * n].split_at(n);
        let mut sample = self.mechanism_part(&mut sys.eom, x, v, t);
        let model = sys.eom.model();
        sample.torque = sys.torque;
        sample.current = state[2 * n];
        sample.voltage = sys.voltage;
        sample.drive_energy = sys.drive_energy(state.as_slice());
        sample.controller_integral = sys.closed_loop.then(|| state[2 * n + 1]);
        sample.current_rigid = self
            .reference_current(model, x[0], t)?
            .unwrap_or(sample.current);
        Ok(sample)
    }

    /// Append a measured sample with the quadratures up to its time.
    /// Record a sample of the schedule: an output, a section point, or both.
    fn push(&mut self, sample: &Sample, work: Work) {
        let role = self.roles.get(self.pushed).copied().unwrap_or(Role {
            output: true,
            section: false,
        });
        self.pushed += 1;
        let energy = sample.energies.mechanical() + sample.drive_energy;
        let e0 = *self.initial_energy.get_or_insert(energy);
        if role.output {
            self.throughput = work[2];
            let (context, outputs, _) = self.split();
            context.fill(outputs, sample, work, energy - e0);
        }
        if role.section {
            self.push_section(sample, work);
        }
    }

    /// Record a crossing of the section angle found between samples (a free crank).
    fn push_section(&mut self, sample: &Sample, work: Work) {
        let energy = sample.energies.mechanical() + sample.drive_energy;
        let e0 = *self.initial_energy.get_or_insert(energy);
        let (context, _, section) = self.split();
        context.fill(section, sample, work, energy - e0);
    }

    /// What [`FillContext::fill`] needs of the recorder, borrowed apart from the two
    /// series it fills: the outputs and the Poincaré section.
    fn split(&mut self) -> (FillContext<'_>, &mut TimeSeries, &mut TimeSeries) {
        let Recorder {
            series,
            section,
            impacts,
            resistance,
            modal_values,
            rate_values,
            ..
        } = self;
        let context = FillContext {
            impacts: *impacts,
            resistance: *resistance,
            modal_values,
            rate_values,
        };
        (context, series, section)
    }
}

/// The recorder's state a sample's row is made with.
struct FillContext<'a> {
    impacts: usize,
    resistance: f64,
    modal_values: &'a [f64],
    rate_values: &'a [f64],
}

impl FillContext<'_> {
    /// Append a sample's outputs to `s` (`gained`: the energy change since t = 0).
    fn fill(&self, s: &mut TimeSeries, sample: &Sample, work: Work, gained: f64) {
        let kin = &sample.kinematics;
        let angles = &kin.angles;
        s.t.push(sample.t);
        s.theta2.push(angles[0]);
        s.omega2.push(kin.rates[0]);
        if s.set != ColumnSet::Custom {
            s.theta3.push(angles[1]);
            s.omega3.push(kin.rates[1]);
            s.w_crank_mid.push(sample.deflections[0]);
        }
        if s.set == ColumnSet::FourBar {
            s.theta4.push(angles[2]);
            s.omega4.push(kin.rates[2]);
            s.w_coupler_mid.push(sample.deflections[1]);
            s.w_rocker_mid.push(sample.deflections[2]);
        }
        s.torque.push(sample.torque);
        s.current.push(sample.current);
        s.voltage.push(sample.voltage);
        s.electrical_power.push(sample.voltage * sample.current);
        s.copper_loss
            .push(self.resistance * sample.current * sample.current);
        if let Some(integral) = sample.controller_integral {
            s.controller_integral.push(integral);
        }
        s.current_rigid.push(sample.current_rigid);
        s.joint_force_x.push(sample.joint_force.x);
        s.joint_force_y.push(sample.joint_force.y);
        if let Some(alpha) = sample.joint_angle {
            s.alpha2.push(alpha);
        }
        if let Some(j) = &sample.journal {
            s.ex.push(j.eccentricity[0]);
            s.ey.push(j.eccentricity[1]);
            s.penetration.push(j.load.penetration);
            s.contact_force.push(j.load.normal_force);
            s.friction_force.push(j.load.friction_force);
            s.in_contact.push(if j.in_contact { 1.0 } else { 0.0 });
            s.impacts.push(self.impacts as f64);
        }
        for ((_, _, column), v) in s.extra.iter_mut().zip(&sample.extra) {
            column.push(*v);
        }
        s.kinetic_energy.push(sample.energies.kinetic);
        s.elastic_energy.push(sample.energies.elastic);
        s.gravitational_energy.push(sample.energies.gravitational);
        s.input_work.push(work[0]);
        s.dissipated_energy.push(work[1]);
        s.energy_residual.push(work[0] - work[1] - gained);
        for ((_, col), q) in s.modal.iter_mut().zip(self.modal_values) {
            col.push(*q);
        }
        if s.rates.len() == self.rate_values.len() {
            for ((_, col), r) in s.rates.iter_mut().zip(self.rate_values) {
                col.push(*r);
            }
        }
    }
}

/// The slider-crank's own columns, in order.
const SLIDER_CRANK_COLUMNS: [(&str, &str); 5] = [
    ("w_rod_mid", "m"),
    ("slider_position", "m"),
    ("slider_velocity", "m/s"),
    ("slider_acceleration", "m/s²"),
    ("guide_force", "N"),
];

/// The mechanism's own columns (name, unit), after the common ones: the slider-crank's
/// [`SLIDER_CRANK_COLUMNS`]; a custom mechanism's per body in body order (a bar other
/// than the driven one: `theta_<name>`, `omega_<name>`; a flexible bar: `w_<name>_mid`; a
/// block: `<name>_position`, `<name>_velocity`, `<name>_acceleration` along its guide),
/// then per joint its point `<name>_x`, `<name>_y` (a revolute joint's pin, a prismatic
/// joint's block) and `<name>_force_x`, `<name>_force_y` (the journal side's force on the
/// bearing side; a prismatic joint's: the guide's force on its block).
fn mechanism_columns(model: &Model) -> Vec<(String, &'static str)> {
    let mechanism = &model.mechanism;
    match mechanism.template {
        Template::FourBar(_) => Vec::new(),
        Template::SliderCrank { .. } => SLIDER_CRANK_COLUMNS
            .iter()
            .map(|(name, unit)| (name.to_string(), *unit))
            .collect(),
        Template::Custom => {
            let topology = &mechanism.topology;
            let driven = topology.driven_body();
            let mut columns = Vec::new();
            for (j, (body, link)) in topology.bodies.iter().zip(&mechanism.bodies).enumerate() {
                let name = &body.name;
                match body.kind {
                    BodyKind::Bar { .. } => {
                        if j != driven {
                            columns.push((format!("theta_{name}"), "rad"));
                            columns.push((format!("omega_{name}"), "rad/s"));
                        }
                        if link.modes() > 0 {
                            columns.push((format!("w_{name}_mid"), "m"));
                        }
                    }
                    BodyKind::Block => {
                        columns.push((format!("{name}_position"), "m"));
                        columns.push((format!("{name}_velocity"), "m/s"));
                        columns.push((format!("{name}_acceleration"), "m/s²"));
                    }
                }
            }
            for joint in &topology.joints {
                let name = &joint.name;
                columns.push((format!("{name}_x"), "m"));
                columns.push((format!("{name}_y"), "m"));
                columns.push((format!("{name}_force_x"), "N"));
                columns.push((format!("{name}_force_y"), "N"));
            }
            columns
        }
    }
}

/// The values of [`mechanism_columns`] at the last assembly, with generalised
/// coordinates `x` and accelerations `a` (the joint forces of the last
/// [`EquationsOfMotion::joint_forces`]).
fn mechanism_values(eom: &mut EquationsOfMotion, x: &[f64], a: &[f64]) -> Vec<f64> {
    let model = eom.model();
    let mechanism = &model.mechanism;
    match mechanism.template {
        Template::FourBar(_) => Vec::new(),
        Template::SliderCrank { guide_angle, .. } => {
            let (e, n) = crate::link::frame(guide_angle);
            let [position, velocity, acceleration] = slide(&eom.frames()[SLIDER], e, a);
            let guide = eom.joint_forces_at(GUIDE);
            vec![
                eom.mid_span_deflection(1, x),
                position,
                velocity,
                acceleration,
                n.dot(&guide),
            ]
        }
        Template::Custom => {
            let topology = &mechanism.topology;
            let driven = topology.driven_body();
            let mut values = Vec::new();
            for (j, (body, link)) in topology.bodies.iter().zip(&mechanism.bodies).enumerate() {
                let frame = &eom.frames()[j];
                match body.kind {
                    BodyKind::Bar { .. } => {
                        if j != driven {
                            values.push(frame.axis.y.atan2(frame.axis.x));
                            values.push(frame.rate);
                        }
                        if link.modes() > 0 {
                            values.push(eom.mid_span_deflection(j, x));
                        }
                    }
                    BodyKind::Block => values.extend(slide(frame, frame.axis, a)),
                }
            }
            for (k, joint) in topology.joints.iter().enumerate() {
                let p = match joint.connection {
                    Connection::Revolute { journal, .. } => eom.linkage.anchor(&journal),
                    Connection::Prismatic { body, .. } => eom.frames()[body].origin,
                };
                let f = eom.joint_forces_at(k);
                values.extend([p.x, p.y, f.x, f.y]);
            }
            values
        }
    }
}

/// A block's guide coordinate, its rate and its acceleration along the guide direction
/// `e`, for generalised accelerations `a`.
fn slide(frame: &crate::kinematics::BodyFrame, e: nalgebra::Vector2<f64>, a: &[f64]) -> [f64; 3] {
    let mut acceleration = frame.convective.xy();
    for (k, column) in frame.jacobian.iter().enumerate() {
        acceleration += column.xy() * a[k];
    }
    [frame.slide[0], frame.slide[1], e.dot(&acceleration)]
}

/// The slider-crank's slider body and its guide joint.
const SLIDER: usize = 2;
const GUIDE: usize = 3;

/// Instantaneous outputs at one output time.
struct Sample {
    t: f64,
    kinematics: Pose,
    torque: f64,
    torque_rate: f64,
    /// Crank momentum p_θ and its rate along the flow (prescribed crank only).
    crank_momentum: f64,
    momentum_rate: f64,
    current: f64,
    voltage: f64,
    current_rigid: f64,
    deflections: Vec<f64>,
    energies: Energies,
    joint_force: nalgebra::Vector2<f64>,
    /// The mechanism's own columns' values ([`mechanism_columns`]).
    extra: Vec<f64>,
    joint_angle: Option<f64>,
    journal: Option<Journal>,
    /// Energy stored in the motor: `½ L i² + ½ n² J θ̇2²` (free crank only) (J).
    drive_energy: f64,
    /// PI integral state (closed loop only) (V).
    controller_integral: Option<f64>,
}

/// The bodies' angles and rates at a sample.
#[derive(Clone, Debug, Default)]
struct Pose {
    /// Crank angle θ2 as given (rad).
    crank_angle: f64,
    /// Body angles, θ2 first as given, the others in (−π, π] (rad).
    angles: Vec<f64>,
    /// Body rates (rad/s).
    rates: Vec<f64>,
}

impl Pose {
    fn of(eom: &EquationsOfMotion, crank_angle: f64) -> Pose {
        let frames = eom.frames();
        Pose {
            crank_angle,
            angles: frames
                .iter()
                .enumerate()
                .map(|(j, f)| {
                    if eom.is_crank(j) {
                        crank_angle
                    } else {
                        f.axis.y.atan2(f.axis.x)
                    }
                })
                .collect(),
            rates: frames.iter().map(|f| f.rate).collect(),
        }
    }
}

/// The contact joint's journal at a sample.
struct Journal {
    eccentricity: [f64; 2],
    load: JointLoad,
    in_contact: bool,
}

impl Sample {
    /// Input power, dissipated power, |input power| and the rate of the input power.
    fn powers(&self) -> ([f64; 3], f64) {
        let omega = self.kinematics.rates[0];
        let p = self.torque * omega;
        (
            [p, self.energies.dissipation, p.abs()],
            self.torque_rate * omega,
        )
    }
}

/// Output times `0, Δt, 2Δt, …` and the end time.
fn output_times(duration: f64, step: f64) -> Vec<f64> {
    let n = (duration / step * (1.0 + 1e-12)).floor() as usize;
    let mut times: Vec<f64> = (0..=n).map(|k| k as f64 * step).collect();
    if duration - times[n] > 1e-9 * step {
        times.push(duration);
    }
    times
}

/// The instants a prescribed crank passes the section angle θ_P (mod 2π) in `[0, T]`:
/// `θ2(0) + ω t = θ_P + 2π k`, every period `2π/|ω|` from the first (none at rest).
fn section_times(model: &Model) -> Vec<f64> {
    let omega = model.drive.speed;
    if omega == 0.0 {
        return Vec::new();
    }
    let period = 2.0 * PI / omega.abs();
    let offset = (model.simulation.poincare_angle - model.drive.initial_angle) / omega;
    let mut first = offset.rem_euclid(period);
    if period - first < 1e-12 * period {
        first = 0.0;
    }
    let end = model.simulation.duration * (1.0 + 1e-12);
    (0..)
        .map(|k| first + k as f64 * period)
        .take_while(|t| *t <= end)
        .collect()
}

/// The merged, sorted instants of the outputs and the section, with the role of each (an
/// instant within 1e-12 of the span of both is one sample with both roles).
fn schedule(outputs: &[f64], sections: &[f64]) -> (Vec<f64>, Vec<Role>) {
    let span = outputs.last().copied().unwrap_or(0.0).max(1.0);
    let (mut i, mut j) = (0, 0);
    let mut times = Vec::with_capacity(outputs.len() + sections.len());
    let mut roles = Vec::with_capacity(times.capacity());
    while i < outputs.len() || j < sections.len() {
        let (o, p) = (outputs.get(i).copied(), sections.get(j).copied());
        let role = match (o, p) {
            (Some(a), Some(b)) if (a - b).abs() <= 1e-12 * span => {
                i += 1;
                j += 1;
                times.push(a);
                Role {
                    output: true,
                    section: true,
                }
            }
            (Some(a), Some(b)) if a < b => {
                i += 1;
                times.push(a);
                Role {
                    output: true,
                    section: false,
                }
            }
            (Some(a), None) => {
                i += 1;
                times.push(a);
                Role {
                    output: true,
                    section: false,
                }
            }
            (_, Some(b)) => {
                j += 1;
                times.push(b);
                Role {
                    output: false,
                    section: true,
                }
            }
            (None, None) => unreachable!("the loop runs while one is left"),
        };
        roles.push(role);
    }
    (times, roles)
}

/// Balanced free coordinates at time `t` for given rates: solve `Q_k(t, y, ẏ) = 0` (the
/// generalised force, so that `ÿ_k = 0`) for the coordinates `k` with `free[k]`, the others
/// held at `guess`. Newton's method on the forces rather than on the accelerations avoids
/// the mass matrix, whose clearance-link row is nearly singular (the link is light).
fn balance(
    sys: &mut ConstantSpeed,
    t: f64,
    ydot: &[f64],
    guess: &[f64],
    scale: &[f64],
    free: &[bool],
) -> Result<Vec<f64>, SimulationError> {
    let fail = |reason: String| SimulationError::QuasiStatic { t, reason };
    let kin_err = |e: KinematicsError| fail(e.to_string());
    let idx: Vec<usize> = (0..guess.len()).filter(|&k| free[k]).collect();
    let m = idx.len();
    let mut y = guess.to_vec();
    if m == 0 {
        return Ok(y);
    }
    let mut jac = DMatrix::zeros(m, m);
    for _ in 0..30 {
        let forces =
            |sys: &mut ConstantSpeed, y: &[f64]| -> Result<DVector<f64>, SimulationError> {
                sys.evaluate(t, y, ydot).map_err(kin_err)?;
                Ok(DVector::from_iterator(
                    m,
                    idx.iter().map(|&k| sys.eom.force[1 + k]),
                ))
            };
        let f = forces(sys, &y)?;
        for (c, &j) in idx.iter().enumerate() {
            let delta = 1e-6 * scale[j].max(y[j].abs());
            let saved = y[j];
            y[j] += delta;
            let fp = forces(sys, &y)?;
            y[j] = saved;
            jac.set_column(c, &((fp - &f) / delta));
        }
        let step = jac
            .clone()
            .lu()
            .solve(&(-f))
            .ok_or_else(|| fail("the balance equations are singular".into()))?;
        let mut size: f64 = 0.0;
        for (c, &j) in idx.iter().enumerate() {
            y[j] += step[c];
            size = size.max(step[c].abs() / scale[j]);
        }
        if !size.is_finite() {
            return Err(fail("Newton's method diverged".into()));
        }
        if size < 1e-12 {
            return Ok(y);
        }
    }
    Err(fail(
        "Newton's method did not converge in 30 iterations".into(),
    ))
}

/// The stable root of the clearance-link equation `α̈2 = 0` at `t`, the other free
/// coordinates held: scan 72 angles for a sign change of `α̈2` from + to − (a restoring
/// moment: the link in tension along the joint force), refine by bisection.
fn stable_clearance_angle(
    sys: &mut ConstantSpeed,
    t: f64,
    y: &[f64],
    ydot: &[f64],
) -> Result<f64, SimulationError> {
    let mut y = y.to_vec();
    let mut alpha_acc = |sys: &mut ConstantSpeed, alpha: f64| -> Result<f64, SimulationError> {
        y[0] = alpha;
        sys.evaluate(t, &y, ydot)
            .map_err(|source| SimulationError::Kinematics { t, source })?;
        Ok(sys.accel[0])
    };
    const SAMPLES: usize = 72;
    let angle = |k: usize| 2.0 * PI * k as f64 / SAMPLES as f64;
    let values: Vec<f64> = (0..=SAMPLES)
        .map(|k| alpha_acc(sys, angle(k)))
        .collect::<Result<_, _>>()?;
    let bracket = (0..SAMPLES)
        .filter(|&k| values[k] > 0.0 && values[k + 1] <= 0.0)
        .max_by(|&a, &b| {
            (values[a] - values[a + 1]).total_cmp(&(values[b] - values[b + 1]))
        })
        .ok_or_else(|| SimulationError::QuasiStatic {
            t,
            reason: "the clearance link has no stable angle (no restoring joint force); give joint.initial_angle".into(),
        })?;
    let (mut lo, mut hi) = (angle(bracket), angle(bracket + 1));
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if alpha_acc(sys, mid)? > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(0.5 * (lo + hi))
}

/// Initial `(y, ẏ)` by the rules of the model: the clearance link (if any) turning with the
/// crank at its stable quasi-static angle (or as given), the modes quasi-static or
/// undeformed.
fn initial_state(sys: &mut ConstantSpeed) -> Result<(Vec<f64>, Vec<f64>), SimulationError> {
    let ny = sys.free_coordinates();
    let model = sys.eom.model();
    let nj = sys.eom.layout().joint;
    let omega = model.drive.speed;
    let mut y = vec![0.0; ny];
    let mut ydot = vec![0.0; ny];
    let mut free = vec![false; ny];
    // Coordinates whose rate is that of the balanced solution (the clearance link's is
    // the crank's, by its own rule).
    let mut balanced_rate = vec![false; ny];
    if model.initial_deflection == InitialDeflection::Explicit {
        // The modal coordinates follow the joint's, body by body.
        let modal = model
            .initial_modes
            .iter()
            .flat_map(|m| m.coordinates.iter().zip(&m.rates));
        for (k, (&q, &rate)) in (nj..ny).zip(modal) {
            y[k] = q;
            ydot[k] = rate;
        }
    }
    match &model.joint {
        JointModel::ClearanceLink(link) => {
            ydot[0] = link.initial_rate.unwrap_or(omega);
            match link.initial_angle {
                Some(a) => y[0] = a,
                None => {
                    y[0] = stable_clearance_angle(sys, 0.0, &y, &ydot)?;
                    free[0] = true;
                }
            }
        }
        JointModel::Contact(contact) if contact.start_in_contact => {
            // Pressed along the ideal joint's force, at its Hertz penetration.
            let ideal = model.ideal_rigid_counterpart();
            let mut reference = ConstantSpeed::new(&ideal);
            reference
                .evaluate(0.0, &[], &[])
                .map_err(|source| SimulationError::Kinematics { t: 0.0, source })?;
            let force = reference.eom.joint_force_on_coupler(&reference.x, &[0.0]);
            let magnitude = force.norm();
            if magnitude.is_nan() || magnitude <= 0.0 {
                return Err(SimulationError::QuasiStatic {
                    t: 0.0,
                    reason: "no joint force presses the journal; use joint.initial = \"centred\""
                        .into(),
                });
            }
            let u = -force / magnitude;
            let delta = (magnitude / contact.stiffness).powf(2.0 / 3.0);
            y[0] = (contact.clearance + delta) * u.x;
            y[1] = (contact.clearance + delta) * u.y;
            free[0] = true;
            free[1] = true;
            balanced_rate[0] = true;
            balanced_rate[1] = true;
            sys.eom.contact = ContactState {
                active: true,
                approach_speed: contact.min_approach_speed,
            };
        }
        _ => {}
    }
    let quasi_static = model.initial_deflection == InitialDeflection::QuasiStatic;
    for k in nj..ny {
        free[k] = quasi_static;
        balanced_rate[k] = quasi_static;
    }
    let scale = sys.state_scale();
    let scale = &scale.as_slice()[..ny];
    y = balance(sys, 0.0, &ydot, &y, scale, &free)?;
    if balanced_rate.iter().any(|b| *b) && omega != 0.0 {
        let h = 1e-4 * 2.0 * PI / omega.abs();
        for _ in 0..2 {
            let plus = balance(sys, h, &ydot, &y, scale, &free)?;
            let minus = balance(sys, -h, &ydot, &y, scale, &free)?;
            for k in (0..ny).filter(|&k| balanced_rate[k]) {
                ydot[k] = (plus[k] - minus[k]) / (2.0 * h);
            }
            y = balance(sys, 0.0, &ydot, &y, scale, &free)?;
        }
    }
    Ok((y, ydot))
}

/// Run a model from t = 0 to its end time. `progress` receives the fraction done.
pub fn simulate(model: &Model, progress: &mut dyn FnMut(f64)) -> Result<Run, SimulationError> {
    simulate_cancellable(model, &mut |fraction| {
        progress(fraction);
        ControlFlow::Continue(())
    })
}

/// [`simulate`], stopped with [`SimulationError::Cancelled`] as soon as `progress`
/// answers [`ControlFlow::Break`]. It is asked at every step of the implicit integrator
/// and every 256 samples of the others (a few milliseconds at most).
pub fn simulate_cancellable(
    model: &Model,
    progress: &mut dyn FnMut(f64) -> ControlFlow<()>,
) -> Result<Run, SimulationError> {
    let clock = Instant::now();
    let method = Method::of(model);
    // Only the Radau IIA runs condense their quasi-static modes.
    let condensed;
    let model = if method == Method::Radau {
        condensed = StructuralPlan::new(model).condensed(model);
        &condensed
    } else {
        model
    };
    let rigid_model = model.ideal_rigid_counterpart();
    let sys = ConstantSpeed::new(model);
    let mut recorder = Recorder::new(model, &rigid_model, &sys);
    let settings = &model.simulation;
    let outputs = output_times(settings.duration, settings.output_step);
    recorder.series.reserve(outputs.len());
    let times = if model.drive.is_free() {
        outputs
    } else {
        let (times, roles) = schedule(&outputs, &section_times(model));
        recorder.roles = roles;
        times
    };

    let (solver_summary, monitor) = match method {
        Method::Algebraic => {
            let mut sys = sys;
            let summary = integrate_algebraic(&mut sys, &mut recorder, &times, progress)?;
            (summary, None)
        }
        Method::Exponential => (
            integrate_oscillators(sys, &mut recorder, &times, progress)?,
            None,
        ),
        Method::Radau if model.drive.is_free() => {
            integrate_dynamic(FreeCrank::new(model), &mut recorder, &times, progress)?
        }
        Method::Radau => integrate_dynamic(sys, &mut recorder, &times, progress)?,
    };
    let _ = progress(1.0);
    check_finite(&recorder.series)?;
    let mut solver_summary = solver_summary;
    solver_summary.method = method.name().to_string();
    let summary = summarize(
        model,
        method,
        &recorder.series,
        recorder.throughput,
        solver_summary,
        monitor,
        recorder.impacts,
        clock.elapsed().as_secs_f64(),
    );
    let mut summary = summary;
    let poincare = after_transient(model, recorder.section);
    check_finite(&poincare)?;
    summary.response = response(&recorder.series, &poincare);
    // The whole run: the summary's statistics and the section's class included.
    summary.wall_time_s = clock.elapsed().as_secs_f64();
    Ok(Run {
        series: recorder.series,
        summary,
        poincare,
    })
}

/// The section without its first `analysis.discard_cycles` crossings.
fn after_transient(model: &Model, section: TimeSeries) -> TimeSeries {
    let skip = (model.simulation.discard_cycles.ceil() as usize).min(section.len());
    section.rows_from(skip)
}

/// The section's state coordinates (crank rate, current, joint coordinates, modal
/// coordinates), each scaled by its range over the run, classified.
fn response(series: &TimeSeries, section: &TimeSeries) -> Option<crate::poincare::Response> {
    if section.is_empty() {
        return None;
    }
    let mut names = vec!["omega2", "current", "alpha2", "ex", "ey"];
    names.extend(series.modal.iter().map(|(n, _)| n.as_str()));
    let coordinates: Vec<(&[f64], f64)> = names
        .iter()
        .filter_map(|name| {
            let values = section.column(name)?;
            let all = series.column(name)?;
            let (lo, hi) = all
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
                    (l.min(*v), h.max(*v))
                });
            (!values.is_empty() && hi > lo).then_some((values, hi - lo))
        })
        .collect();
    let points: Vec<Vec<f64>> = (0..section.len())
        .map(|i| coordinates.iter().map(|(v, range)| v[i] / range).collect())
        .collect();
    Some(crate::poincare::classify(&points))
}

/// Largest mid-span deflection, as a share of the link's length, that the run accepts
/// without a warning: the assumed modes are small-deflection, axially rigid beam theory.
pub const MAX_DEFLECTION_RATIO: f64 = 0.02;

/// A warning for each link whose mid-span deflection exceeds [`MAX_DEFLECTION_RATIO`] of
/// its length.
fn deflection_warnings(model: &Model, s: &TimeSeries) -> Vec<String> {
    model
        .links()
        .iter()
        .zip(model.body_names())
        .filter_map(|(link, name)| Some((link, s.column(&format!("w_{name}_mid"))?, name)))
        .filter_map(|(link, w, name)| {
            let largest = w.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let ratio = largest / link.length;
            (ratio > MAX_DEFLECTION_RATIO).then(|| {
                format!(
                    "the {name}'s mid-span deflection reaches {largest:.3e} m, {:.1} % of its \
                     {} m length: beyond the small-deflection beam model (a few %); raise \
                     {}.flexural_rigidity or read the results as qualitative",
                    100.0 * ratio,
                    link.length,
                    model.mechanism.body_key(model.body_index(name)),
                )
            })
        })
        .collect()
}

/// A warning for each flexible link whose first mode is more than
/// [`RIGID_STIFFNESS_RATIO`] times faster than the crank: its flexibility changes the
/// current by `(ω/ω₁)²`, less than f64 resolves, so the flexible run costs for nothing.
fn stiffness_warnings(model: &Model) -> Vec<String> {
    model
        .links()
        .iter()
        .zip(model.body_names())
        .filter_map(|(link, name)| {
            let ratio = stiffness_ratio(link, model.drive.speed);
            (ratio > RIGID_STIFFNESS_RATIO).then(|| {
                format!(
                    "the {name}'s first mode ({:.3e} Hz) is {:.3e} times faster than the crank: its \
                     flexibility changes the current by about {:.0e} of it, below what 64-bit \
                     floating point resolves; set {}.modes = 0 (rigid) for the same \
                     result at a fraction of the cost",
                    link.natural_frequencies()[0] / (2.0 * PI),
                    ratio,
                    ratio.powi(-2),
                    model.mechanism.body_key(model.body_index(name)),
                )
            })
        })
        .collect()
}

/// The first non-finite value of the outputs, as an error naming its column and time.
fn check_finite(series: &TimeSeries) -> Result<(), SimulationError> {
    for column in series.columns() {
        if let Some(k) = column.values.iter().position(|v| !v.is_finite()) {
            return Err(SimulationError::NonFinite {
                column: column.name.to_string(),
                t: series.t.get(k).copied().unwrap_or(f64::NAN),
            });
        }
    }
    Ok(())
}

/// How a run is integrated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// Rigid links, ideal joint, prescribed crank: no state, the outputs are algebraic in t.
    Algebraic,
    /// Flexible links, ideal joint, prescribed crank: the modes are linear oscillators,
    /// integrated exactly by ETDRK4 (every mode resolved).
    Exponential,
    /// Everything else: Radau IIA, with the modes resolved or quasi-static by the
    /// [`StructuralPlan`].
    Radau,
}

impl Method {
    /// `"algebraic"`, `"exponential"` or `"radau"`.
    pub fn name(self) -> &'static str {
        match self {
            Method::Algebraic => "algebraic",
            Method::Exponential => "exponential",
            Method::Radau => "radau",
        }
    }

    /// The method of a model.
    pub fn of(model: &Model) -> Method {
        if model.drive.is_free() {
            Method::Radau
        } else if model.is_ideal_rigid() {
            Method::Algebraic
        } else if model.joint.coordinates() == 0
            && model.simulation.integrator == IntegratorChoice::Auto
        {
            Method::Exponential
        } else {
            Method::Radau
        }
    }
}

/// Rigid links, ideal joint: τ is algebraic in t. The quadratures use the two-point
/// Hermite rule on each output interval ([`HermiteWork`]).
fn integrate_algebraic(
    sys: &mut ConstantSpeed,
    recorder: &mut Recorder,
    times: &[f64],
    progress: &mut dyn FnMut(f64) -> ControlFlow<()>,
) -> Result<SolverSummary, SimulationError> {
    let mut work = HermiteWork::default();
    let end = *times.last().unwrap_or(&0.0);
    for (k, &t) in times.iter().enumerate() {
        let sample = recorder.measure(sys, t, &[], &[])?;
        work.add(t, &sample);
        recorder.push(&sample, work.total);
        if k % 256 == 0 && end > 0.0 {
            report(progress, t, end)?;
        }
    }
    Ok(SolverSummary::default())
}

/// The quadratures of a run sampled at its output times: the two-point Hermite rule on
/// each output interval, `∫ p dt ≈ h (p₀ + p₁)/2 + h² (ṗ₀ − ṗ₁)/12` (error `h⁵ p⁗/720`:
/// below 1e-12 relative for a crank-frequency signal at the default output step), with
/// `ṗ = τ̇ θ̇2` from the flow derivative of each sample; the trapezoid for the dissipation,
/// and for |p| across a sign change.
///
/// In the momentum form (the exponential integrator's runs, whose modes ring far above the
/// output rate) the input work is `ω (Δp_θ + ∫ g dt)`, `g = τ − dp_θ/dt`
/// ([`ConstantSpeed::crank_momentum`]): the modal accelerations, which carry the ringing
/// into τ, are integrated exactly by the momentum's difference, and the Hermite rule
/// integrates the slow rest `g`, with `ġ` from the backward three-point difference of the
/// samples (the trapezoid on the first interval).
#[derive(Default)]
struct HermiteWork {
    total: Work,
    previous: Option<(f64, [f64; 3], f64)>,
    /// Momentum form: p_θ(0), ∫ g dt, and the last samples `(t, g, ġ)`, newest first.
    momentum_start: f64,
    momentum_integral: f64,
    recent: Vec<(f64, f64, f64)>,
    momentum_form: bool,
}

impl HermiteWork {
    fn momentum_form() -> Self {
        HermiteWork {
            momentum_form: true,
            ..HermiteWork::default()
        }
    }

    fn add(&mut self, t: f64, sample: &Sample) {
        let (p, p_rate) = sample.powers();
        if let Some((t0, p0, r0)) = self.previous {
            let h = t - t0;
            let same_sign = p0[0].signum() == p[0].signum();
            let slopes = [
                r0 - p_rate,
                0.0,
                if same_sign {
                    p0[0].signum() * (r0 - p_rate)
                } else {
                    0.0
                },
            ];
            for q in 0..3 {
                self.total[q] += 0.5 * h * (p0[q] + p[q]) + h * h / 12.0 * slopes[q];
            }
            // |P| ≥ 0: a Hermite correction that would make an interval's throughput
            // negative (or halve it) means the power is not resolved by the samples (a
            // mode ringing far faster than the output step); the trapezoid is kept.
            let trapezoid = 0.5 * h * (p0[2] + p[2]);
            if (h * h / 12.0 * slopes[2]).abs() > 0.5 * trapezoid {
                self.total[2] -= h * h / 12.0 * slopes[2];
            }
        }
        if self.momentum_form {
            self.add_momentum_form(t, sample);
        }
        self.previous = Some((t, p, p_rate));
    }

    fn add_momentum_form(&mut self, t: f64, sample: &Sample) {
        let g = sample.torque - sample.momentum_rate;
        let slope = match self.recent.as_slice() {
            [] => {
                self.momentum_start = sample.crank_momentum;
                0.0
            }
            [(t1, g1, _)] => (g - g1) / (t - t1),
            [(t1, g1, _), (t2, g2, _), ..] => {
                // Second-order backward difference on a possibly uneven grid.
                let (h1, h2) = (t - t1, t1 - t2);
                g * (2.0 * h1 + h2) / (h1 * (h1 + h2)) - g1 * (h1 + h2) / (h1 * h2)
                    + g2 * h1 / (h2 * (h1 + h2))
            }
        };
        if let Some(&(t1, g1, s1)) = self.recent.first() {
            let h = t - t1;
            let correction = if self.recent.len() >= 2 {
                h * h / 12.0 * (s1 - slope)
            } else {
                0.0
            };
            self.momentum_integral += 0.5 * h * (g1 + g) + correction;
        }
        self.recent.insert(0, (t, g, slope));
        self.recent.truncate(2);
        let omega = sample.kinematics.rates[0];
        self.total[0] =
            omega * (sample.crank_momentum - self.momentum_start + self.momentum_integral);
    }
}

/// Step of the exponential integrator at a crank speed `omega` and tolerance `rtol`: the
/// method is exact for the modes' oscillation and of order four in the crank-driven loads,
/// so `h = c (rtol / 1e-8)^{1/4} / |ω|` with `c` = [`EXPONENTIAL_STEP`] (0.24 ms at one
/// revolution per second and the default rtol); no bound for a crank at rest.
pub fn exponential_step(rtol: f64, omega: f64) -> f64 {
    if omega == 0.0 {
        f64::INFINITY
    } else {
        EXPONENTIAL_STEP * (rtol / 1e-8).powf(0.25) / omega.abs()
    }
}

/// See [`exponential_step`]: crank radians per step at rtol = 1e-8.
pub const EXPONENTIAL_STEP: f64 = 1.5e-3;

/// Flexible links, ideal joint, prescribed crank: every free coordinate is a modal one and
/// the modes are linear oscillators with slowly varying frequencies, integrated by the
/// exponential method ETDRK4 ([`Etdrk4`]), which propagates their free vibration exactly:
/// every mode is resolved, at fixed steps set by the crank ([`exponential_step`]), landing
/// on every output time. Quadratures as [`integrate_algebraic`].
fn integrate_oscillators(
    sys: ConstantSpeed,
    recorder: &mut Recorder,
    times: &[f64],
    progress: &mut dyn FnMut(f64) -> ControlFlow<()>,
) -> Result<SolverSummary, SimulationError> {
    let mut sys = sys;
    let (y, ydot) = initial_state(&mut sys)?;
    let model = sys.eom.model();
    let h_max = exponential_step(model.simulation.rtol, model.drive.speed)
        .min(model.simulation.max_step.unwrap_or(f64::INFINITY));
    let x0 = DVector::from_iterator(2 * y.len(), y.into_iter().chain(ydot));
    let ny = sys.free_coordinates();
    // The steps are fixed: a run that would exceed simulation.max_steps fails before it
    // starts, at the time the limit would be reached.
    let substeps = |span: f64| (span / h_max).ceil().max(1.0) as usize;
    let mut planned = 0;
    let mut previous = 0.0;
    for &ts in times {
        if ts > previous {
            planned += substeps(ts - previous);
            if planned > model.simulation.max_steps {
                return Err(SimulationError::StepLimit {
                    t: ts,
                    max_steps: model.simulation.max_steps,
                    reason: format!(
                        "the exponential integrator's fixed step h = {h_max:.3e} s (set by \
                         drive.speed and simulation.rtol, or simulation.max_step) needs about \
                         {:.0} steps over the run: raise simulation.max_steps, loosen \
                         simulation.rtol or shorten the run (checked before integrating)",
                        model.simulation.duration / h_max
                    ),
                    impacts: 0,
                });
            }
            previous = ts;
        }
    }
    let mut revolutions = RevolutionCounter::new(model.drive.speed);
    let mut solver = Etdrk4::new(sys, 0.0, x0)?;
    let mut work = HermiteWork::momentum_form();
    let end = *times.last().unwrap_or(&0.0);
    let mut t = 0.0;
    for (k, &ts) in times.iter().enumerate() {
        let span = ts - t;
        if span > 0.0 {
            let substeps = substeps(span);
            for _ in 0..substeps {
                revolutions.step(solver.step(span / substeps as f64)?);
            }
            t = ts;
        }
        let state = solver.state().clone();
        let (y, ydot) = state.as_slice().split_at(ny);
        let sample = recorder.measure(solver.system_mut(), ts, y, ydot)?;
        work.add(ts, &sample);
        recorder.push(&sample, work.total);
        if k % 256 == 0 && end > 0.0 {
            report(progress, ts, end)?;
        }
    }
    let mut summary = SolverSummary::from(solver.stats());
    summary.steps_per_revolution = revolutions.counts;
    Ok(summary)
}

/// Accepted steps per crank revolution, by the time a step ends.
struct RevolutionCounter {
    period: f64,
    counts: Vec<usize>,
}

impl RevolutionCounter {
    fn new(crank_speed: f64) -> Self {
        RevolutionCounter {
            period: 2.0 * PI / crank_speed.abs(),
            counts: Vec::new(),
        }
    }

    /// Count a step that ends at `t` (no count for a crank at rest).
    fn step(&mut self, t: f64) {
        if self.period.is_finite() {
            // A step ending exactly on a revolution belongs to the revolution it closes.
            let k = ((t / self.period).ceil() as usize).max(1) - 1;
            if self.counts.len() <= k {
                self.counts.resize(k + 1, 0);
            }
            self.counts[k] += 1;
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

/// Largest step for which the dense output keeps the tolerance: the collocation
/// polynomial is exact at the step points but only of stage order 3 inside a step, where
/// its error on the slow, crank-driven motion grows like `(h ω)⁴`. Stiff links turn a
/// relative error in `q` into the same relative error in the elastic forces that carry
/// the joint loads, so the bound is `h ≤ 0.5 rtol^{1/4} / |ω|` (2.5 ms at one
/// revolution per second and rtol = 1e-6). No bound when the crank is still.
pub fn dense_output_step_bound(rtol: f64, crank_speed: f64) -> f64 {
    if crank_speed == 0.0 {
        f64::INFINITY
    } else {
        0.5 * rtol.powf(0.25) / crank_speed.abs()
    }
}

/// Powers (input, dissipated, |input|) of the solver's last few right-hand-side
/// evaluations, by time. The energy quadrature of a step needs them at its three stages:
/// the solver evaluated there in its last Newton iteration (at the iterate before the
/// final correction, which the Newton test keeps far below the step's error tolerance)
/// and, for the last stage, at the new state itself. Reusing them saves three evaluations
/// per step, a third of all.
#[derive(Clone, Copy, Debug)]
struct PowerHistory {
    entries: [(f64, [f64; 3]); 8],
    next: usize,
}

impl Default for PowerHistory {
    fn default() -> Self {
        PowerHistory {
            entries: [(f64::NAN, [0.0; 3]); 8],
            next: 0,
        }
    }
}

impl PowerHistory {
    fn record(&mut self, t: f64, powers: [f64; 3]) {
        self.entries[self.next] = (t, powers);
        self.next = (self.next + 1) % self.entries.len();
    }

    /// The most recent entry at exactly `t`.
    fn find(&self, t: f64) -> Option<[f64; 3]> {
        let n = self.entries.len();
        (1..=n)
            .map(|k| self.entries[(self.next + n - k) % n])
            .find(|(te, _)| *te == t)
            .map(|(_, p)| p)
    }
}

/// What the run loop needs from a system it integrates: the prescribed crank
/// ([`ConstantSpeed`]) and the free crank ([`FreeCrank`]).
trait RunSystem: OdeSystem {
    /// The model.
    fn run_model(&self) -> &Model;
    /// The initial state `X(0)`.
    fn initial(&mut self) -> Result<DVector<f64>, SimulationError>;
    /// Natural scale of each state component.
    fn scale(&self) -> DVector<f64>;
    /// The equations of motion (their buffers hold the last evaluation).
    fn eom(&self) -> &EquationsOfMotion<'_>;
    /// Offsets from a generalised coordinate's index in `x` to its position and its rate in
    /// the state `X`.
    fn coordinate_offsets(&self) -> (isize, isize);
    /// Quadrature integrands at a state: input power, dissipated power, |input power| (W).
    fn powers_at(&mut self, t: f64, state: &DVector<f64>) -> Result<[f64; 3], KinematicsError>;
    /// The quadrature integrands of the solver's most recent right-hand-side evaluation at
    /// time `t`, if one of the last few was there ([`PowerHistory`]).
    fn recorded_powers(&self, t: f64) -> Option<[f64; 3]>;
    /// Every output at a state.
    fn sample(
        &mut self,
        recorder: &mut Recorder,
        t: f64,
        state: &DVector<f64>,
    ) -> Result<Sample, SimulationError>;
    /// Indices in the state of εx (εy follows) and of its rate ε̇x (ε̇y follows).
    fn eccentricity_indices(&self) -> (usize, usize);
    /// Eccentricity ε and its rate in a state (contact joint).
    fn eccentricity(
        &self,
        state: &DVector<f64>,
    ) -> (nalgebra::Vector2<f64>, nalgebra::Vector2<f64>) {
        let (p, r) = self.eccentricity_indices();
        (
            nalgebra::Vector2::new(state[p], state[p + 1]),
            nalgebra::Vector2::new(state[r], state[r + 1]),
        )
    }
    /// The contact state of the joint.
    fn contact_mut(&mut self) -> &mut ContactState;
    /// Whether the journal is in contact.
    fn in_contact(&self) -> bool;
}

impl RunSystem for ConstantSpeed<'_> {
    fn run_model(&self) -> &Model {
        self.eom.model()
    }
    fn initial(&mut self) -> Result<DVector<f64>, SimulationError> {
        let (y, ydot) = initial_state(self)?;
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
    fn eom(&self) -> &EquationsOfMotion<'_> {
        &self.eom
    }
    fn powers_at(&mut self, t: f64, state: &DVector<f64>) -> Result<[f64; 3], KinematicsError> {
        let (y, ydot) = state.as_slice().split_at(self.free_coordinates());
        self.powers(t, y, ydot)
    }
    fn recorded_powers(&self, t: f64) -> Option<[f64; 3]> {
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
    fn eccentricity_indices(&self) -> (usize, usize) {
        (0, self.free_coordinates())
    }
    fn contact_mut(&mut self) -> &mut ContactState {
        &mut self.eom.contact
    }
    fn in_contact(&self) -> bool {
        self.eom.contact.active
    }
}

/// The mechanism with a free crank driven by the DC motor, as a first-order system in
/// `X = (x, ẋ, i, I)` — generalised coordinates and velocities, armature current and (closed
/// loop) the controller integral. The motor's reflected inertia `n² J` joins `M_θθ`, its
/// torque `n Km i − n TL − n² B θ̇2` the θ2 row of `Q`, and
/// `L di/dt = V − R i − n Kg θ̇2` with `V` from the controller or the voltage profile.
pub struct FreeCrank<'m> {
    eom: EquationsOfMotion<'m>,
    accel: Vec<f64>,
    torque: f64,
    voltage: f64,
    current_rate: f64,
    integral_rate: f64,
    closed_loop: bool,
    history: PowerHistory,
}

impl<'m> FreeCrank<'m> {
    /// The system for a model (closed-loop or voltage drive).
    pub fn new(model: &'m Model) -> Self {
        let eom = EquationsOfMotion::new(model);
        let n = eom.layout().len;
        FreeCrank {
            eom,
            accel: vec![0.0; n],
            torque: 0.0,
            voltage: 0.0,
            current_rate: 0.0,
            integral_rate: 0.0,
            closed_loop: model.drive.mode == DriveMode::ClosedLoop,
            history: PowerHistory::default(),
        }
    }

    fn generalised(&self) -> usize {
        self.accel.len()
    }

    /// Input power, losses and |input power| of the last evaluation, at `state`.
    fn powers_of_last(&self, state: &DVector<f64>) -> [f64; 3] {
        let n = self.generalised();
        let (omega, current) = (state[n], state[2 * n]);
        let m = &self.eom.model().motor;
        let g = m.gear_ratio;
        let input = self.voltage * current;
        let losses = m.resistance * current * current
            + g * g * m.damping * omega * omega
            + g * m.load_torque * omega
            + g * (m.emf_constant - m.torque_constant) * current * omega
            + self.eom.dissipation(&state.as_slice()[n..2 * n]);
        [input, losses, input.abs()]
    }

    /// Evaluate `ẍ`, the drive torque, the voltage and the current and integral rates.
    pub fn evaluate(&mut self, t: f64, state: &[f64]) -> Result<(), KinematicsError> {
        let n = self.generalised();
        let (x, rest) = state.split_at(n);
        let (v, electrical) = rest.split_at(n);
        let current = electrical[0];
        self.eom.assemble(x, v)?;
        let model = self.eom.model();
        let m = &model.motor;
        let g = m.gear_ratio;
        let omega = v[0];
        let motor_torque =
            g * m.torque_constant * current - g * m.load_torque - g * g * m.damping * omega;
        self.eom.mass[(0, 0)] += g * g * m.inertia;
        self.eom.force[0] += motor_torque;
        self.eom
            .solve_partitioned(0, self.eom.force.as_slice(), &mut self.accel);
        self.torque = motor_torque - g * g * m.inertia * self.accel[0];
        let drive = &model.drive;
        if self.closed_loop {
            let (voltage, rate) = drive.controller.output(drive.speed - omega, electrical[1]);
            self.voltage = voltage;
            self.integral_rate = rate;
        } else {
            self.voltage = drive.voltage.at(t);
        }
        self.current_rate =
            (self.voltage - m.resistance * current - g * m.emf_constant * omega) / m.inductance;
        Ok(())
    }

    /// Energy stored in the motor, `½ L i² + ½ n² J θ̇2²` (J).
    fn drive_energy(&self, state: &[f64]) -> f64 {
        let n = self.generalised();
        let m = &self.eom.model().motor;
        let g = m.gear_ratio;
        0.5 * m.inductance * state[2 * n].powi(2) + 0.5 * g * g * m.inertia * state[n].powi(2)
    }
}

impl OdeSystem for FreeCrank<'_> {
    fn dimension(&self) -> usize {
        2 * self.generalised() + 1 + usize::from(self.closed_loop)
    }

    /// `X = (x, ẋ, i[, I])`.
    fn second_order(&self) -> usize {
        self.generalised()
    }

    fn rhs(&mut self, t: f64, x: &DVector<f64>, dxdt: &mut DVector<f64>) -> Result<(), String> {
        self.evaluate(t, x.as_slice()).map_err(|e| e.to_string())?;
        self.history.record(t, self.powers_of_last(x));
        let n = self.generalised();
        let out = dxdt.as_mut_slice();
        out[..n].copy_from_slice(&x.as_slice()[n..2 * n]);
        out[n..2 * n].copy_from_slice(&self.accel);
        out[2 * n] = self.current_rate;
        if self.closed_loop {
            out[2 * n + 1] = self.integral_rate;
        }
        Ok(())
    }
}

impl RunSystem for FreeCrank<'_> {
    fn run_model(&self) -> &Model {
        self.eom.model()
    }

    /// At rest: the prescribed-crank start at zero speed, i = 0, I = 0. Steady: the
    /// prescribed-crank start at the reference speed, with its current and voltage at t = 0.
    fn initial(&mut self) -> Result<DVector<f64>, SimulationError> {
        let model = self.eom.model();
        let n = self.generalised();
        let steady = model.drive.start == DriveStart::Steady;
        let mut reference = model.clone();
        if !steady {
            reference.drive.speed = 0.0;
        }
        let mut prescribed = ConstantSpeed::new(&reference);
        let (y, ydot) = initial_state(&mut prescribed)?;
        self.eom.contact = prescribed.eom.contact;
        let omega = reference.drive.speed;
        let mut state = DVector::zeros(self.dimension());
        state[0] = model.drive.initial_angle;
        state.as_mut_slice()[1..n].copy_from_slice(&y);
        state[n] = omega;
        state.as_mut_slice()[n + 1..2 * n].copy_from_slice(&ydot);
        if steady {
            let kin_err = |source| SimulationError::Kinematics { t: 0.0, source };
            prescribed.evaluate(0.0, &y, &ydot).map_err(kin_err)?;
            let torque = prescribed.torque;
            let rule = prescribed.derivative_rule();
            let (rate, _) = prescribed
                .torque_rate_from_evaluated(0.0, &y, &ydot, &rule)
                .map_err(kin_err)?;
            let m = &model.motor;
            let current = m.current_for_torque(torque, omega, 0.0);
            state[2 * n] = current;
            if self.closed_loop {
                state[2 * n + 1] = m.voltage(current, m.current_rate_for_torque_rate(rate), omega);
            }
        }
        Ok(state)
    }

    fn scale(&self) -> DVector<f64> {
        let n = self.generalised();
        let prescribed = ConstantSpeed::new(self.eom.model());
        let inner = prescribed.state_scale();
        let ny = n - 1;
        let mut scale = DVector::from_element(self.dimension(), 1.0);
        scale.as_mut_slice()[1..n].copy_from_slice(&inner.as_slice()[..ny]);
        scale[n] = self.eom.model().drive.speed.abs().max(1.0);
        scale.as_mut_slice()[n + 1..2 * n].copy_from_slice(&inner.as_slice()[ny..]);
        scale
    }

    fn coordinate_offsets(&self) -> (isize, isize) {
        (0, self.generalised() as isize)
    }
    fn eom(&self) -> &EquationsOfMotion<'_> {
        &self.eom
    }

    /// Electrical input `V i`; losses `R i² + n² B θ̇2² + n TL θ̇2 + n (Kg − Km) i θ̇2` and the
    /// mechanism's dissipation.
    fn powers_at(&mut self, t: f64, state: &DVector<f64>) -> Result<[f64; 3], KinematicsError> {
        self.evaluate(t, state.as_slice())?;
        Ok(self.powers_of_last(state))
    }
    fn recorded_powers(&self, t: f64) -> Option<[f64; 3]> {
        self.history.find(t)
    }

    fn sample(
        &mut self,
        recorder: &mut Recorder,
        t: f64,
        state: &DVector<f64>,
    ) -> Result<Sample, SimulationError> {
        recorder.measure_free(self, t, state)
    }

    fn eccentricity_indices(&self) -> (usize, usize) {
        (1, self.generalised() + 1)
    }

    fn contact_mut(&mut self) -> &mut ContactState {
        &mut self.eom.contact
    }

    fn in_contact(&self) -> bool {
        self.eom.contact.active
    }
}

/// Toggle the contact state at an event, with the eccentricity and its rate there: an
/// onset records the approach speed `δ̇⁻ = u·ε̇` (at least the model's floor).
fn switch_contact<S: RunSystem>(sys: &mut S, state: &DVector<f64>) -> bool {
    let (eps, rate) = sys.eccentricity(state);
    let floor = match &sys.run_model().joint {
        JointModel::Contact(c) => c.min_approach_speed,
        _ => return false,
    };
    let contact = sys.contact_mut();
    contact.active = !contact.active;
    if contact.active {
        contact.approach_speed = eps.normalize().dot(&rate).max(floor);
    }
    contact.active
}

/// Integrate a system with Radau IIA, sampling the outputs and the quadratures, and
/// locating the contact events. The modes are resolved or quasi-static by the model's
/// [`StructuralPlan`]: resolved ones bound the step, quasi-static ones leave the error test.
fn integrate_dynamic<S: RunSystem>(
    mut sys: S,
    recorder: &mut Recorder,
    times: &[f64],
    progress: &mut dyn FnMut(f64) -> ControlFlow<()>,
) -> Result<(SolverSummary, Option<ModeMonitor>), SimulationError> {
    let x0 = sys.initial()?;
    let model = sys.run_model();
    let settings = &model.simulation;
    let plan = StructuralPlan::new(model);
    let (position_offset, rate_offset) = sys.coordinate_offsets();
    let dimension = sys.dimension();
    let mode_bound = plan.step_bound(settings.duration);
    let options = RadauOptions {
        rtol: settings.rtol,
        atol: settings.atol,
        scale: Some(sys.scale()),
        max_step: dense_output_step_bound(settings.rtol, model.drive.speed)
            .min(mode_bound)
            .min(settings.max_step.unwrap_or(f64::INFINITY)),
        max_steps: settings.max_steps,
        error_weights: Some(plan.error_weights(dimension, position_offset, rate_offset)),
        jacobian_reuse: JACOBIAN_REUSE,
        ..RadauOptions::default()
    };
    let step_limit_reason = step_limit_reason(model, &plan, mode_bound, options.max_step);
    let end = *times.last().unwrap_or(&0.0);
    let mut monitor = ModeMonitor::new(&plan);
    let mut revolutions = RevolutionCounter::new(model.drive.speed);
    let model_gear_km = model.motor.gear_ratio * model.motor.torque_constant;
    let free = model.drive.is_free();
    let starts_on_section =
        free && section_level(model.simulation.poincare_angle, x0[0]).fract() == 0.0;
    let mut solver = Radau5::new(sys, 0.0, x0.clone(), options)?;
    let mut work: Work = [0.0; 3];
    let sample = solver.system_mut().sample(recorder, 0.0, &x0)?;
    recorder.push(&sample, work);
    if starts_on_section {
        recorder.push_section(&sample, work);
    }
    let b = radau_b();
    let mut next = 1;
    let mut dense = x0.clone();
    let mut start = x0.clone();
    let mut start_rate = solver.derivative().clone();
    while next < times.len() {
        let t_new = solver.step(end).map_err(|e| match e {
            SolverError::TooManySteps { t, max_steps } => SimulationError::StepLimit {
                t,
                max_steps,
                reason: step_limit_reason.clone(),
                impacts: recorder.impacts,
            },
            e => SimulationError::Solver(e),
        })?;
        let t_old = solver.t_previous();
        let h = t_new - t_old;
        revolutions.step(t_new);
        let current_scale = 1.0 / model_gear_km;
        let mass = &solver.system().eom().mass;
        monitor.step(
            h,
            |k| start[(k as isize + position_offset) as usize],
            |k| start_rate[(k as isize + rate_offset) as usize],
            |k| mass[(0, k)] * current_scale,
        );
        // Stage powers of this step. The solver evaluated the right-hand side at every
        // stage in its last Newton iteration and at the new state: their powers are
        // reused where recorded, and evaluated (from a copy of the stage) where not.
        let mut g = [[0.0; 3]; 3];
        for i in 0..3 {
            let ts = solver.stages()[i].0;
            g[i] = match solver.system().recorded_powers(ts) {
                Some(p) => p,
                None => {
                    let ys = solver.stages()[i].1.clone();
                    solver
                        .system_mut()
                        .powers_at(ts, &ys)
                        .map_err(|source| SimulationError::Kinematics { t: ts, source })?
                }
            };
        }
        // A contact onset or separation inside the step ends it there.
        let event = locate_event(&solver, t_old, t_new);
        let t_cut = event.unwrap_or(t_new);
        while next < times.len() && times[next] <= t_cut {
            let ts = times[next];
            let w = collocation_weights((ts - t_old) / h);
            let mut sample_work = work;
            for q in 0..3 {
                sample_work[q] += h * (0..3).map(|i| w[i] * g[i][q]).sum::<f64>();
            }
            solver.interpolate(ts, &mut dense);
            let sample = solver.system_mut().sample(recorder, ts, &dense)?;
            recorder.push(&sample, sample_work);
            next += 1;
        }
        if free {
            section_crossings(
                &mut solver,
                recorder,
                t_old,
                t_cut,
                start[0],
                work,
                &mut dense,
            )?;
        }
        let w = if event.is_some() {
            collocation_weights((t_cut - t_old) / h)
        } else {
            b
        };
        for q in 0..3 {
            work[q] += h * (0..3).map(|i| w[i] * g[i][q]).sum::<f64>();
        }
        if let Some(t_event) = event {
            solver.interpolate(t_event, &mut dense);
            if switch_contact(solver.system_mut(), &dense) {
                recorder.impacts += 1;
            }
            solver.restart(t_event, dense.clone(), None)?;
        }
        start.copy_from(solver.state());
        start_rate.copy_from(solver.derivative());
        report(progress, t_cut, end)?;
    }
    let mut summary = SolverSummary::from(solver.stats());
    summary.steps_per_revolution = revolutions.counts;
    Ok((summary, Some(monitor)))
}

/// `(θ2 − θ_P)/2π` for the section angle `section_angle`: whole at the section, its floor
/// counts the crossings.
fn section_level(section_angle: f64, theta: f64) -> f64 {
    let level = (theta - section_angle) / (2.0 * PI);
    if (level - level.round()).abs() < 1e-12 {
        level.round()
    } else {
        level
    }
}

/// A free crank's crossings of the section angle in `(t_old, t_new]`: each level the
/// crank angle passes (either way) is bisected on the step's collocation polynomial to
/// round-off, and the outputs there go to the section (the work at the step start: the
/// section's energy columns are approximate, its state exact).
fn section_crossings<S: RunSystem>(
    solver: &mut Radau5<S>,
    recorder: &mut Recorder,
    t_old: f64,
    t_new: f64,
    theta_old: f64,
    work: Work,
    dense: &mut DVector<f64>,
) -> Result<(), SimulationError> {
    let section_angle = solver.system().run_model().simulation.poincare_angle;
    let theta_new = solver.interpolate_component(t_new, 0);
    let (a, b) = (
        section_level(section_angle, theta_old),
        section_level(section_angle, theta_new),
    );
    let (lo, hi) = (a.min(b), a.max(b));
    // A crank that passes more levels in one step than a run may hold is not resolved
    // by the step: nothing is recorded (the section stays bounded).
    if hi - lo > crate::model::MAX_REVOLUTIONS
        || recorder.section.len() as f64 >= crate::model::MAX_REVOLUTIONS
    {
        return Ok(());
    }
    // Levels in (lo, hi], whole numbers: a crossing at the step's start was recorded by
    // the previous step.
    let mut level = lo.floor() + 1.0;
    while level <= hi {
        let target = section_angle + 2.0 * PI * level;
        let rising = theta_new >= theta_old;
        let (mut l, mut r) = (t_old, t_new);
        for _ in 0..100 {
            let m = 0.5 * (l + r);
            if m <= l || m >= r {
                break;
            }
            if (solver.interpolate_component(m, 0) >= target) == rising {
                r = m;
            } else {
                l = m;
            }
        }
        solver.interpolate(r, dense);
        let sample = solver.system_mut().sample(recorder, r, dense)?;
        recorder.push_section(&sample, work);
        level += 1.0;
    }
    Ok(())
}

/// The runs' Jacobian reuse threshold: a finite-difference Jacobian costs one right-hand
/// side per state component (up to 25), a step about four, so it is kept while Newton's
/// method contracts by 0.01 or better (RADAU5's THET, 0.001 by default, raised as Hairer
/// and Wanner advise for expensive Jacobians). Measured on 20 revolutions of the contact
/// model with quasi-static modes (docs/model.md): 2.36 s at 0.001, 1.99 s at 0.01, 1.74 s
/// at 0.03 with 15 % more steps, 1.86 s at 0.1.
const JACOBIAN_REUSE: f64 = 0.02;

/// What bounds the step of a run, for the message of a run that runs out of steps.
fn step_limit_reason(
    model: &Model,
    plan: &StructuralPlan,
    mode_bound: f64,
    max_step: f64,
) -> String {
    let duration = model.simulation.duration;
    match plan.limiting_mode(duration) {
        Some(m) if mode_bound <= max_step => format!(
            "the step is bounded to {mode_bound:.3e} s to resolve {} over the {duration} s run \
             ({:.0} steps at least): lower simulation.mode_cutoff below {:.0} Hz to treat it \
             quasi-statically, shorten the run, or raise simulation.max_steps",
            m.label(),
            duration / mode_bound,
            m.omega / (2.0 * PI)
        ),
        _ if matches!(model.joint, JointModel::Contact(_)) => "the contact events (each impact \
             restarts the integrator with small steps) and the error control: raise \
             simulation.max_steps or loosen simulation.rtol"
            .to_string(),
        _ => "the error control: loosen simulation.rtol, or raise simulation.max_steps".to_string(),
    }
}

/// The first contact onset (free flight) or separation (in contact) in `(t_old, t_new]`:
/// the penetration `δ = |ε| − c` is scanned at 32 points of the step's collocation
/// polynomial and the first change of side is bisected to round-off. The returned time is
/// on the new side. `None` for other joints or when nothing happens.
fn locate_event<S: RunSystem>(solver: &Radau5<S>, t_old: f64, t_new: f64) -> Option<f64> {
    let sys = solver.system();
    let clearance = match &sys.run_model().joint {
        JointModel::Contact(c) => c.clearance,
        _ => return None,
    };
    let active = sys.in_contact();
    let (ex, _) = sys.eccentricity_indices();
    let crossed = |t: f64| {
        let eps = nalgebra::Vector2::new(
            solver.interpolate_component(t, ex),
            solver.interpolate_component(t, ex + 1),
        );
        let delta = eps.norm() - clearance;
        if active {
            delta <= 0.0
        } else {
            delta > 0.0
        }
    };
    // Skip the scan where no crossing can be: the step's polynomial stays within `reach`
    // of the end state, and |ε| ± reach keeps to one side of the wall (exact: the scan
    // would find nothing there either).
    let reach = solver
        .component_reach(ex)
        .hypot(solver.component_reach(ex + 1));
    let end = solver.state();
    let radius = end[ex].hypot(end[ex + 1]);
    if (active && radius - reach > clearance) || (!active && radius + reach < clearance) {
        return None;
    }
    const SCAN: usize = 32;
    let mut lo = t_old;
    for k in 1..=SCAN {
        let t = t_old + (t_new - t_old) * k as f64 / SCAN as f64;
        if crossed(t) {
            let mut hi = t;
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if mid <= lo || mid >= hi {
                    break;
                }
                if crossed(mid) {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            return Some(hi);
        }
        lo = t;
    }
    None
}

/// How well the clearance link follows the joint force. The link can only pull: the
/// force on the coupler is `−F e(α2)` with `F > 0` while pin and bearing press together.
/// The lag `α2 − arg(−F_joint)` (wrapped to (−π, π]) beyond ±π/2 means the link is
/// compressed — a real joint would separate there.
fn clearance_link_summary(s: &TimeSeries) -> Option<ClearanceLinkSummary> {
    if s.alpha2.is_empty() {
        return None;
    }
    let lags: Vec<f64> = (0..s.len())
        .map(|k| {
            let force_dir = (-s.joint_force_y[k]).atan2(-s.joint_force_x[k]);
            let d = s.alpha2[k] - force_dir;
            d.sin().atan2(d.cos())
        })
        .collect();
    let max_lag = lags.iter().fold(0.0f64, |m, l| m.max(l.abs()));
    let compressed = lags.iter().filter(|l| l.abs() > 0.5 * PI).count();
    Some(ClearanceLinkSummary {
        max_lag_rad: max_lag,
        compressed_fraction: compressed as f64 / lags.len().max(1) as f64,
    })
}

/// Speed ripple, voltage saturation and settling of a free crank.
fn drive_summary(model: &Model, s: &TimeSeries) -> Option<FreeDriveSummary> {
    let drive = &model.drive;
    if !drive.is_free() || s.is_empty() {
        return None;
    }
    let end = *s.t.last().unwrap_or(&0.0);
    let period = if drive.speed != 0.0 {
        2.0 * PI / drive.speed.abs()
    } else {
        end
    };
    let last: Vec<f64> =
        s.t.iter()
            .zip(&s.omega2)
            .filter(|(t, _)| **t >= end - period)
            .map(|(_, w)| *w)
            .collect();
    let lo = last.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = last.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let mean = last.iter().sum::<f64>() / last.len().max(1) as f64;
    let dt = model.simulation.output_step;
    let limit = drive.controller.voltage_limit;
    let at_limit = if drive.mode == crate::scenario::DriveMode::ClosedLoop {
        s.voltage
            .iter()
            .filter(|v| v.abs() >= limit * (1.0 - 1e-12))
            .count() as f64
            * dt
    } else {
        0.0
    };
    // Settling: the time from which the speed stays within ±2 % of the reference to the
    // end, and for at least the last revolution (none otherwise: a speed that enters
    // the band in the last moments of a run has not shown that it stays there).
    let band = 0.02 * drive.speed.abs();
    let outside = |w: f64| (w - drive.speed).abs() > band;
    let settling = (drive.mode == crate::scenario::DriveMode::ClosedLoop && drive.speed != 0.0)
        .then(|| match s.omega2.iter().rposition(|w| outside(*w)) {
            None => Some(0.0),
            Some(k) if k + 1 < s.len() && s.t[k + 1] <= end - period => Some(s.t[k + 1]),
            Some(_) => None,
        })
        .flatten();
    Some(FreeDriveSummary {
        speed_ripple: (hi - lo) / mean.abs().max(f64::MIN_POSITIVE),
        mean_speed_last_cycle: mean,
        time_at_voltage_limit_s: at_limit,
        settling_time_s: settling,
    })
}

/// Impacts and peaks of the contact joint.
fn contact_summary(model: &Model, s: &TimeSeries, impacts: usize) -> Option<ContactSummary> {
    let JointModel::Contact(contact) = &model.joint else {
        return None;
    };
    let max = |v: &[f64]| v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let radius: Vec<f64> = s.ex.iter().zip(&s.ey).map(|(x, y)| x.hypot(*y)).collect();
    let revolutions = model.simulation.duration * model.drive.speed.abs() / (2.0 * PI);
    let abs_current: Vec<f64> = s.current.iter().map(|i| i.abs()).collect();
    Some(ContactSummary {
        impacts,
        max_penetration: max(&s.penetration).max(0.0),
        max_contact_force: max(&s.contact_force).max(0.0),
        max_eccentricity_ratio: max(&radius) / contact.clearance,
        contact_fraction: s.in_contact.iter().sum::<f64>() / s.len().max(1) as f64,
        impacts_per_revolution: if revolutions > 0.0 {
            impacts as f64 / revolutions
        } else {
            0.0
        },
        current_abs_quantiles: quantiles(&abs_current),
        contact_force_quantiles: quantiles(&s.contact_force),
    })
}

#[allow(clippy::too_many_arguments)]
fn summarize(
    model: &Model,
    method: Method,
    s: &TimeSeries,
    throughput: f64,
    solver: SolverSummary,
    monitor: Option<ModeMonitor>,
    impacts: usize,
    wall: f64,
) -> Summary {
    let ripple = s.current_deviation();
    let largest_ripple = ripple.iter().fold(0.0, |m: f64, r| m.max(r.abs()));
    let plan = StructuralPlan::new(model);
    let (numerical_damping, mut warnings) = match monitor {
        Some(m) => m.finish(largest_ripple),
        None if method == Method::Exponential => (plan.exact(), Vec::new()),
        None => Default::default(),
    };
    warnings.extend(deflection_warnings(model, s));
    warnings.extend(stiffness_warnings(model));
    if model.drive.mode == DriveMode::ClosedLoop {
        warnings.extend(model.drive.controller.stability_warning(&model.motor));
    }
    let max_abs_residual = s
        .energy_residual
        .iter()
        .fold(0.0, |m: f64, r| m.max(r.abs()));
    let stored = s
        .kinetic_energy
        .iter()
        .zip(&s.elastic_energy)
        .fold(0.0, |m: f64, (k, e)| m.max(k + e));
    let scale = throughput.max(stored).max(f64::MIN_POSITIVE);
    Summary {
        samples: s.len(),
        duration: model.simulation.duration,
        torque: SignalStats::new(&s.t, &s.torque),
        current: SignalStats::new(&s.t, &s.current),
        voltage: SignalStats::new(&s.t, &s.voltage),
        current_ripple: SignalStats::new(&s.t, &ripple),
        ripple_dominant_frequency_hz: model
            .structural_band_start_hz()
            .and_then(|band| dominant_frequency(model.simulation.output_step, &ripple, band)),
        link_first_modes: model
            .links()
            .iter()
            .zip(model.body_names())
            .filter(|(l, _)| !l.is_rigid())
            .map(|(l, name)| LinkFrequency {
                link: name.to_string(),
                first_mode_hz: l.natural_frequencies()[0] / (2.0 * PI),
            })
            .collect(),
        energy: EnergySummary {
            max_abs_residual,
            throughput,
            scale,
            relative_residual: max_abs_residual / scale,
        },
        solver,
        mode_cutoff_hz: (method == Method::Radau && !model.is_rigid()).then_some(plan.cutoff_hz),
        numerical_damping,
        warnings,
        clearance_link: clearance_link_summary(s),
        contact: contact_summary(model, s, impacts),
        drive: drive_summary(model, s),
        response: None,
        wall_time_s: wall,
    }
}

#[cfg(test)]
mod tests {
    use super::PowerHistory;

    #[test]
    fn power_history_finds_the_newest_entry_at_a_time() {
        let mut h = PowerHistory::default();
        assert_eq!(h.find(0.0), None);
        for k in 0..20 {
            // Two evaluations at each time, the second newer.
            h.record(k as f64, [k as f64, 0.0, 0.0]);
            h.record(k as f64, [k as f64 + 0.5, 0.0, 0.0]);
        }
        // Eight entries kept: times 16..19, the newer of each pair found.
        assert_eq!(h.find(19.0), Some([19.5, 0.0, 0.0]));
        assert_eq!(h.find(16.0), Some([16.5, 0.0, 0.0]));
        assert_eq!(h.find(15.0), None);
        assert_eq!(h.find(f64::NAN), None);
    }
}
