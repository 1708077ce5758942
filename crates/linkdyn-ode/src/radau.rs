//! Radau IIA integrators, the top layer: the solver [`RadauIIA`] and its [`Scheme`], the
//! loop of steps, rejections, restarts and dense output that RADAU's control makes the
//! same for every stage count. The coefficients and the arithmetic of a step are the
//! scheme's: `radau5.rs` (three stages, order 5), `radau9.rs` (five stages, order 9), both
//! [`Kernel`]s on the shared state [`Core`] (`kernel.rs`). See the crate documentation
//! for the method.
//!
//! The layers below, in reading order, none of which uses a layer above it:
//!
//! * `linalg.rs`: the unit roundoff, vector norms, the dense LU and the factorised Newton
//!   matrices (`Factors`);
//! * `control.rs`: the step-size and Newton control (`Control`, `NewtonRate`, the
//!   step-size quotients) and the initial step (`InitialStep`);
//! * `options.rs`: validation of the options and of initial and restart states;
//! * `kernel.rs`: the solver state `Core` and the stage-count trait `Kernel`;
//! * `jacobian.rs`: the Jacobian policy (whole, partial, finite differences) on `Core`;
//! * `radau5.rs`, `radau9.rs`: the two kernels.

use nalgebra::{DMatrix, DVector};

use super::control::{gustafsson_quotient, next_step, step_quotient, Control, InitialStep};
use super::kernel::{Attempt, Core, Failure, Kernel};
use super::linalg::{all_finite, UROUND};
use super::options::{check_state, invalid, validate_options};
use super::radau5::ThreeStages;
use super::radau9::FiveStages;
use super::{OdeSystem, RadauOptions, SolverError, SolverStats};

/// The explicit Euler update `x += (t_stop − t) f(t, x)` of a stop closer than the
/// smallest resolvable step, with f at the new state: `(x, f0)` become the new state and
/// its derivative (`(ytmp, ftmp)` are work storage).
pub(super) fn euler_snap<S: OdeSystem>(
    system: &mut S,
    (t, t_stop): (f64, f64),
    (x, f0): (&mut DVector<f64>, &mut DVector<f64>),
    (ytmp, ftmp): (&mut DVector<f64>, &mut DVector<f64>),
    stats: &mut SolverStats,
) -> Result<(), SolverError> {
    let dt = t_stop - t;
    for ((y, &xi), &f) in ytmp.iter_mut().zip(x.iter()).zip(f0.iter()) {
        *y = xi + dt * f;
    }
    stats.rhs_evaluations += 1;
    if let Err(message) = system.rhs(t_stop, ytmp, ftmp) {
        return Err(SolverError::RhsFailure { t, message });
    }
    if !all_finite(ftmp.as_slice()) {
        return Err(SolverError::NonFiniteState { t });
    }
    std::mem::swap(x, ytmp);
    std::mem::swap(f0, ftmp);
    Ok(())
}

/// A Radau IIA method with the stage count of its [`Scheme`]: [`crate::Radau5`] (three
/// stages, order 5) or [`crate::Radau9`] (five stages, order 9). RADAU's step-size and
/// Newton control, Jacobians (finite differences, analytic or partial), restarts and dense
/// output are the same for every stage count; the scheme brings the coefficients and the
/// arithmetic of a step.
pub struct RadauIIA<S: OdeSystem, M: Scheme> {
    core: Core<S>,
    scheme: M,
}

/// The stage count of a [`RadauIIA`] method (sealed: [`crate::radau5::ThreeStages`] and
/// [`crate::radau9::FiveStages`]).
pub trait Scheme: Kernel {}

impl Scheme for ThreeStages {}
impl Scheme for FiveStages {}

impl<S: OdeSystem, M: Scheme> RadauIIA<S, M> {
    /// Creates the solver at (t0, x0). Validates the options (InvalidOptions), checks x0
    /// (NonFiniteState) and evaluates f(t0, x0) (RhsFailure if it fails).
    pub fn new(
        mut system: S,
        t0: f64,
        x0: DVector<f64>,
        options: RadauOptions,
    ) -> Result<Self, SolverError> {
        let n = system.dimension();
        validate_options(&options, n)?;
        check_state(t0, &x0, n, "x0")?;
        let m1 = system.second_order();
        let mut fast = system.fast_components();
        if let Some(&k) = fast.iter().find(|&&k| k >= n) {
            return Err(invalid(format!(
                "fast_components() holds {k}: must be below the dimension {n}"
            )));
        }
        fast.sort_unstable();
        fast.dedup();
        if fast.len() == n || !options.partial_jacobians {
            // Every column is fast, or partial refreshes are off: every refresh is whole.
            fast.clear();
        }
        if 2 * m1 > n {
            return Err(invalid(format!(
                "second_order() = {m1}: must be at most half the dimension {n}"
            )));
        }

        // RADAU's tolerance transformation for the stage count, applied to rtol and atol
        // alike (RADAU5 scales atol by rtol'/rtol, which loosens a fixed atol as rtol
        // tightens; both forms agree when atol = rtol).
        let rtol = 0.1 * options.rtol.powf(M::TOLERANCE_EXPONENT);
        let atol_internal = 0.1 * options.atol.powf(M::TOLERANCE_EXPONENT);
        let scale = options
            .scale
            .clone()
            .unwrap_or_else(|| DVector::from_element(n, 1.0));
        let atol = scale.map(|s| atol_internal * s);
        let error_weights = options
            .error_weights
            .clone()
            .unwrap_or_else(|| DVector::from_element(n, 1.0));
        let fnewt = (10.0 * UROUND / rtol).max(0.03f64.min(rtol.sqrt()));

        let mut f0 = DVector::zeros(n);
        let rhs_result = system.rhs(t0, &x0, &mut f0);
        let zeros = DVector::zeros(n);
        let mut solver = RadauIIA {
            scheme: M::new(n, m1, &x0),
            core: Core {
                system,
                n,
                rtol,
                atol,
                scale,
                error_weights,
                max_step: options.max_step,
                max_steps: options.max_steps,
                jacobian_reuse: options.jacobian_reuse,
                nit: options.max_newton_iterations,
                fnewt,
                initial_step: options.initial_step,
                t: t0,
                x: x0,
                f0,
                t_prev: t0,
                ctl: Control::new(options.initial_step.unwrap_or(f64::NAN)),
                h_pending: options.initial_step.is_none(),
                fast,
                jac_whole: false,
                partial_current: false,
                partial_last: false,
                accepted_since_jac: 0,
                stats: SolverStats {
                    rhs_evaluations: 1,
                    ..SolverStats::default()
                },
                scal: zeros.clone(),
                jac: DMatrix::zeros(n, n),
                ytmp: zeros.clone(),
                ftmp: zeros.clone(),
                etmp: zeros.clone(),
                gtmp: zeros,
            },
        };
        let core = &mut solver.core;
        if let Err(message) = rhs_result {
            return Err(SolverError::RhsFailure { t: t0, message });
        }
        if !all_finite(core.f0.as_slice()) {
            return Err(SolverError::NonFiniteState { t: t0 });
        }
        if let Some(i) = (0..m1).find(|&i| core.f0[i] != core.x[m1 + i]) {
            return Err(invalid(format!(
                "second_order() = {m1}, but f_{i}(t0, x0) = {} differs from x0[{}] = {}",
                core.f0[i],
                m1 + i,
                core.x[m1 + i]
            )));
        }
        solver.update_scal();
        Ok(solver)
    }

    /// Current time.
    pub fn t(&self) -> f64 {
        self.core.t
    }

    /// f(t, x) at the current time and state.
    pub fn derivative(&self) -> &DVector<f64> {
        &self.core.f0
    }

    /// Current state.
    pub fn state(&self) -> &DVector<f64> {
        &self.core.x
    }

    /// Start time of the last accepted step (== t() before any step and after a restart).
    pub fn t_previous(&self) -> f64 {
        self.core.t_prev
    }

    /// Last accepted step size (0 before any step and after a restart).
    pub fn step_size(&self) -> f64 {
        self.core.ctl.h_old
    }

    /// Work counters.
    pub fn stats(&self) -> SolverStats {
        self.core.stats
    }

    /// The system.
    pub fn system(&self) -> &S {
        &self.core.system
    }

    /// The system, mutably (e.g. to change a parameter; call [`RadauIIA::restart`] after
    /// a discontinuous change).
    pub fn system_mut(&mut self) -> &mut S {
        &mut self.core.system
    }

    /// Stage `i` of the last accepted step: its time t_prev + c_i h and state Y_i (the
    /// last is the new state). Before any step (or after a restart) every stage is (t, x).
    pub fn stage(&self, i: usize) -> (f64, &DVector<f64>) {
        let last = M::NODES.len() - 1;
        if i == last {
            return (self.core.t, &self.core.x);
        }
        let time = self.core.t_prev + M::NODES[i] * self.core.ctl.h_old;
        (time, self.scheme.stage_state(i))
    }

    /// Every stage of the last accepted step ([`RadauIIA::stage`]).
    pub fn stages(&self) -> Vec<(f64, &DVector<f64>)> {
        (0..M::NODES.len()).map(|i| self.stage(i)).collect()
    }

    /// Dense output: the collocation polynomial of the last accepted step, valid for t
    /// in [t_previous, t] (outside it the polynomial is extrapolated). Where there is no
    /// polynomial (before any step, after a restart, after a stop closer than the
    /// smallest resolvable step) it returns the current state.
    pub fn interpolate(&self, t: f64, out: &mut DVector<f64>) {
        if !self.core.ctl.has_poly {
            out.copy_from(&self.core.x);
            return;
        }
        let s = (t - self.core.t) / self.core.ctl.h_old;
        for i in 0..self.core.n {
            out[i] = self.scheme.interpolate_component(&self.core.x, s, i);
        }
    }

    /// Component `i` of [`RadauIIA::interpolate`] alone (for event functions that need few
    /// components of a large state).
    pub fn interpolate_component(&self, t: f64, i: usize) -> f64 {
        if !self.core.ctl.has_poly {
            return self.core.x[i];
        }
        let s = (t - self.core.t) / self.core.ctl.h_old;
        self.scheme.interpolate_component(&self.core.x, s, i)
    }

    /// A bound on how far component `i` of the collocation polynomial strays from its
    /// value at the end of the last step, over that step: `|p_i(t) − x_i| ≤ reach` for
    /// every t in [t_previous, t] (from the polynomial's Newton form on its nodes). Zero
    /// without a polynomial.
    pub fn component_reach(&self, i: usize) -> f64 {
        self.combination_reach(&[(i, 1.0)])
    }

    /// The same bound for a linear combination of components `Σ w p_i` (pairs `(i, w)`):
    /// `|Σ w p_i(t) − Σ w x_i| ≤ reach` over the last step. A projection onto a direction
    /// bounds a motion along it without the motion across it.
    pub fn combination_reach(&self, weights: &[(usize, f64)]) -> f64 {
        if !self.core.ctl.has_poly {
            return 0.0;
        }
        self.scheme.combination_reach(weights)
    }

    /// Restart from a new state at time t (after a discontinuity): forgets the Jacobian,
    /// the extrapolation and the step history, keeps the stats. The next step size is
    /// `h` or, if `None`, the initial-step heuristic (or `options.initial_step`).
    /// Evaluates f(t, x): RhsFailure if it fails (the solver is then left unchanged).
    pub fn restart(&mut self, t: f64, x: DVector<f64>, h: Option<f64>) -> Result<(), SolverError> {
        let core = &mut self.core;
        check_state(t, &x, core.n, "x")?;
        if let Some(h) = h {
            if !(h > 0.0 && h.is_finite()) {
                return Err(invalid(format!("h = {h}: must be finite and > 0")));
            }
        }
        core.stats.rhs_evaluations += 1;
        if let Err(message) = core.system.rhs(t, &x, &mut core.ftmp) {
            return Err(SolverError::RhsFailure { t, message });
        }
        if !all_finite(core.ftmp.as_slice()) {
            return Err(SolverError::NonFiniteState { t });
        }
        std::mem::swap(&mut core.f0, &mut core.ftmp);
        core.t = t;
        core.t_prev = t;
        self.scheme.reset_stages(&x);
        core.x = x;
        let next = h.or(core.initial_step);
        core.ctl = Control::new(next.unwrap_or(f64::NAN));
        core.h_pending = next.is_none();
        core.jac_whole = false;
        core.partial_current = false;
        self.update_scal();
        Ok(())
    }

    /// Takes one accepted step that does not pass `t_stop` (the last step lands exactly
    /// on t_stop) and returns the new time. Rejected attempts are retried inside. If
    /// t_stop == t() it returns t() without stepping; t_stop < t() is an error.
    ///
    /// Initial step (when neither `options.initial_step` nor a restart `h` is given),
    /// Hairer's HINIT heuristic, in the internal weighted RMS norm, for the scheme's error
    /// estimate of order k (4 for three stages, 5 for five): d0 = ||x0||, d1 = ||f0||,
    /// h0 = 0.01 d0/d1 (1e-6 (t_stop - t0) if either is < 1e-10), one explicit Euler
    /// trial x1 = x0 + h0 f0 gives d2 = ||f(t0 + h0, x1) - f0||/h0,
    /// h1 = (0.01/max(d1, d2))^(1/(k + 1)) (or max(1e-6 span, 1e-3 h0) if both are
    /// <= 1e-15), h = min(100 h0, h1, max_step, t_stop - t0).
    pub fn step(&mut self, t_stop: f64) -> Result<f64, SolverError> {
        if !(t_stop.is_finite() && t_stop >= self.core.t) {
            return Err(invalid(format!(
                "t_stop = {t_stop}: must be finite and >= the current time t = {}",
                self.core.t
            )));
        }
        if t_stop == self.core.t {
            return Ok(self.core.t);
        }
        if 0.1 * (t_stop - self.core.t) <= self.core.t.abs() * UROUND {
            return self.snap_to(t_stop);
        }
        if self.core.h_pending {
            self.core.ctl.h = self.initial_step_size(t_stop);
            self.core.h_pending = false;
        }
        let h_plan = self.core.ctl.h.min(self.core.max_step);
        let mut rejected_here = false;
        let mut last_failure: Option<Failure> = None;
        loop {
            if self.core.stats.steps >= self.core.max_steps {
                return Err(SolverError::TooManySteps {
                    t: self.core.t,
                    max_steps: self.core.max_steps,
                });
            }
            let mut h = self.core.ctl.h.min(self.core.max_step);
            let clipped = self.core.t + 1.0001 * h >= t_stop;
            if clipped {
                h = t_stop - self.core.t;
            }
            if 0.1 * h <= self.core.t.abs() * UROUND || h < f64::MIN_POSITIVE {
                return Err(self.too_small_error(h, last_failure));
            }
            if self.core.ctl.need_jac {
                self.core.compute_jacobian()?;
            }
            self.core.stats.steps += 1;
            if self.core.ctl.lu_h != h {
                self.core.stats.lu_decompositions += 1;
                if self.scheme.factorize(&self.core.jac, h) {
                    self.core.ctl.lu_h = h;
                } else {
                    self.core.ctl.lu_h = f64::NAN;
                    self.unexpected_rejection(h);
                    rejected_here = true;
                    last_failure = Some(Failure::Singular);
                    continue;
                }
            }
            let (newt, err) = match self.scheme.attempt(&mut self.core, h) {
                Attempt::Converged { newt, err } => (newt, err),
                Attempt::NewtonSlow { factor } => {
                    let ctl = &mut self.core.ctl;
                    self.core.stats.rejected += 1;
                    ctl.h = h * factor;
                    ctl.reject = true;
                    rejected_here = true;
                    ctl.need_jac = !ctl.jac_current;
                    last_failure = Some(Failure::Newton);
                    continue;
                }
                Attempt::Failed(failure) => {
                    self.unexpected_rejection(h);
                    rejected_here = true;
                    last_failure = Some(failure);
                    continue;
                }
            };

            // Step-size proposal.
            let mut quot = step_quotient(M::error_root(err), newt, self.core.nit);
            let mut h_new = h / quot;

            if err >= 1.0 {
                // Rejected by the error test.
                let core = &mut self.core;
                core.stats.rejected += 1;
                core.ctl.reject = true;
                rejected_here = true;
                core.ctl.h = if core.ctl.first { 0.1 * h } else { h_new };
                // The error test says nothing against a partial refresh made here.
                core.ctl.need_jac = !(core.ctl.jac_current || core.partial_current);
                last_failure = None;
                continue;
            }

            // Accepted by the error test: the new state and f there.
            let t_new = if clipped { t_stop } else { self.core.t + h };
            if let Err(failure) = self.new_state(t_new) {
                self.unexpected_rejection(h);
                rejected_here = true;
                last_failure = Some(failure);
                continue;
            }

            // Predictive controller of Gustafsson.
            let ctl = &mut self.core.ctl;
            ctl.accepted_since_restart += 1;
            if ctl.accepted_since_restart > 1 {
                let ratio = M::error_root(err * err / ctl.err_acc);
                quot = quot.max(gustafsson_quotient(ctl.h_acc, h, ratio));
                h_new = h / quot;
            }
            ctl.h_acc = h;
            ctl.err_acc = err.max(1e-2);

            self.commit(t_new, h);

            let max_step = self.core.max_step;
            let ctl = &mut self.core.ctl;
            ctl.h = next_step(h, h_new.min(max_step), ctl.reject, ctl.theta);
            ctl.reject = false;
            // A step shortened to land on t_stop says nothing against the planned h.
            if clipped && !rejected_here && ctl.h < h_plan {
                ctl.h = h_plan;
            }
            ctl.need_jac = ctl.theta > self.core.jacobian_reuse;
            return Ok(self.core.t);
        }
    }

    /// The converged attempt's new state `x + z_s` into `ytmp` and f there into `ftmp`.
    fn new_state(&mut self, t_new: f64) -> Result<(), Failure> {
        let core = &mut self.core;
        core.stage_point(self.scheme.last_increment());
        core.stats.rhs_evaluations += 1;
        core.system
            .rhs(t_new, &core.ytmp, &mut core.ftmp)
            .map_err(Failure::Rhs)?;
        if !all_finite(core.ytmp.as_slice()) || !all_finite(core.ftmp.as_slice()) {
            return Err(Failure::NonFinite);
        }
        Ok(())
    }

    /// Advances to a t_stop closer than the smallest resolvable step (10 u |t|) by one
    /// explicit Euler update x += (t_stop - t) f(t, x), whose error is far below rounding
    /// of the state. Counted as an accepted step; the dense output on the (tiny) interval
    /// is the constant new state.
    fn snap_to(&mut self, t_stop: f64) -> Result<f64, SolverError> {
        let core = &mut self.core;
        let dt = t_stop - core.t;
        euler_snap(
            &mut core.system,
            (core.t, t_stop),
            (&mut core.x, &mut core.f0),
            (&mut core.ytmp, &mut core.ftmp),
            &mut core.stats,
        )?;
        self.scheme.reset_stages(&core.x);
        core.t_prev = core.t;
        core.t = t_stop;
        core.ctl.h_old = dt;
        core.ctl.has_poly = false;
        core.ctl.jac_current = false;
        core.partial_current = false;
        core.stats.steps += 1;
        core.stats.accepted += 1;
        self.update_scal();
        Ok(self.core.t)
    }

    /// Halves h after a failure that is not an error-test rejection (RADAU5's label 78).
    fn unexpected_rejection(&mut self, h: f64) {
        let ctl = &mut self.core.ctl;
        self.core.stats.rejected += 1;
        ctl.h = 0.5 * h;
        ctl.reject = true;
        ctl.need_jac = !ctl.jac_current;
    }

    fn too_small_error(&self, h: f64, last_failure: Option<Failure>) -> SolverError {
        let t = self.core.t;
        match last_failure {
            Some(Failure::Rhs(message)) => SolverError::RhsFailure {
                t,
                message: format!("{message} (repeated failures reduced the step size to {h:e})"),
            },
            Some(Failure::NonFinite) => SolverError::NonFiniteState { t },
            _ => SolverError::StepSizeTooSmall { t, h },
        }
    }

    fn update_scal(&mut self) {
        let core = &mut self.core;
        let rtol = core.rtol;
        for ((s, &a), &x) in core
            .scal
            .iter_mut()
            .zip(core.atol.iter())
            .zip(core.x.iter())
        {
            // Floored so that atol = 0 with x_i = 0 does not divide by zero.
            *s = (a + rtol * x.abs()).max(f64::MIN_POSITIVE);
        }
    }

    /// Accepts the step of size h to t_new: stages, dense-output coefficients, state.
    /// Expects x_{n+1} in `ytmp` and f(t_new, x_{n+1}) in `ftmp`.
    fn commit(&mut self, t_new: f64, h: f64) {
        let core = &mut self.core;
        self.scheme.commit(&core.x);
        std::mem::swap(&mut core.x, &mut core.ytmp);
        std::mem::swap(&mut core.f0, &mut core.ftmp);
        core.t_prev = core.t;
        core.t = t_new;
        core.ctl.h_old = h;
        core.ctl.first = false;
        core.ctl.has_poly = true;
        core.ctl.jac_current = false;
        core.partial_current = false;
        core.accepted_since_jac += 1;
        core.stats.accepted += 1;
        self.update_scal();
    }

    /// Initial step size heuristic (documented at [`RadauIIA::step`]).
    fn initial_step_size(&mut self, t_stop: f64) -> f64 {
        let core = &mut self.core;
        let mut start = InitialStep {
            t: core.t,
            x: &core.x,
            f0: &core.f0,
            scal: &core.scal,
            max_step: core.max_step,
            exponent: M::ERROR_EXPONENT,
        };
        start.size(
            &mut core.system,
            t_stop,
            &mut core.ytmp,
            &mut core.ftmp,
            &mut core.stats,
        )
    }
}

#[cfg(test)]
impl<S: OdeSystem, M: Scheme> RadauIIA<S, M> {
    /// Tolerances of 1 (for tests of fixed steps that no error test may shorten).
    pub(crate) fn loosen_error_test(&mut self) {
        self.core.rtol = 1.0;
        self.core.atol.fill(1.0);
        self.update_scal();
    }
}

impl<S: OdeSystem> RadauIIA<S, ThreeStages> {
    /// Time derivative of the collocation polynomial at t (same interval as
    /// [`RadauIIA::interpolate`]). Where there is no polynomial it returns f(t, x).
    pub fn interpolate_derivative(&self, t: f64, out: &mut DVector<f64>) {
        if !self.core.ctl.has_poly {
            out.copy_from(&self.core.f0);
            return;
        }
        let s = (t - self.core.t) / self.core.ctl.h_old;
        self.scheme
            .interpolate_derivative(s, 1.0 / self.core.ctl.h_old, out);
    }
}
