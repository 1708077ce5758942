//! The run loops: the algebraic rigid case, the exponential integrator for the modes,
//! and the Radau IIA loop with its events (contact onsets and releases, Poincaré
//! crossings) and its step-limit diagnosis.

use super::constant_speed::ConstantSpeed;
use super::energy::{collocation_weights, step_weights, HermiteWork, Powers, Work, MAX_STAGES};
use super::initial::initial_state;
use super::plan::RunPlan;
use super::record::{Recorder, Sample};
use super::{report, SimulationError};
use crate::dynamics::{CoordinateLayout, EquationsOfMotion};
use crate::integration::{
    Collocation, Etdrk4, OdeSystem, Radau5, Radau9, RadauOptions, SolverError,
};
use crate::joint::{ContactJoint, ContactState, JointModel, StepPath, WearTally};
use crate::kinematics::KinematicsError;
use crate::model::Model;
use crate::output::SolverSummary;
use crate::scenario::IntegratorChoice;
use crate::structural::{ModeMonitor, StructuralPlan};
use nalgebra::DVector;
use std::f64::consts::PI;
use std::ops::ControlFlow;

/// Rigid links, ideal joint: τ is algebraic in t, evaluated at the plan's times. The
/// quadratures use the two-point Hermite rule on each output interval ([`HermiteWork`]).
pub(super) fn integrate_algebraic(
    sys: &mut ConstantSpeed,
    plan: &RunPlan,
    recorder: &mut Recorder,
    progress: &mut dyn FnMut(f64) -> ControlFlow<()>,
) -> Result<SolverSummary, SimulationError> {
    let times = &plan.times;
    let mut work = HermiteWork::default();
    let end = *times.last().unwrap_or(&0.0);
    for (k, &t) in times.iter().enumerate() {
        let sample = recorder.measure(sys, t, &[], &[])?;
        work.add(t, &sample);
        recorder.push(&sample, work.total);
        recorder.recycle(sample);
        if k % 256 == 0 && end > 0.0 {
            report(progress, t, end)?;
        }
    }
    Ok(SolverSummary::default())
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
/// on every one of the plan's times. Quadratures as [`integrate_algebraic`]. The joint
/// laws' start may ask the plan's rigid counterpart.
pub(super) fn integrate_oscillators(
    sys: ConstantSpeed,
    plan: &RunPlan,
    recorder: &mut Recorder,
    progress: &mut dyn FnMut(f64) -> ControlFlow<()>,
) -> Result<SolverSummary, SimulationError> {
    let times = &plan.times;
    let mut sys = sys;
    let (y, ydot) = initial_state(&mut sys, &plan.rigid)?;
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
    let mut limit_at = None;
    for &ts in times {
        if ts > previous {
            planned += substeps(ts - previous);
            if planned > model.simulation.max_steps && limit_at.is_none() {
                limit_at = Some(ts);
            }
            previous = ts;
        }
    }
    if let Some(t) = limit_at {
        return Err(SimulationError::StepLimit {
            t,
            max_steps: model.simulation.max_steps,
            reason: format!(
                "the exponential integrator's fixed step h = {h_max:.3e} s (set by \
                 drive.speed and simulation.rtol, or simulation.max_step), and at least one \
                 step per output sample ({} samples at simulation.output_step), need {planned} \
                 steps over the run: raise simulation.max_steps, loosen simulation.rtol, \
                 coarsen simulation.output_step or shorten the run (checked before \
                 integrating)",
                times.len()
            ),
            impacts: 0,
        });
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
        recorder.recycle(sample);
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

/// What the run loop needs from a system it integrates: the prescribed crank
/// ([`ConstantSpeed`]) and the free crank ([`FreeCrank`]).
pub(super) trait RunSystem: OdeSystem {
    /// The equations of motion: the joints' contact states, and buffers that hold the
    /// last evaluation (mass matrix, joint loads).
    fn equations(&self) -> &EquationsOfMotion<'_>;
    /// The model.
    fn run_model(&self) -> &Model {
        self.equations().model()
    }
    /// The initial state `X(0)`, with `rigid` the model's rigid counterpart (the plan's:
    /// the joint laws' start asks it for the ideal joint's force and rates).
    fn initial(&mut self, rigid: &Model) -> Result<DVector<f64>, SimulationError>;
    /// Natural scale of each state component.
    fn scale(&self) -> DVector<f64>;
    /// Offsets from a generalised coordinate's index in `x` to its position and its rate in
    /// the state `X`.
    fn coordinate_offsets(&self) -> (isize, isize);
    /// Quadrature integrands at a state: input power, dissipated power, |input power| (W).
    fn powers_at(&mut self, t: f64, state: &DVector<f64>) -> Result<Powers, KinematicsError>;
    /// The quadrature integrands of the solver's most recent right-hand-side evaluation at
    /// time `t`, if one of the last few was there ([`PowerHistory`]).
    fn recorded_powers(&self, t: f64) -> Option<Powers>;
    /// The joint laws' loads at a state (after [`Self::powers_at`]'s evaluation there).
    fn loads_at(
        &mut self,
        t: f64,
        state: &DVector<f64>,
    ) -> Result<Vec<crate::joint::JointLoad>, KinematicsError> {
        self.powers_at(t, state)?;
        Ok(self.equations().joint_loads.clone())
    }
    /// Every output at a state.
    fn sample(
        &mut self,
        recorder: &mut Recorder,
        t: f64,
        state: &DVector<f64>,
    ) -> Result<Sample, SimulationError>;
    /// Indices in the state of the first joint coordinate (`x[1]`; the others follow) and
    /// of its rate (the others' rates follow).
    fn joint_state_indices(&self) -> (usize, usize);
    /// Indices in the state of joint law `site`'s first coordinate (the second, if any,
    /// follows) and of its rate.
    fn site_indices(&self, site: usize) -> (usize, usize) {
        let (p, r) = self.joint_state_indices();
        let offset = self.coordinate_layout().joint_start[site] - 1;
        (p + offset, r + offset)
    }
    /// Where the generalised coordinates `x` sit.
    fn coordinate_layout(&self) -> &CoordinateLayout {
        self.equations().layout()
    }
    /// The contact state of joint law `site`.
    fn contact_mut(&mut self, site: usize) -> &mut ContactState;
    /// A system that evaluates the outputs ([`Self::sample`]) as this one does, given the
    /// state and the contact states, on another thread (`simulation.output_thread`); `None`
    /// where the outputs need more of the run than that.
    fn output_system(&self) -> Option<Self>
    where
        Self: Sized,
    {
        None
    }
    /// Whether joint law `site`'s journal is in contact.
    fn in_contact(&self, site: usize) -> bool {
        self.equations().contacts[site].active
    }
}

/// At an event of joint law `site`, switch its state with its coordinates and their rates
/// there (a contact's onset records its approach speed; see
/// [`crate::joint::JointLaw::switch`]).
fn switch_contact<S: RunSystem>(sys: &mut S, state: &DVector<f64>, site: usize) -> bool {
    let (p, r) = sys.site_indices(site);
    // The law is cloned: the system's contact state changes while its model is borrowed.
    let joint = sys.run_model().joint_laws[site].law.clone();
    let n = joint.coordinates();
    let x = state.as_slice();
    joint
        .law()
        .switch(sys.contact_mut(site), &x[p..p + n], &x[r..r + n])
}

/// Integrate a system with Radau IIA, sampling the outputs and the quadratures, and
/// locating the contact events, at the plan's times from its rigid counterpart's start.
/// The modes are resolved or quasi-static by the integrated model's [`StructuralPlan`]
/// (the plan's `applied`): resolved ones bound the step, quasi-static ones leave the error
/// test.
/// With `simulation.output_thread` (a prescribed crank), the outputs are evaluated on a
/// second thread from the states this one interpolates, in the same order and with the
/// same contact states: the same outputs, bit for bit where the loops close in closed form
/// (a loop solved by Newton's method starts from each system's own last solution: the
/// outputs then agree to its tolerance, 1e-10 of the current in the six-bar example).
pub(super) fn integrate_dynamic<S: RunSystem + Send>(
    mut sys: S,
    run_plan: &RunPlan,
    recorder: &mut Recorder,
    progress: &mut dyn FnMut(f64) -> ControlFlow<()>,
) -> Result<(SolverSummary, Option<ModeMonitor>), SimulationError> {
    let (plan, times) = (&run_plan.applied, &run_plan.times);
    let x0 = sys.initial(&run_plan.rigid)?;
    let model = sys.run_model();
    let settings = &model.simulation;
    let (position_offset, rate_offset) = sys.coordinate_offsets();
    let dimension = sys.dimension();
    let five_stages = plan.five_stages(settings.integrator);
    let mode_bound = plan.step_bound(settings.duration, five_stages);
    let options = RadauOptions {
        rtol: settings.rtol,
        atol: settings.atol,
        scale: Some(sys.scale()),
        max_step: dense_output_step_bound(settings.rtol, model.drive.speed)
            .min(mode_bound)
            .min(settings.max_step.unwrap_or(f64::INFINITY)),
        max_steps: settings.max_steps,
        error_weights: Some(plan.error_weights(dimension, position_offset, rate_offset)),
        jacobian_reuse: jacobian_reuse(
            match sys.fast_components().len() {
                0 => dimension,
                fast => fast,
            },
            five_stages,
        ),
        partial_jacobians: !five_stages,
        max_newton_iterations: NEWTON_ITERATIONS,
        ..RadauOptions::default()
    };
    let free = model.drive.is_free();
    let starts_on_section =
        free && section_level(model.simulation.poincare_angle, x0[0]).fract() == 0.0;
    let output_thread = settings.output_thread && !free && times.len() > 1;
    let reason = step_limit_reason(model, plan, mode_bound, options.max_step);
    let setup = RunSetup {
        plan,
        step_limit_reason: reason,
        starts_on_section,
        output_thread,
    };
    let (summary, monitor) = if five_stages {
        let solver = Radau9::new(sys, 0.0, x0.clone(), options)?;
        drive(solver, setup, x0, recorder, times, progress)
    } else {
        let solver = Radau5::new(sys, 0.0, x0.clone(), options)?;
        drive(solver, setup, x0, recorder, times, progress)
    }?;
    let method = if five_stages { "radau9" } else { "radau" };
    Ok((
        SolverSummary {
            method: method.to_string(),
            ..summary
        },
        monitor,
    ))
}

/// What [`drive`] needs of [`integrate_dynamic`]'s setup besides the solver.
struct RunSetup<'p> {
    plan: &'p StructuralPlan,
    step_limit_reason: String,
    starts_on_section: bool,
    output_thread: bool,
}

/// The run of [`integrate_dynamic`] on its collocation method, from `x0`.
fn drive<S: RunSystem + Send, C: Collocation<S>>(
    solver: C,
    setup: RunSetup<'_>,
    x0: DVector<f64>,
    recorder: &mut Recorder,
    times: &[f64],
    progress: &mut dyn FnMut(f64) -> ControlFlow<()>,
) -> Result<(SolverSummary, Option<ModeMonitor>), SimulationError> {
    let settings = &solver.system().run_model().simulation;
    let RunSetup {
        plan,
        step_limit_reason,
        starts_on_section,
        output_thread,
    } = setup;
    let monitor = ModeMonitor::new(
        plan,
        settings.duration,
        settings.max_steps,
        C::amplification_squared,
        settings.integrator != IntegratorChoice::Radau,
    );
    let wear_from = settings.wear_from;
    let model = solver.system().run_model();
    let wearing: Vec<(usize, ContactJoint)> = (0..model.joint_laws.len())
        .filter_map(|site| match &model.joint_laws[site].law {
            JointModel::Contact(c) => c.wearing().map(|_| (site, c.clone())),
            _ => None,
        })
        .collect();
    let mut run = RunLoop {
        step_limit_reason,
        monitor,
        solver,
        system: std::marker::PhantomData,
        wear: wearing
            .into_iter()
            .map(|(site, c)| {
                let bins = c.wearing().map_or(0, |w| w.bins());
                (site, c, WearTally::new(bins))
            })
            .collect(),
        wear_from,
    };
    let sample = run.solver.system_mut().sample(recorder, 0.0, &x0)?;
    recorder.push(&sample, Work::default());
    if starts_on_section {
        recorder.push_section(&sample, Work::default());
    }
    recorder.recycle(sample);
    let sampler = output_thread
        .then(|| run.solver.system().output_system())
        .flatten();
    let counts = match sampler {
        None => run.steps(&mut Outputs::Direct(recorder), times, progress)?,
        Some(sampler) => std::thread::scope(|scope| {
            let (jobs, queue) = std::sync::mpsc::sync_channel(OUTPUT_QUEUE);
            let outputs_recorder = &mut *recorder;
            let worker = scope.spawn(move || evaluate_outputs(sampler, outputs_recorder, queue));
            let mut outputs = Outputs::Thread {
                queue: jobs,
                batch: Vec::with_capacity(OUTPUT_BATCH),
            };
            let stepped = run.steps(&mut outputs, times, progress);
            drop(outputs);
            // The worker ends when the queue closes (`Outputs` dropped) or on an error; a
            // failed output comes before any later failure of the stepping.
            let evaluated = worker
                .join()
                .unwrap_or_else(|p| std::panic::resume_unwind(p));
            evaluated.and(stepped)
        })?,
    };
    let mut summary = SolverSummary::from(run.solver.stats());
    summary.steps_per_revolution = counts;
    for (site, _, tally) in run.wear {
        recorder.wear[site] = Some(tally);
    }
    Ok((summary, Some(run.monitor)))
}

/// Batches of output jobs queued for the output thread: enough to keep it busy through a
/// run of short steps, small against a run's outputs.
const OUTPUT_QUEUE: usize = 16;

/// Output jobs per batch: a batch, not a job, wakes the output thread (a wake-up per job
/// made 32 000 context switches in 100 revolutions of rigid contact, and cost more than
/// the thread saved).
const OUTPUT_BATCH: usize = 64;

/// What the output thread is asked to do, in the run's order.
enum OutputJob {
    /// Sample the outputs at `t` from `state`, with the work integrals `work` there.
    Sample {
        t: f64,
        state: DVector<f64>,
        work: Work,
    },
    /// The joints' contact states from here on, after an event (with the impact it
    /// counts, if any).
    Switch {
        contacts: Vec<ContactState>,
        impact: Option<usize>,
    },
}

/// Where a run's outputs go: straight into the recorder, or to the output thread in
/// batches.
enum Outputs<'r, 'm> {
    Direct(&'r mut Recorder<'m>),
    Thread {
        queue: std::sync::mpsc::SyncSender<Vec<OutputJob>>,
        batch: Vec<OutputJob>,
    },
}

impl Outputs<'_, '_> {
    /// Hand `job` to the output thread (the batch goes when full); false when the thread
    /// has stopped (on an error, which the run reports).
    fn send(&mut self, job: OutputJob) -> bool {
        let Outputs::Thread { queue, batch } = self else {
            unreachable!("only threaded outputs are sent")
        };
        batch.push(job);
        if batch.len() >= OUTPUT_BATCH {
            let full = std::mem::replace(batch, Vec::with_capacity(OUTPUT_BATCH));
            return queue.send(full).is_ok();
        }
        true
    }
}

impl Drop for Outputs<'_, '_> {
    /// The last batch goes before the queue closes.
    fn drop(&mut self) {
        if let Outputs::Thread { queue, batch } = self {
            if !batch.is_empty() {
                let _ = queue.send(std::mem::take(batch));
            }
        }
    }
}

/// The output thread: evaluate each job's outputs with `sys` (a copy of the run's system)
/// into the recorder, until the queue closes; an error ends it.
fn evaluate_outputs<S: RunSystem>(
    mut sys: S,
    recorder: &mut Recorder,
    queue: std::sync::mpsc::Receiver<Vec<OutputJob>>,
) -> Result<(), SimulationError> {
    for job in queue.into_iter().flatten() {
        match job {
            OutputJob::Sample { t, state, work } => {
                let sample = sys.sample(recorder, t, &state)?;
                recorder.push(&sample, work);
                recorder.recycle(sample);
            }
            OutputJob::Switch { contacts, impact } => {
                for (site, c) in contacts.into_iter().enumerate() {
                    *sys.contact_mut(site) = c;
                }
                if let Some(site) = impact {
                    recorder.impacts[site] += 1;
                }
            }
        }
    }
    Ok(())
}

/// The stepping of [`integrate_dynamic`]: the solver and what follows its steps.
struct RunLoop<S: RunSystem, C: Collocation<S>> {
    solver: C,
    system: std::marker::PhantomData<S>,
    monitor: ModeMonitor,
    step_limit_reason: String,
    /// The wearing contact laws (by site) and their wear so far.
    wear: Vec<(usize, ContactJoint, WearTally)>,
    /// The time the wear is tallied from (`simulation.wear_from`, s): stages before it
    /// add nothing.
    wear_from: f64,
}

impl<S: RunSystem, C: Collocation<S>> RunLoop<S, C> {
    /// Step to the last output time, handing every output to `outputs`; the accepted
    /// steps of each revolution.
    fn steps(
        &mut self,
        outputs: &mut Outputs<'_, '_>,
        times: &[f64],
        progress: &mut dyn FnMut(f64) -> ControlFlow<()>,
    ) -> Result<Vec<usize>, SimulationError> {
        let solver = &mut self.solver;
        let model = solver.system().run_model();
        let (position_offset, rate_offset) = solver.system().coordinate_offsets();
        let end = *times.last().unwrap_or(&0.0);
        let mut revolutions = RevolutionCounter::new(model.drive.speed);
        let model_gear_km = model.motor.gear_ratio * model.motor.torque_constant;
        let free = model.drive.is_free();
        let mut impacts = 0;
        let mut work = Work::default();
        let x0 = solver.state().clone();
        let b = step_weights(C::NODES);
        let stages = C::NODES.len();
        let mut next = 1;
        let mut dense = x0.clone();
        let mut start = x0;
        let mut start_rate = solver.derivative().clone();
        while next < times.len() {
            let t_new = solver.step(end).map_err(|e| match e {
                SolverError::TooManySteps { t, max_steps } => SimulationError::StepLimit {
                    t,
                    max_steps,
                    reason: self.step_limit_reason.clone(),
                    impacts,
                },
                e => SimulationError::Solver(e),
            })?;
            let t_old = solver.t_previous();
            let h = t_new - t_old;
            revolutions.step(t_new);
            let current_scale = 1.0 / model_gear_km;
            let mass = &solver.system().equations().mass;
            self.monitor.step(
                h,
                |k| start[(k as isize + position_offset) as usize],
                |k| start_rate[(k as isize + rate_offset) as usize],
                |k| mass[(0, k)] * current_scale,
            );
            // Stage powers of this step. The solver evaluated the right-hand side at every
            // stage in its last Newton iteration and at the new state: their powers are
            // reused where recorded, and evaluated (from a copy of the stage) where not.
            let mut g = [Powers::default(); MAX_STAGES];
            for i in 0..stages {
                let ts = solver.stage(i).0;
                g[i] = match solver.system().recorded_powers(ts) {
                    Some(p) => p,
                    None => {
                        let ys = solver.stage(i).1.clone();
                        solver
                            .system_mut()
                            .powers_at(ts, &ys)
                            .map_err(|source| SimulationError::Kinematics { t: ts, source })?
                    }
                };
            }
            // A contact onset or separation inside the step ends it there.
            let event = locate_event(solver, t_old, t_new);
            let t_cut = event.map_or(t_new, |(t, _)| t);
            while next < times.len() && times[next] <= t_cut {
                let ts = times[next];
                let w = collocation_weights(C::NODES, (ts - t_old) / h);
                let sample_work = work.plus_step(h, &w[..stages], &g[..stages]);
                solver.interpolate(ts, &mut dense);
                match outputs {
                    Outputs::Direct(recorder) => {
                        let sample = solver.system_mut().sample(recorder, ts, &dense)?;
                        recorder.push(&sample, sample_work);
                        recorder.recycle(sample);
                    }
                    Outputs::Thread { .. } => {
                        let job = OutputJob::Sample {
                            t: ts,
                            state: dense.clone(),
                            work: sample_work,
                        };
                        if !outputs.send(job) {
                            // The output thread stopped on an error, which the run reports.
                            return Ok(revolutions.counts);
                        }
                    }
                }
                next += 1;
            }
            if free {
                let Outputs::Direct(recorder) = outputs else {
                    unreachable!("a free crank's outputs are not threaded")
                };
                section_crossings(solver, recorder, t_old, t_cut, start[0], work, &mut dense)?;
            }
            let w = if event.is_some() {
                collocation_weights(C::NODES, (t_cut - t_old) / h)
            } else {
                b
            };
            work = work.plus_step(h, &w[..stages], &g[..stages]);
            // Archard's wear by the same quadrature, from the loads at the stages.
            if !self.wear.is_empty() {
                for i in 0..stages {
                    if solver.stage(i).0 < self.wear_from {
                        continue;
                    }
                    let (ts, ys) = (solver.stage(i).0, solver.stage(i).1.clone());
                    let loads = solver
                        .system_mut()
                        .loads_at(ts, &ys)
                        .map_err(|source| SimulationError::Kinematics { t: ts, source })?;
                    for (site, law, tally) in &mut self.wear {
                        law.tally_wear(tally, &loads[*site], h * w[i]);
                    }
                }
            }
            if let Some((t_event, site)) = event {
                solver.interpolate(t_event, &mut dense);
                let impact = switch_contact(solver.system_mut(), &dense, site);
                impacts += usize::from(impact);
                match outputs {
                    Outputs::Direct(recorder) => recorder.impacts[site] += usize::from(impact),
                    Outputs::Thread { .. } => {
                        let job = OutputJob::Switch {
                            contacts: solver.system().equations().contacts.clone(),
                            impact: impact.then_some(site),
                        };
                        if !outputs.send(job) {
                            return Ok(revolutions.counts);
                        }
                    }
                }
                solver.restart(t_event, dense.clone(), None)?;
            }
            start.copy_from(solver.state());
            start_rate.copy_from(solver.derivative());
            report(progress, t_cut, end)?;
        }
        Ok(revolutions.counts)
    }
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
fn section_crossings<S: RunSystem, C: Collocation<S>>(
    solver: &mut C,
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
        recorder.recycle(sample);
        level += 1.0;
    }
    Ok(())
}

/// The runs' Jacobian reuse threshold (RADAU5's THET, 0.001 by default, raised as Hairer
/// and Wanner advise for expensive Jacobians): the Jacobian is kept while Newton's method
/// contracts by this or better. A finite-difference refresh costs one right-hand side per
/// column it forms, a Newton iteration three, so the threshold grows with the columns of a
/// refresh, `refreshed`: the state's dimension, or the joint laws' coordinates where the
/// system refreshes those alone (`OdeSystem::fast_components`). 0.02 up to 8 columns
/// (rigid links: a Jacobian costs five right-hand sides, and a staler one costs more in
/// iterations; 10 revolutions of rigid contact take 265 401 right-hand sides at 0.02,
/// 333 108 at 0.1), 0.1 beyond (the baseline's nine modes with a contact joint refreshing
/// all 22 columns: 100 revolutions take 5.60 million right-hand sides at 0.1, 6.08 million
/// at 0.02; refreshing the journal's 4 at 0.02, 4.94 million).
///
/// Five stages (`five_stages`) refresh the whole Jacobian at RADAU's 0.001: an iteration
/// costs five right-hand sides and three factorisations follow every refresh or change of
/// h, so a fresh Jacobian (fewer iterations, and h kept with its factors where Newton
/// contracts by 0.001) pays, and a partial refresh, which leaves the modal columns stale,
/// does not. Measured on the study's eleven five-stage runs (instructions counted by
/// callgrind, 2026-12-21): whole refreshes at 0.001 / 0.005 / 0.02 take 37.1 / 37.4 /
/// 38.9 G instructions, partial ones at 0.005 / 0.02 take 39.8 / 42.4 G.
fn jacobian_reuse(refreshed: usize, five_stages: bool) -> f64 {
    if five_stages {
        0.001
    } else if refreshed <= 8 {
        0.02
    } else {
        0.1
    }
}

/// The runs' largest number of Newton iterations per step (RADAU5's NIT, 7 by default).
/// The contact's Hertz law changes the Jacobian within a few steps, and Newton's method
/// with a frozen one then contracts slowly: at 7 it is predicted not to converge in time on
/// a quarter of the steps, each rejected with a new Jacobian. At 15, 100 revolutions of the
/// baseline contact model (nine quasi-static modes) take 291 860 steps (24 016 rejected)
/// and 6.08 million right-hand sides, against 521 773 (144 383) and 9.15 million at 7;
/// runs without contact change their right-hand sides by at most 4 % (a clearance link at
/// 10π rad/s: 249 094 against 258 569), rigid contact by 13 % (within the spread between
/// trajectories).
const NEWTON_ITERATIONS: usize = 15;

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
        _ => match model
            .joint_laws
            .iter()
            .find_map(|s| s.law.law().step_limit_note())
        {
            Some(note) => format!(
                "{note} and the error control: raise simulation.max_steps or loosen \
                 simulation.rtol"
            ),
            None => {
                "the error control: loosen simulation.rtol, or raise simulation.max_steps".into()
            }
        },
    }
}

/// The first event (a contact's onset or separation) of any joint law in `(t_old, t_new]`,
/// and the law's index: the earliest of [`locate_site_event`]'s.
fn locate_event<S: RunSystem, C: Collocation<S>>(
    solver: &C,
    t_old: f64,
    t_new: f64,
) -> Option<(f64, usize)> {
    let sites = solver.system().run_model().joint_laws.len();
    (0..sites)
        .filter_map(|site| locate_site_event(solver, t_old, t_new, site).map(|t| (t, site)))
        .min_by(|a, b| a.0.total_cmp(&b.0))
}

/// The first event of joint law `site` in `(t_old, t_new]`, found by the law on the step's
/// collocation polynomial ([`crate::joint::JointLaw::locate_event`]).
fn locate_site_event<S: RunSystem, C: Collocation<S>>(
    solver: &C,
    t_old: f64,
    t_new: f64,
    site: usize,
) -> Option<f64> {
    let sys = solver.system();
    let law = sys.run_model().joint_laws[site].law.law();
    let path = SitePath {
        solver,
        first: sys.site_indices(site).0,
        system: std::marker::PhantomData,
    };
    law.locate_event(&path, (t_old, t_new), sys.in_contact(site))
}

/// A joint law's coordinates on the solver's last step, from its first coordinate's index
/// `first` in the state.
struct SitePath<'c, S, C> {
    solver: &'c C,
    first: usize,
    system: std::marker::PhantomData<S>,
}

impl<S: RunSystem, C: Collocation<S>> StepPath for SitePath<'_, S, C> {
    fn coordinate(&self, t: f64, k: usize) -> f64 {
        self.solver.interpolate_component(t, self.first + k)
    }
    fn end(&self, k: usize) -> f64 {
        self.solver.state()[self.first + k]
    }
    fn reach(&self, weights: &[(usize, f64)]) -> f64 {
        // A law has at most two coordinates (`JointStart`).
        let mut shifted = [(0, 0.0); 2];
        for (s, &(k, w)) in shifted.iter_mut().zip(weights) {
            *s = (self.first + k, w);
        }
        self.solver.combination_reach(&shifted[..weights.len()])
    }
}
