//! Stiff ODE integration: an adaptive Radau IIA method of order 5 (3 stages), after
//! E. Hairer and G. Wanner's RADAU5 (*Solving Ordinary Differential Equations II*,
//! section IV.8, and `radau5.f`), and its five-stage form of order 9 ([`Radau9`], RADAU's
//! NS = 5) for long runs that resolve lightly damped oscillations: it damps them by
//! `≈ 2.2e-9 (hω)¹⁰` per step where three stages damp by `(hω)⁶/7200`. Both are one solver,
//! [`RadauIIA`], with a different [`Scheme`] (the coefficients and the arithmetic of a
//! step; the step-size and Newton control, the Jacobians and the restarts are shared), and
//! implement [`Collocation`], the interface a simulation drives (steps, dense output and
//! its reach, stages, restarts).
//!
//! A crate of its own (nalgebra is its only dependency): linkdyn's mechanism runs use it,
//! and so can any stiff system. Van der Pol's oscillator at μ = 1000, the classic stiff
//! test, over its first relaxation:
//!
//! ```
//! use linkdyn_ode::{OdeSystem, Radau5, RadauOptions};
//! use nalgebra::DVector;
//!
//! struct VanDerPol(f64);
//! impl OdeSystem for VanDerPol {
//!     fn dimension(&self) -> usize {
//!         2
//!     }
//!     fn rhs(&mut self, _t: f64, x: &DVector<f64>, d: &mut DVector<f64>) -> Result<(), String> {
//!         d[0] = x[1];
//!         d[1] = self.0 * (1.0 - x[0] * x[0]) * x[1] - x[0];
//!         Ok(())
//!     }
//!     fn second_order(&self) -> usize {
//!         1 // x0' = x1 exactly: only the lower row is factorised
//!     }
//! }
//!
//! let options = RadauOptions { rtol: 1e-8, atol: 1e-8, ..RadauOptions::default() };
//! let x0 = DVector::from_vec(vec![2.0, 0.0]);
//! let mut solver = Radau5::new(VanDerPol(1000.0), 0.0, x0, options).unwrap();
//! while solver.t() < 500.0 {
//!     solver.step(500.0).unwrap();
//! }
//! // The slow branch: x0 creeps from 2 toward the fold at 1, far from it at t = 500.
//! let x = solver.state()[0];
//! assert!(x > 1.5 && x < 2.0, "{x}");
//! // A few hundred steps for a span of 500 / (1/μ) = 5e5 fast time constants.
//! assert!(solver.stats().accepted < 2_000, "{:?}", solver.stats());
//! ```
//!
//! # Why Radau IIA
//!
//! The flexible links of the mechanism add undamped (or very lightly damped) structural
//! modes whose frequencies are far above the rigid-body motion. Their eigenvalues lie on
//! or next to the imaginary axis, at |lambda| * h >> 1. BDF methods of order > 2 are not
//! A-stable: their stability regions miss a wedge around the imaginary axis, so they
//! either need tiny steps or amplify these modes. Radau IIA (s = 3) is
//!
//! * A-stable and L-stable (R(z) -> 0 as |z| -> infinity): unresolved high-frequency
//!   modes are damped out instead of ringing or blowing up;
//! * stiffly accurate (b_i = a_3i, the last stage is the new state), so there is no
//!   order reduction from the output formula on stiff components;
//! * of classical order 5 (stage order 3) with only two linear systems per Newton
//!   iteration (one real, one complex) of the size of the state, or of the size of its
//!   lower block for a second-order system `x' = (v, a(x, v, …))`
//!   ([`OdeSystem::second_order`]; RADAU5's M1 structure): the position rows of
//!   `c I − J` are eliminated, `(c I − J_ll − J_ly P/c) z_l = r_l + J_ly r_y/c`,
//!   `z_y = (r_y + P z_l)/c`.
//!
//! # The method
//!
//! For x' = f(t, x) and a step t_n -> t_n + h, the stages Y_i = x_n + Z_i solve
//!
//! ```text
//!     Z_i = h * sum_j a_ij f(t_n + c_j h, x_n + Z_j),   i = 1, 2, 3,
//!     x_{n+1} = Y_3 = x_n + Z_3,
//! ```
//!
//! with the Radau IIA tableau (s6 = sqrt(6)):
//!
//! ```text
//!  c_1 = (4 - s6)/10 | (88 - 7 s6)/360      (296 - 169 s6)/1800  (-2 + 3 s6)/225
//!  c_2 = (4 + s6)/10 | (296 + 169 s6)/1800  (88 + 7 s6)/360      (-2 - 3 s6)/225
//!  c_3 = 1           | (16 - s6)/36         (16 + s6)/36         1/9
//!  ------------------+-------------------------------------------------------------
//!                    | b = (16 - s6)/36     (16 + s6)/36         1/9   (= last row)
//! ```
//!
//! **Simplified Newton iteration.** With the Jacobian J ~ df/dx frozen at (t_n, x_n),
//! the iteration is written in the transformed variables W = (T^-1 (x) I) Z, where
//! T^-1 A^-1 T = [[gamma, 0, 0], [0, alpha, -beta], [0, beta, alpha]]
//! (gamma ~ 3.6378, alpha +- i beta ~ 2.6811 +- 3.0504 i are the eigenvalues of A^-1).
//! Each iteration evaluates F_i = f(t_n + c_i h, x_n + Z_i) and solves
//!
//! ```text
//!     (gamma/h I - J) dW_1 = (T^-1 F)_1 - gamma/h W_1
//!     ((alpha + i beta)/h I - J) (dW_2 + i dW_3)
//!                          = (T^-1 F)_2 + i (T^-1 F)_3 - (alpha + i beta)/h (W_2 + i W_3)
//!     W <- W + dW,   Z = (T (x) I) W
//! ```
//!
//! The complex system is factorised as a complex LU (measured faster than the equivalent
//! real 2n x 2n system, see `linalg.rs`). Starting values come from extrapolating the
//! collocation polynomial of the previous step (zero on the first step and after a
//! restart). The iteration stops when eta * ||dW|| <= kappa, eta = theta/(1 - theta),
//! theta = the observed contraction rate, kappa = FNEWT = max(10 u / rtol',
//! min(0.03, sqrt(rtol'))). It is aborted (h reduced) when theta >= 0.99, when the
//! predicted error after the remaining iterations is too large (then
//! h <- 0.8 q^(-1/(4 + NIT - 1 - k)) h, q = predicted/kappa), after NIT iterations, when
//! the right-hand side returns an error, or when a value becomes non-finite (h <- h/2).
//!
//! **Tolerances.** As RADAU5, the user's rtol is mapped to rtol' = 0.1 rtol^(2/3) (the
//! estimate is of order 4 while the method has order 5), and atol in the same way,
//! atol'_i = 0.1 atol^(2/3) s_i (s_i the component's natural scale; RADAU5 uses
//! rtol' atol / rtol, which equals this when atol = rtol but loosens a fixed atol as
//! rtol tightens). The weights are scal_i = atol'_i + rtol' |x_i|. Norms are RMS norms of v_i / scal_i.
//!
//! **Error estimate** (ESTRAD, identity mass matrix): with
//! d_1 = -(13 + 7 s6)/3, d_2 = (-13 + 7 s6)/3, d_3 = -1/3,
//!
//! ```text
//!     err = || (gamma/h I - J)^-1 [ f(t_n, x_n) + (d_1 Z_1 + d_2 Z_2 + d_3 Z_3)/h ] ||
//! ```
//!
//! (an embedded order-3 formula, filtered by the real matrix so that the estimate stays
//! bounded on stiff components). On the first step and after a rejection, if err >= 1,
//! it is refined once: e <- (gamma/h I - J)^-1 [ f(t_n, x_n + e) + (sum d_i Z_i)/h ].
//!
//! **Step-size control.** fac = min(0.9, 0.9 (1 + 2 NIT)/(k + 2 NIT)) (k = Newton
//! iterations used), quot = clamp(err^(1/4)/fac, 1/8, 5), h_new = h/quot. On accepted
//! steps the predictive (Gustafsson) controller also applies:
//! quot = max(quot, clamp((h_acc/h) (err^2/err_acc)^(1/4) / 0.9, 1/8, 5)), where h_acc,
//! err_acc = max(0.01, err) belong to the previous accepted step. The step is accepted
//! when err < 1. After a rejection h does not increase on the next accepted step; a
//! rejected first step is retried with h/10. If theta <= 0.001 and
//! 1 <= h_new/h <= 1.2, h is kept and the LU factors are reused; the Jacobian is reused
//! while theta <= 0.001 and recomputed after each accepted step otherwise. Steps never
//! pass the requested stop time and land on it exactly; h <= max_step.
//!
//! **Dense output.** After an accepted step the collocation polynomial (degree 3) through
//! x_n, Y_1, Y_2, Y_3 is stored in Newton form (RADAU5's CONTR5); with
//! s = (t - t_{n+1})/h in [-1, 0]:
//!
//! ```text
//!     u(t) = x_{n+1} + s (k_1 + (s - c_2 + 1) (k_2 + (s - c_1 + 1) k_3)),
//!     k_1 = (Z_2 - Z_3)/(c_2 - 1),  k_2 = ((Z_1 - Z_2)/(c_1 - c_2) - k_1)/(c_1 - 1),
//!     k_3 = k_2 - ((Z_1 - Z_2)/(c_1 - c_2) - Z_1/c_1)/c_2,
//! ```
//!
//! and u'(t) is its exact time derivative. The same polynomial, evaluated beyond the
//! step, gives the Newton starting values of the next step.

//! **Dense output caveat.** The collocation polynomial is exact to the method's order at
//! the step points only; inside a step it has the stage order 3. For stiff components that
//! follow a slow forcing (a structure loaded quasi-statically) the step-point values stay
//! accurate with very long steps while the interpolant does not: callers that sample
//! inside steps should bound the step (linkdyn's simulation does, see
//! `linkdyn::simulation::dense_output_step_bound`).

#![allow(clippy::needless_range_loop)] // index loops mirror the equations

mod control;
mod exponential;
mod jacobian;
mod kernel;
mod linalg;
mod options;
mod radau;
mod radau5;
mod radau9;

pub use exponential::{Etdrk4, OscillatorSystem};
pub use radau::{RadauIIA, Scheme};
pub use radau5::{radau_b, ThreeStages, RADAU_B, RADAU_C};
pub use radau9::{oscillation_amplification9_squared, FiveStages, RADAU9_C};

/// Radau IIA with three stages (order 5): Hairer and Wanner's RADAU5.
pub type Radau5<S> = RadauIIA<S, ThreeStages>;

/// Radau IIA with five stages (order 9): RADAU with NS = 5.
pub type Radau9<S> = RadauIIA<S, FiveStages>;

/// Amplitude factor `|R(i y)|` of one Radau IIA step on an undamped oscillation
/// `x'' = −ω² x` with `y = h ω`, where `R(z) = (1 + 2z/5 + z²/20) / (1 − 3z/5 + 3z²/20 − z³/60)`
/// is the method's stability function. `|R(iy)| < 1` for `y > 0` (numerical damping,
/// `≈ 1 − y⁶/7200` for small `y`) and `→ 0` as `y → ∞` (L-stability).
pub fn oscillation_amplification(y: f64) -> f64 {
    oscillation_amplification_squared(y).sqrt()
}

/// `ln |R(iy)|`, as [`oscillation_amplification`] but without the square root.
pub fn oscillation_log_amplification(y: f64) -> f64 {
    0.5 * oscillation_amplification_squared(y).ln()
}

/// `|R(iy)|²`, as [`oscillation_amplification`] without the square root.
pub fn oscillation_amplification_squared(y: f64) -> f64 {
    // Beyond y = 1e50 the polynomials overflow; |R(iy)| ≈ 3/y is 0 in f64 terms there.
    if y.abs() > 1e50 {
        return 9.0 / (y * y);
    }
    let y2 = y * y;
    let num = (1.0 - y2 / 20.0).powi(2) + (0.4 * y).powi(2);
    let den = (1.0 - 0.15 * y2).powi(2) + (y * y2 / 60.0 - 0.6 * y).powi(2);
    num / den
}

use nalgebra::{DMatrix, DVector};

/// A first-order system dx/dt = f(t, x).
pub trait OdeSystem {
    /// Length of the state vector.
    fn dimension(&self) -> usize;
    /// Evaluate f(t, x) into `dxdt`. Return Err(message) if the state is not admissible
    /// (e.g. the mechanism cannot assemble); the solver then reduces the step (treat like
    /// a Newton failure) and only reports an error if the step gets too small.
    fn rhs(&mut self, t: f64, x: &DVector<f64>, dxdt: &mut DVector<f64>) -> Result<(), String>;
    /// Second-order structure: the number `m1` of leading components that obey
    /// `dx_i/dt = x_{m1+i}` exactly (positions followed by their rates); 0 (the default)
    /// for none. The solver then factorises only the lower `n − m1` rows of its Newton
    /// matrices, and checks the identity on f(t0, x0).
    fn second_order(&self) -> usize {
        0
    }
    /// Components whose Jacobian columns change fast along the solution (a contact law's
    /// coordinates, say), while the others change slowly; empty (the default): all alike.
    /// Where Newton's method slows down, the solver then refreshes these columns only,
    /// and all of them when that did not restore the contraction (see [`crate::RadauIIA`]).
    /// Asked once, when the solver is built.
    fn fast_components(&self) -> Vec<usize> {
        Vec::new()
    }
    /// Optional analytic Jacobian df/dx at (t, x), `fx` = f(t, x). Fill all n x n entries
    /// of `jac` (it holds the previous Jacobian) and return true, or return false to let
    /// the solver use finite differences (the default).
    fn jacobian(
        &mut self,
        _t: f64,
        _x: &DVector<f64>,
        _fx: &DVector<f64>,
        _jac: &mut DMatrix<f64>,
    ) -> bool {
        false
    }
}

/// Options of [`RadauIIA`] ([`Radau5`], [`Radau9`]).
#[derive(Clone, Debug)]
pub struct RadauOptions {
    /// Relative tolerance as the user gives it (e.g. 1e-6); must be in (10 eps, 1).
    pub rtol: f64,
    /// Absolute tolerance, multiplied per component by `scale`; must be finite and >= 0.
    /// atol = 0 means pure relative control: the weight of a component that is exactly
    /// zero is then floored at the smallest normal f64, which forces tiny steps.
    pub atol: f64,
    /// Per-component natural scale s_i (default all 1): atol_i = atol * s_i. Also sets
    /// the size of the finite-difference perturbations of the Jacobian.
    pub scale: Option<DVector<f64>>,
    /// First step size; `None` selects it with the heuristic described at
    /// [`RadauIIA::step`].
    pub initial_step: Option<f64>,
    /// Upper bound of the step size (default infinity).
    pub max_step: f64,
    /// Maximum number of attempted steps, rejected ones included (default 1_000_000).
    pub max_steps: usize,
    /// Maximum number of simplified Newton iterations per step (default 7).
    pub max_newton_iterations: usize,
    /// Per-component weight w_i of the step-size error norm (default all 1):
    /// `err = rms(w_i e_i / scal_i)`. A weight of 0 leaves a component out of the error
    /// test (its accuracy must then come from elsewhere, e.g. a step bound); it still
    /// counts in the Newton convergence test. Must be finite and >= 0.
    pub error_weights: Option<DVector<f64>>,
    /// Newton contraction rate above which the Jacobian is recomputed after an accepted
    /// step (RADAU5's THET, default 0.001). Hairer and Wanner advise raising it (e.g. to
    /// 0.1) when a Jacobian is expensive relative to a step; must be in [0, 1).
    pub jacobian_reuse: f64,
    /// Refresh only the system's fast components ([`OdeSystem::fast_components`]) where
    /// Newton's method slows down, the whole Jacobian only where that did not restore the
    /// contraction (default true); false makes every refresh whole.
    pub partial_jacobians: bool,
}

impl Default for RadauOptions {
    fn default() -> Self {
        Self {
            rtol: 1e-6,
            atol: 1e-6,
            scale: None,
            initial_step: None,
            max_step: f64::INFINITY,
            max_steps: 1_000_000,
            max_newton_iterations: 7,
            error_weights: None,
            jacobian_reuse: 0.001,
            partial_jacobians: true,
        }
    }
}

/// Work counters of [`RadauIIA`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SolverStats {
    /// Attempted steps (`accepted + rejected`).
    pub steps: usize,
    /// Accepted steps.
    pub accepted: usize,
    /// Failed attempts of any kind: error test, Newton divergence or slow convergence,
    /// right-hand-side failure, non-finite values, singular iteration matrix.
    pub rejected: usize,
    /// Calls of [`OdeSystem::rhs`], including those of the finite-difference Jacobian and
    /// of the initial-step heuristic, and failed calls.
    pub rhs_evaluations: usize,
    /// Jacobians formed (analytic or by finite differences), partial ones included.
    pub jacobian_evaluations: usize,
    /// Of those, the partial refreshes of the fast columns only
    /// ([`OdeSystem::fast_components`]).
    pub partial_jacobians: usize,
    /// LU decompositions of the iteration matrices (each counts the real and the complex
    /// factorisation together, as RADAU5's NDEC).
    pub lu_decompositions: usize,
}

/// Failures of [`RadauIIA`].
#[derive(Clone, Debug, PartialEq)]
pub enum SolverError {
    /// The step size fell below 10 u |t| (u the unit roundoff) at time `t`.
    StepSizeTooSmall { t: f64, h: f64 },
    /// `max_steps` attempted steps were used up at time `t`.
    TooManySteps { t: f64, max_steps: usize },
    /// The right-hand side failed at the initial point, or repeatedly until the step size
    /// became too small (`message` is the system's message).
    RhsFailure { t: f64, message: String },
    /// The state, its derivative or the Jacobian is NaN or infinite at time `t`.
    NonFiniteState { t: f64 },
    /// An option or argument is invalid; the message names it, its value and the rule.
    InvalidOptions(String),
}

impl SolverError {
    /// The time of the failure (none for invalid options).
    pub fn time(&self) -> Option<f64> {
        match self {
            SolverError::StepSizeTooSmall { t, .. }
            | SolverError::TooManySteps { t, .. }
            | SolverError::RhsFailure { t, .. }
            | SolverError::NonFiniteState { t } => Some(*t),
            SolverError::InvalidOptions(_) => None,
        }
    }
}

impl std::fmt::Display for SolverError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SolverError::StepSizeTooSmall { t, h } => write!(
                f,
                "step size too small at t = {}: h = {h:e} (the tolerance cannot be met or \
                 the solution is singular there)",
                Time(*t)
            ),
            SolverError::TooManySteps { t, max_steps } => write!(
                f,
                "maximum number of steps ({max_steps}) reached at t = {}",
                Time(*t)
            ),
            SolverError::RhsFailure { t, message } => {
                write!(
                    f,
                    "right-hand side evaluation failed at t = {}: {message}",
                    Time(*t)
                )
            }
            SolverError::NonFiniteState { t } => write!(
                f,
                "non-finite (NaN or infinite) state, derivative or Jacobian at t = {}",
                Time(*t)
            ),
            SolverError::InvalidOptions(message) => write!(f, "invalid solver input: {message}"),
        }
    }
}

impl std::error::Error for SolverError {}

/// A time in seconds as messages print it: fixed point with six decimals, or three
/// significant digits in scientific notation below 1 ms (never 100 zeros).
pub struct Time(pub f64);

impl std::fmt::Display for Time {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let t = self.0;
        if t == 0.0 || (1e-3..1e9).contains(&t.abs()) {
            write!(f, "{t:.6} s")
        } else {
            write!(f, "{t:.3e} s")
        }
    }
}

/// A Radau IIA method as a simulation drives it: steps, the collocation polynomial of the
/// last step (dense output, and bounds of its reach for event location), its stages (for
/// quadratures through the stage values) and restarts after discontinuities. Implemented
/// by [`Radau5`] (three stages, order 5) and [`Radau9`] (five stages, order 9).
pub trait Collocation<S: OdeSystem> {
    /// The nodes `c_i` of the stages (the last is 1).
    const NODES: &'static [f64];
    /// `|R(iy)|²`: one step's amplification of an undamped oscillation, `y = h ω`.
    fn amplification_squared(y: f64) -> f64;
    /// One accepted step that does not pass `t_stop`; the new time.
    fn step(&mut self, t_stop: f64) -> Result<f64, SolverError>;
    /// Start of the last accepted step.
    fn t_previous(&self) -> f64;
    /// Current state.
    fn state(&self) -> &DVector<f64>;
    /// f(t, x) at the current state.
    fn derivative(&self) -> &DVector<f64>;
    /// Counters.
    fn stats(&self) -> SolverStats;
    /// The system.
    fn system(&self) -> &S;
    /// The system, mutably.
    fn system_mut(&mut self) -> &mut S;
    /// Dense output on the last step.
    fn interpolate(&self, t: f64, out: &mut DVector<f64>);
    /// One component of the dense output.
    fn interpolate_component(&self, t: f64, i: usize) -> f64;
    /// A bound of `|Σ w p_i(t) − Σ w x_i|` over the last step (pairs `(i, w)`).
    fn combination_reach(&self, weights: &[(usize, f64)]) -> f64;
    /// [`Collocation::combination_reach`] of one component.
    fn component_reach(&self, i: usize) -> f64 {
        self.combination_reach(&[(i, 1.0)])
    }
    /// Restart from `x` at `t` (the next step `h`, or the initial-step heuristic).
    fn restart(&mut self, t: f64, x: DVector<f64>, h: Option<f64>) -> Result<(), SolverError>;
    /// Stage `i` of the last accepted step: its time and state.
    fn stage(&self, i: usize) -> (f64, &DVector<f64>);
}

impl<S: OdeSystem, M: Scheme> Collocation<S> for RadauIIA<S, M> {
    const NODES: &'static [f64] = M::NODES;
    fn amplification_squared(y: f64) -> f64 {
        M::amplification_squared(y)
    }
    fn step(&mut self, t_stop: f64) -> Result<f64, SolverError> {
        RadauIIA::step(self, t_stop)
    }
    fn t_previous(&self) -> f64 {
        RadauIIA::t_previous(self)
    }
    fn state(&self) -> &DVector<f64> {
        RadauIIA::state(self)
    }
    fn derivative(&self) -> &DVector<f64> {
        RadauIIA::derivative(self)
    }
    fn stats(&self) -> SolverStats {
        RadauIIA::stats(self)
    }
    fn system(&self) -> &S {
        RadauIIA::system(self)
    }
    fn system_mut(&mut self) -> &mut S {
        RadauIIA::system_mut(self)
    }
    fn interpolate(&self, t: f64, out: &mut DVector<f64>) {
        RadauIIA::interpolate(self, t, out)
    }
    fn interpolate_component(&self, t: f64, i: usize) -> f64 {
        RadauIIA::interpolate_component(self, t, i)
    }
    fn combination_reach(&self, weights: &[(usize, f64)]) -> f64 {
        RadauIIA::combination_reach(self, weights)
    }
    fn restart(&mut self, t: f64, x: DVector<f64>, h: Option<f64>) -> Result<(), SolverError> {
        RadauIIA::restart(self, t, x, h)
    }
    fn stage(&self, i: usize) -> (f64, &DVector<f64>) {
        RadauIIA::stage(self, i)
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn oscillation_amplification_is_the_stability_function_on_the_imaginary_axis() {
        use super::oscillation_amplification as a;
        assert!((a(0.0) - 1.0).abs() < 1e-15);
        // Small steps: 1 − y⁶/7200 to leading order.
        let y: f64 = 0.3;
        assert!(((1.0 - a(y)) / (y.powi(6) / 7200.0) - 1.0).abs() < 0.05);
        // Damping grows with y and the method is L-stable.
        assert!(a(1.0) < a(0.5) && a(3.0) < a(1.0) && a(1e4) < 1e-3);
        // Against an explicit complex evaluation of R(iy) at y = 2.
        let (zr, zi) = (0.0f64, 2.0f64);
        let num = (
            1.0 + 0.4 * zr + (zr * zr - zi * zi) / 20.0,
            0.4 * zi + 2.0 * zr * zi / 20.0,
        );
        let z3 = (
            zr * (zr * zr - 3.0 * zi * zi),
            zi * (3.0 * zr * zr - zi * zi),
        );
        let den = (
            1.0 - 0.6 * zr + 0.15 * (zr * zr - zi * zi) - z3.0 / 60.0,
            -0.6 * zi + 0.3 * zr * zi - z3.1 / 60.0,
        );
        let expected = (num.0.hypot(num.1)) / (den.0.hypot(den.1));
        assert!((a(2.0) - expected).abs() < 1e-14);
        assert!((super::oscillation_log_amplification(2.0) - expected.ln()).abs() < 1e-14);
        // Far beyond the polynomials' range: the asymptote 3/y, never NaN.
        assert!((a(1e60) - 3e-60).abs() < 1e-72 && a(1e200) == 0.0);
    }

    use super::*;

    #[test]
    fn default_options_are_as_documented() {
        let o = RadauOptions::default();
        assert_eq!(o.rtol, 1e-6);
        assert_eq!(o.atol, 1e-6);
        assert!(o.scale.is_none() && o.initial_step.is_none());
        assert_eq!(o.max_step, f64::INFINITY);
        assert_eq!(o.max_steps, 1_000_000);
        assert_eq!(o.max_newton_iterations, 7);
        assert!(o.error_weights.is_none());
        assert_eq!(o.jacobian_reuse, 0.001);
    }

    #[test]
    fn error_messages_state_time_and_reason() {
        let e = SolverError::StepSizeTooSmall { t: 0.25, h: 1e-17 };
        let s = e.to_string();
        assert!(s.contains("t = 0.25") && s.contains("too small"), "{s}");
        let e = SolverError::TooManySteps {
            t: 3.5,
            max_steps: 10,
        };
        let s = e.to_string();
        assert!(s.contains("t = 3.5") && s.contains("10"), "{s}");
        let e = SolverError::RhsFailure {
            t: 0.5,
            message: "cannot assemble".into(),
        };
        let s = e.to_string();
        assert!(
            s.contains("t = 0.5") && s.contains("cannot assemble"),
            "{s}"
        );
        let e = SolverError::NonFiniteState { t: 2.0 };
        assert!(e.to_string().contains("t = 2"));
        let e = SolverError::InvalidOptions("rtol = -1: must be > 0".into());
        assert!(e.to_string().contains("rtol = -1"));
        // It is a std error.
        let _: &dyn std::error::Error = &e;
    }
}
