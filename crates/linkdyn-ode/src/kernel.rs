//! What a Radau IIA method's stage count changes, behind the sealed [`crate::Scheme`]
//! trait: [`Kernel`] holds the coefficients, the stage storage and the arithmetic of one
//! step attempt, of its acceptance and of the dense output. Everything else, the step-size
//! and Newton control, the Jacobians (whole and partial), restarts, the initial step and
//! the counters, is the same for every stage count and lives in [`Core`] and the solver
//! [`crate::RadauIIA`] that drives both.
//!
//! Uses the control of `control.rs` and the linear algebra of `linalg.rs`; the Jacobian
//! policy on [`Core`] is in `jacobian.rs`, one layer up.

use nalgebra::{DMatrix, DVector};

use super::control::{Control, NewtonRate, Rate, THET};
use super::linalg::{add, weighted_rms, Factors, UROUND};
use super::{OdeSystem, SolverStats};

/// Why a step attempt failed before its error test.
#[derive(Clone, Debug)]
pub enum Failure {
    Rhs(String),
    NonFinite,
    Newton,
    Singular,
}

/// Result of one step attempt (Newton iteration plus error estimate).
pub enum Attempt {
    /// Newton converged after `newt` iterations; `err` is the scaled error estimate.
    Converged { newt: usize, err: f64 },
    /// Predicted convergence too slow: retry with h * factor.
    NewtonSlow { factor: f64 },
    /// Unexpected failure: retry with h / 2.
    Failed(Failure),
}

/// The state a step attempt reads and the work storage it shares: the system, the
/// current point, the tolerances and error scales, the Newton control and the Jacobian.
pub struct Core<S> {
    pub system: S,
    pub n: usize,
    /// Internal (transformed) tolerances.
    pub rtol: f64,
    pub atol: DVector<f64>,
    pub scale: DVector<f64>,
    /// Weights of the error norm (all 1 unless given).
    pub error_weights: DVector<f64>,
    pub max_step: f64,
    pub max_steps: usize,
    /// Jacobian reuse threshold (RADAU's THET).
    pub jacobian_reuse: f64,
    pub nit: usize,
    pub fnewt: f64,
    pub initial_step: Option<f64>,
    pub t: f64,
    pub x: DVector<f64>,
    /// f(t, x).
    pub f0: DVector<f64>,
    pub t_prev: f64,
    /// The step-size and Newton control.
    pub ctl: Control,
    /// `h` still has to be chosen by the initial-step heuristic.
    pub h_pending: bool,
    /// The system's fast components ([`OdeSystem::fast_components`]).
    pub fast: Vec<usize>,
    /// A whole Jacobian was formed since the last restart.
    pub jac_whole: bool,
    /// The last refresh was partial, and made at the current (t, x).
    pub partial_current: bool,
    /// The last refresh was partial.
    pub partial_last: bool,
    /// Steps accepted since the last refresh.
    pub accepted_since_jac: usize,
    pub stats: SolverStats,
    pub scal: DVector<f64>,
    pub jac: DMatrix<f64>,
    pub ytmp: DVector<f64>,
    pub ftmp: DVector<f64>,
    pub etmp: DVector<f64>,
    pub gtmp: DVector<f64>,
}

/// One simplified Newton iteration's count and rate (RADAU's NEWT, DYNOLD, THQOLD).
pub struct Newton {
    pub iterations: usize,
    rate: NewtonRate,
}

impl<S: OdeSystem> Core<S> {
    /// Starts a step's Newton iteration (RADAU's FACCON and THETA at its start).
    pub fn start_newton(&mut self) -> Newton {
        self.ctl.faccon = self.ctl.faccon.max(UROUND).powf(0.8);
        self.ctl.theta = THET;
        Newton {
            iterations: 0,
            rate: NewtonRate::default(),
        }
    }

    /// `Err` (a Newton failure) once the iteration has spent its `nit` iterations.
    pub fn may_iterate(&self, newton: &Newton) -> Result<(), Attempt> {
        if newton.iterations >= self.nit {
            return Err(Attempt::Failed(Failure::Newton));
        }
        Ok(())
    }

    /// After one more iteration whose increment has the norm `dyno`: whether it
    /// converged (`faccon · dyno ≤ fnewt`), or `Err` with the attempt's outcome where the
    /// increment is not finite, the iteration diverges or is predicted to converge too
    /// slowly (its rate, RADAU's test).
    pub fn judge(&mut self, newton: &mut Newton, dyno: f64) -> Result<bool, Attempt> {
        newton.iterations += 1;
        if !dyno.is_finite() {
            return Err(Attempt::Failed(Failure::NonFinite));
        }
        let (theta, faccon) = (&mut self.ctl.theta, &mut self.ctl.faccon);
        match newton
            .rate
            .update(newton.iterations, self.nit, dyno, self.fnewt, theta, faccon)
        {
            Rate::Going => Ok(self.ctl.faccon * dyno <= self.fnewt),
            Rate::Slow { factor } => Err(Attempt::NewtonSlow { factor }),
            Rate::Diverging => Err(Attempt::Failed(Failure::Newton)),
        }
    }

    /// `ytmp = x + z`, the point of a stage with increment `z`.
    pub fn stage_point(&mut self, z: &DVector<f64>) {
        add(self.ytmp.as_mut_slice(), self.x.as_slice(), z.as_slice());
    }

    /// `f(t + c h, ytmp)` into `out` (counted), after [`Core::stage_point`].
    pub fn stage_rhs(&mut self, c: f64, h: f64, out: &mut DVector<f64>) -> Result<(), Failure> {
        self.stats.rhs_evaluations += 1;
        self.system
            .rhs(self.t + c * h, &self.ytmp, out)
            .map_err(Failure::Rhs)
    }

    /// The embedded error estimate `(γ/h − J)⁻¹ (f0 + combination)` with the combination
    /// `Σ e_i z_i / h` in `ftmp` and `f0 + combination` in `etmp`, refined by one more
    /// solve with f at the estimate after a rejection or on the first step (RADAU's
    /// ESTRAD). `factors` hold `γ/h − J`.
    pub fn error_estimate(&mut self, factors: &Factors) -> Result<f64, Failure> {
        factors.solve_real(self.etmp.as_mut_slice());
        let mut err = weighted_rms(&self.etmp, &self.scal, &self.error_weights).max(1e-10);
        if !err.is_finite() {
            return Err(Failure::NonFinite);
        }
        if err >= 1.0 && (self.ctl.first || self.ctl.reject) {
            add(
                self.ytmp.as_mut_slice(),
                self.x.as_slice(),
                self.etmp.as_slice(),
            );
            self.stats.rhs_evaluations += 1;
            if self.system.rhs(self.t, &self.ytmp, &mut self.gtmp).is_ok() {
                add(
                    self.etmp.as_mut_slice(),
                    self.gtmp.as_slice(),
                    self.ftmp.as_slice(),
                );
                factors.solve_real(self.etmp.as_mut_slice());
                let refined = weighted_rms(&self.etmp, &self.scal, &self.error_weights).max(1e-10);
                // A non-finite refinement keeps the (rejecting) first estimate.
                if refined.is_finite() {
                    err = refined;
                }
            }
        }
        Ok(err)
    }
}

/// The stage-count-specific part of a Radau IIA method.
pub trait Kernel: Sized {
    /// The nodes `c_i` (the last is 1).
    const NODES: &'static [f64];
    /// RADAU's tolerance transformation `rtol' = 0.1 rtol^e`: `e = (s + 1)/(2 s)`.
    const TOLERANCE_EXPONENT: f64;
    /// `1/(k + 1)` for the error estimate's order `k`: the step-size controller and the
    /// initial-step heuristic take this root of the error.
    const ERROR_EXPONENT: f64;
    /// `|R(iy)|²` of the method's stability function.
    fn amplification_squared(y: f64) -> f64;
    /// `err^ERROR_EXPONENT`.
    fn error_root(err: f64) -> f64;
    /// Storage for a system of dimension `n` with `m1` second-order components, the stage
    /// states at `x0`.
    fn new(n: usize, m1: usize, x0: &DVector<f64>) -> Self;
    /// Forms and factorises the iteration matrices for step `h` from `jac`; false if one
    /// is singular.
    fn factorize(&mut self, jac: &DMatrix<f64>, h: f64) -> bool;
    /// One attempt of step `h` from `core`'s point: starting values, simplified Newton
    /// iteration, error estimate (the factors for `h` are current).
    fn attempt<S: OdeSystem>(&mut self, core: &mut Core<S>, h: f64) -> Attempt;
    /// The last stage's increment `z_s` of a converged attempt (the new state is x + z_s).
    fn last_increment(&self) -> &DVector<f64>;
    /// Accepts the converged attempt from `x` (the step's start): stage states and the
    /// collocation polynomial's coefficients.
    fn commit(&mut self, x: &DVector<f64>);
    /// Every stage state set to `x` (a restart or an Euler snap).
    fn reset_stages(&mut self, x: &DVector<f64>);
    /// Stage state `i` of the last accepted step, `i` below the last (which is the state).
    fn stage_state(&self, i: usize) -> &DVector<f64>;
    /// Component `i` of the collocation polynomial at `s = (t − t_new)/h`, `x` the state.
    fn interpolate_component(&self, x: &DVector<f64>, s: f64, i: usize) -> f64;
    /// A bound of `|Σ w p_i(t) − Σ w x_i|` over the last step (pairs `(i, w)`).
    fn combination_reach(&self, weights: &[(usize, f64)]) -> f64;
}
