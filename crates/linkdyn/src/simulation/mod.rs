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

use crate::integration::{SolverError, Time};
use crate::kinematics::KinematicsError;
use crate::model::Model;
use crate::output::{Summary, TimeSeries};
use crate::scenario::IntegratorChoice;
use crate::structural::StructuralPlan;
use std::fmt;
use std::ops::ControlFlow;
use std::time::Instant;

mod constant_speed;
mod energy;
mod free_crank;
mod initial;
mod integrate;
mod plan;
mod record;
mod stages;
mod summary;

pub use constant_speed::ConstantSpeed;
pub use energy::energy_columns;
pub use free_crank::FreeCrank;
pub use integrate::{dense_output_step_bound, exponential_step, EXPONENTIAL_STEP};
use integrate::{integrate_algebraic, integrate_dynamic, integrate_oscillators};
use plan::RunPlan;
pub(crate) use record::check_column_names;
use record::Recorder;
pub use stages::{cancelled_by, run_scenario, RunOptions, ScenarioError, ScenarioRun};
pub use summary::MAX_DEFLECTION_RATIO;
use summary::{check_finite, summarize};

/// Why a run failed.
#[derive(Clone, Debug, PartialEq)]
pub enum SimulationError {
    /// The loop could not be solved at time `t`.
    Kinematics { t: f64, source: KinematicsError },
    /// The integrator failed (its message names the time).
    Solver(SolverError),
    /// The quasi-static start did not converge; `reason` ends with the settings that
    /// start without the failed balance.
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
            SimulationError::QuasiStatic { t, reason } => {
                write!(f, "quasi-static start failed at t = {}: {reason}", Time(*t))
            }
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

/// The columns of a Poincaré section point of a run of `model`, known before it starts:
/// the model's outputs ([`Model::output_columns`]) and the rates of the coordinates the
/// run integrates ([`Model::section_columns`] of the model less the modes it condenses,
/// which have no rate of their own).
pub fn section_columns(model: &Model) -> Vec<crate::output::Declared> {
    if Method::of(model) == Method::Radau {
        StructuralPlan::new(model)
            .integrated(model)
            .section_columns()
    } else {
        model.section_columns()
    }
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
    let plan = RunPlan::new(model);
    let (given, method, model) = (plan.given, plan.method, plan.model());
    let sys = ConstantSpeed::new(model);
    let mut recorder = Recorder::new(model, &plan.rigid, &sys);
    recorder.series.reserve(plan.samples);
    recorder.roles = plan.roles.clone();
    let (solver_summary, monitor) = match method {
        Method::Algebraic => {
            let mut sys = sys;
            let summary = integrate_algebraic(&mut sys, &plan, &mut recorder, progress)?;
            (summary, None)
        }
        Method::Exponential => (
            integrate_oscillators(sys, &plan, &mut recorder, progress)?,
            None,
        ),
        Method::Radau if model.drive.is_free() => {
            integrate_dynamic(FreeCrank::new(model), &plan, &mut recorder, progress)?
        }
        Method::Radau => integrate_dynamic(sys, &plan, &mut recorder, progress)?,
    };
    let _ = progress(1.0);
    check_finite(&recorder.series)?;
    let mut solver_summary = solver_summary;
    // The Radau IIA runs name their stages themselves ("radau", "radau9").
    if solver_summary.method.is_empty() {
        solver_summary.method = method.name().to_string();
    }
    let summary = summarize(
        given,
        &plan.structural,
        method,
        &recorder.series,
        recorder.throughput,
        solver_summary,
        monitor,
        &recorder.impacts,
        &recorder.wear,
        clock.elapsed().as_secs_f64(),
    );
    let mut summary = summary;
    let crossings = recorder.section.len();
    let poincare = after_transient(model, recorder.section);
    check_finite(&poincare)?;
    summary.response = response(model, &recorder.series, &poincare);
    if crossings > 0 && poincare.is_empty() {
        // Every crossing was transient: the run is too short for the question asked.
        summary.response = Some(crate::poincare::classify(&[]));
        summary.warnings.push(format!(
            "analysis.discard_cycles = {} discards all {crossings} Poincaré section crossings of the run: the response is undetermined and no section is written (lower it, or run more revolutions)",
            model.simulation.discard_cycles
        ));
    }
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

/// The section's state coordinates (crank rate, current, the coordinates of the joint
/// law `joint.*` models, modal coordinates), each scaled by its range over the run,
/// classified.
fn response(
    model: &Model,
    series: &TimeSeries,
    section: &TimeSeries,
) -> Option<crate::poincare::Response> {
    if section.is_empty() {
        return None;
    }
    let law = model.joint_laws[0].law.law();
    let mut names: Vec<String> = vec!["omega2".into(), "current".into()];
    names.extend(
        law.columns()[..law.coordinates()]
            .iter()
            .map(|c| crate::output::joint_column(0, "", c.name)),
    );
    names.extend(series.modal.iter().map(|(n, _)| n.clone()));
    let coordinates: Vec<(&[f64], f64)> = names
        .iter()
        .filter_map(|name| {
            let values = section.column(name)?;
            let all = series.column(name)?;
            let (lo, hi) = all
                .iter()
                .chain(values)
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
                    (l.min(*v), h.max(*v))
                });
            // At least 1e-6 of the coordinate's size: samples that all fall at one crank
            // angle (an output step of a revolution) leave a range of rounding noise, by
            // which a periodic section would look scattered.
            let range = (hi - lo).max(1e-6 * hi.abs().max(lo.abs()));
            (!values.is_empty() && range > 0.0).then_some((values, range))
        })
        .collect();
    let points: Vec<Vec<f64>> = (0..section.len())
        .map(|i| coordinates.iter().map(|(v, range)| v[i] / range).collect())
        .collect();
    Some(crate::poincare::classify(&points))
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
        } else if model.joint_coordinates() == 0
            && model.simulation.integrator == IntegratorChoice::Auto
        {
            Method::Exponential
        } else {
            Method::Radau
        }
    }
}
