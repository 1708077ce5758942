//! Radau IIA integrators: the solver [`RadauIIA`] that RADAU's step-size and Newton
//! control, Jacobians, restarts and dense output make the same for every stage count, and
//! the pieces both stage counts share (the control state, the Newton rate, the
//! finite-difference Jacobian, the initial step, the factorisations). The coefficients and
//! the arithmetic of a step are the scheme's: `radau5.rs` (three stages, order 5),
//! `radau9.rs` (five stages, order 9). See the crate documentation for the method.
//!
//! Linear algebra: the two iteration matrices are factorised with a small in-place dense
//! LU with partial pivoting (LINPACK's DGEFA/DGESL, column-major), real for
//! gamma/h I - J and complex for (alpha + i beta)/h I - J, so that the step loop does not
//! allocate. The complex matrix is stored split (real and imaginary parts in separate
//! arrays, as Hairer's DECC), which vectorises better than interleaved
//! `nalgebra::Complex<f64>`. Measured for n = 20 (test `bench_complex_vs_real_2n`, release
//! build, 2-vCPU AMD EPYC VM): factor / solve 3.4 / 0.54 us for the split complex LU,
//! 5.2 / 0.75 us interleaved `Complex<f64>`, 10.6 / 0.97 us for the equivalent real
//! 2n x 2n system `[[alpha/h I - J, -beta/h I], [beta/h I, alpha/h I - J]]`, 6.5 us for
//! nalgebra's (allocating) complex `lu()` + solve. The split complex LU is kept.

use std::ops::{AddAssign, Div, Mul, Neg};

#[cfg(test)]
use nalgebra::Complex;
use nalgebra::{DMatrix, DVector};

use super::kernel::{Attempt, Core, Failure, Kernel};
use super::radau5::ThreeStages;
use super::radau9::FiveStages;
use super::{OdeSystem, RadauOptions, SolverError, SolverStats};

/// Unit roundoff as RADAU5's UROUND.
pub(super) const UROUND: f64 = f64::EPSILON;
/// Safety factor of the step-size controller.
pub(super) const SAFE: f64 = 0.9;
/// Bounds of quot = h/h_new: 1/8 <= quot <= 5, i.e. 0.2 <= h_new/h <= 8.
pub(super) const FACR: f64 = 1.0 / 8.0;
pub(super) const FACL: f64 = 5.0;
/// Jacobian reuse threshold on the Newton contraction rate (RADAU5's THET).
pub(super) const THET: f64 = 0.001;
/// Keep h (and the LU) when QUOT1 <= h_new/h <= QUOT2.
const QUOT1: f64 = 1.0;
const QUOT2: f64 = 1.2;

pub(super) fn invalid(msg: String) -> SolverError {
    SolverError::InvalidOptions(msg)
}

/// Checks the options for a system of dimension `n`.
pub(super) fn validate_options(o: &RadauOptions, n: usize) -> Result<(), SolverError> {
    if n == 0 {
        return Err(invalid("system dimension = 0: must be >= 1".into()));
    }
    if !(o.rtol > 10.0 * UROUND && o.rtol < 1.0) {
        return Err(invalid(format!(
            "rtol = {}: must be > 10*f64::EPSILON ({:e}) and < 1",
            o.rtol,
            10.0 * UROUND
        )));
    }
    if !(o.atol >= 0.0 && o.atol.is_finite()) {
        return Err(invalid(format!(
            "atol = {}: must be finite and >= 0",
            o.atol
        )));
    }
    if let Some(s) = &o.scale {
        check_components("scale", s, n, |v| v > 0.0, "must be finite and > 0")?;
    }
    if let Some(w) = &o.error_weights {
        check_components(
            "error_weights",
            w,
            n,
            |v| v >= 0.0,
            "must be finite and >= 0",
        )?;
    }
    if let Some(h) = o.initial_step {
        if !(h > 0.0 && h.is_finite()) {
            return Err(invalid(format!(
                "initial_step = {h}: must be finite and > 0"
            )));
        }
    }
    if o.max_step.is_nan() || o.max_step <= 0.0 {
        return Err(invalid(format!(
            "max_step = {}: must be > 0 (infinity allowed)",
            o.max_step
        )));
    }
    if o.max_steps == 0 {
        return Err(invalid("max_steps = 0: must be >= 1".into()));
    }
    if !(0.0..1.0).contains(&o.jacobian_reuse) {
        return Err(invalid(format!(
            "jacobian_reuse = {}: must be >= 0 and < 1",
            o.jacobian_reuse
        )));
    }
    if o.max_newton_iterations == 0 {
        return Err(invalid("max_newton_iterations = 0: must be >= 1".into()));
    }
    Ok(())
}

/// A per-component option: of length `n`, every entry finite and satisfying `ok`.
fn check_components(
    name: &str,
    v: &DVector<f64>,
    n: usize,
    ok: impl Fn(f64) -> bool,
    rule: &str,
) -> Result<(), SolverError> {
    if v.len() != n {
        return Err(invalid(format!(
            "{name} has length {}: must equal the system dimension {n}",
            v.len()
        )));
    }
    match v
        .iter()
        .enumerate()
        .find(|(_, x)| !(x.is_finite() && ok(**x)))
    {
        Some((i, x)) => Err(invalid(format!("{name}[{i}] = {x}: {rule}"))),
        None => Ok(()),
    }
}

pub(super) fn check_state(
    t: f64,
    x: &DVector<f64>,
    n: usize,
    name: &str,
) -> Result<(), SolverError> {
    if !t.is_finite() {
        return Err(invalid(format!("t = {t}: must be finite")));
    }
    if x.len() != n {
        return Err(invalid(format!(
            "{name} has length {}: must equal the system dimension {n}",
            x.len()
        )));
    }
    if !all_finite(x.as_slice()) {
        return Err(SolverError::NonFiniteState { t });
    }
    Ok(())
}

pub(super) fn all_finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}

/// out = a + b.
pub(super) fn add(out: &mut [f64], a: &[f64], b: &[f64]) {
    for ((o, &a), &b) in out.iter_mut().zip(a).zip(b) {
        *o = a + b;
    }
}

/// RMS norm of v_i / scal_i.
pub(super) fn rms(v: &DVector<f64>, scal: &DVector<f64>) -> f64 {
    let sum: f64 = v
        .iter()
        .zip(scal.iter())
        .map(|(a, s)| (a / s) * (a / s))
        .sum();
    (sum / v.len() as f64).sqrt()
}

/// RMS norm of w_i v_i / scal_i.
pub(super) fn weighted_rms(v: &DVector<f64>, scal: &DVector<f64>, w: &DVector<f64>) -> f64 {
    let sum: f64 = v
        .iter()
        .zip(scal.iter())
        .zip(w.iter())
        .map(|((a, s), w)| (w * a / s) * (w * a / s))
        .sum();
    (sum / v.len() as f64).sqrt()
}

/// Hairer's HINIT (documented at [`Radau5::step`]) for an error estimate of order
/// `1/exponent − 1`, from (t, x) with f(t, x) = f0 and the error scales `scal`.
pub(super) struct InitialStep<'a> {
    pub(super) t: f64,
    pub(super) x: &'a DVector<f64>,
    pub(super) f0: &'a DVector<f64>,
    pub(super) scal: &'a DVector<f64>,
    pub(super) max_step: f64,
    pub(super) exponent: f64,
}

impl InitialStep<'_> {
    /// The first step toward `t_stop` (one trial evaluation of f into `ftmp`).
    pub(super) fn size<S: OdeSystem>(
        &mut self,
        system: &mut S,
        t_stop: f64,
        ytmp: &mut DVector<f64>,
        ftmp: &mut DVector<f64>,
        stats: &mut SolverStats,
    ) -> f64 {
        let n = self.x.len();
        let span = t_stop - self.t;
        let hmax = self.max_step.min(span);
        let d0 = rms(self.x, self.scal);
        let d1 = rms(self.f0, self.scal);
        let mut h0 = if d0 < 1e-10 || d1 < 1e-10 {
            1e-6 * span
        } else {
            0.01 * d0 / d1
        };
        h0 = h0.min(hmax);
        for i in 0..n {
            ytmp[i] = self.x[i] + h0 * self.f0[i];
        }
        stats.rhs_evaluations += 1;
        let ok = system.rhs(self.t + h0, ytmp, ftmp).is_ok() && all_finite(ftmp.as_slice());
        let h = if ok {
            let mut sum = 0.0;
            for i in 0..n {
                let d = (ftmp[i] - self.f0[i]) / self.scal[i];
                sum += d * d;
            }
            let d2 = (sum / n as f64).sqrt() / h0;
            let dm = d1.max(d2);
            let h1 = if dm <= 1e-15 {
                (1e-6 * span).max(h0 * 1e-3)
            } else {
                (0.01 / dm).powf(self.exponent)
            };
            (100.0 * h0).min(h1).min(hmax)
        } else {
            h0
        };
        if h.is_finite() && h > 0.0 {
            h
        } else {
            (1e-6 * span).min(hmax)
        }
    }
}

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

/// The step-size and Newton control of a Radau IIA solver (RADAU's), the same for every
/// number of stages.
#[derive(Clone, Debug)]
pub struct Control {
    /// Step size to try next (controller proposal, before max_step and t_stop).
    pub(super) h: f64,
    /// Last accepted step size (0 before any step).
    pub(super) h_old: f64,
    /// Gustafsson controller history.
    pub(super) h_acc: f64,
    pub(super) err_acc: f64,
    pub(super) accepted_since_restart: usize,
    /// No step accepted since the start / the last restart.
    pub(super) first: bool,
    /// A rejection happened since the last accepted step.
    pub(super) reject: bool,
    pub(super) faccon: f64,
    pub(super) theta: f64,
    pub(super) need_jac: bool,
    /// The Jacobian was evaluated at the current (t, x) (RADAU5's CALJAC).
    pub(super) jac_current: bool,
    /// h of the current LU factors (NaN: none).
    pub(super) lu_h: f64,
    /// A collocation polynomial of an accepted step is stored.
    pub(super) has_poly: bool,
}

impl Control {
    /// The control at a start or a restart, with `h` to try first (NaN: to be chosen).
    pub(super) fn new(h: f64) -> Self {
        Control {
            h,
            h_old: 0.0,
            h_acc: 0.0,
            err_acc: 1e-2,
            accepted_since_restart: 0,
            first: true,
            reject: false,
            faccon: 1.0,
            theta: THET,
            need_jac: true,
            jac_current: false,
            lu_h: f64::NAN,
            has_poly: false,
        }
    }
}

/// Where a finite-difference Jacobian is formed: (t, x) with f(t, x) = f0 and the
/// components' natural scales.
pub(super) struct DifferencePoint<'a> {
    pub(super) t: f64,
    pub(super) x: &'a DVector<f64>,
    pub(super) f0: &'a DVector<f64>,
    pub(super) scale: &'a DVector<f64>,
}

impl DifferencePoint<'_> {
    /// Columns `columns` of the Jacobian by forward differences (documented at
    /// [`Radau5`]'s `compute_jacobian`), the backward one where f fails forward.
    pub(super) fn columns<S: OdeSystem>(
        &self,
        system: &mut S,
        columns: &[usize],
        jac: &mut DMatrix<f64>,
        ytmp: &mut DVector<f64>,
        gtmp: &mut DVector<f64>,
        stats: &mut SolverStats,
    ) -> Result<(), SolverError> {
        let n = self.x.len();
        ytmp.copy_from(self.x);
        for &j in columns {
            let xj = self.x[j];
            let s = self.scale[j];
            let r = xj.abs() / s;
            let delta = s * (UROUND * r.max(1e-5) * r.max(1.0)).sqrt();
            let mut column_ok = false;
            let mut message = String::new();
            for sign in [1.0, -1.0] {
                let xp = xj + sign * delta;
                let d = xp - xj; // the increment actually represented
                ytmp[j] = xp;
                stats.rhs_evaluations += 1;
                match system.rhs(self.t, ytmp, gtmp) {
                    Ok(()) if all_finite(gtmp.as_slice()) => {
                        for i in 0..n {
                            jac[(i, j)] = (gtmp[i] - self.f0[i]) / d;
                        }
                        column_ok = true;
                        break;
                    }
                    Ok(()) => message = "non-finite derivative".into(),
                    Err(m) => message = m,
                }
            }
            ytmp[j] = xj;
            if !column_ok {
                return Err(SolverError::RhsFailure {
                    t: self.t,
                    message: format!(
                        "{message} (finite-difference Jacobian, column {j}, \
                         perturbation {delta:e})"
                    ),
                });
            }
        }
        Ok(())
    }
}

/// The state of a simplified Newton iteration across its iterations: the last residual
/// norm and rate ratio (RADAU's DYNOLD and THQOLD).
#[derive(Default)]
pub(super) struct NewtonRate {
    dynold: f64,
    thqold: f64,
}

/// What a Newton iteration's rate says.
pub(super) enum Rate {
    /// Go on iterating.
    Going,
    /// Predicted not to converge in time: retry with h · factor.
    Slow { factor: f64 },
    /// Diverging.
    Diverging,
}

impl NewtonRate {
    /// After iteration `newt` (of at most `nit`) with residual norm `dyno`: the rate θ
    /// and the contraction factor (`theta`, `faccon`), and whether to go on (RADAU's
    /// convergence test, `fnewt` its tolerance).
    pub(super) fn update(
        &mut self,
        newt: usize,
        nit: usize,
        dyno: f64,
        fnewt: f64,
        theta: &mut f64,
        faccon: &mut f64,
    ) -> Rate {
        if newt > 1 && newt < nit {
            let thq = dyno / self.dynold;
            *theta = if newt == 2 {
                thq
            } else {
                (thq * self.thqold).sqrt()
            };
            self.thqold = thq;
            if *theta < 0.99 {
                *faccon = *theta / (1.0 - *theta);
                let remaining = (nit - 1 - newt) as i32;
                let dyth = *faccon * dyno * theta.powi(remaining) / fnewt;
                if dyth >= 1.0 {
                    let qnewt = dyth.clamp(1e-4, 20.0);
                    let factor = 0.8 * qnewt.powf(-1.0 / (4.0 + remaining as f64));
                    return Rate::Slow { factor };
                }
            } else {
                return Rate::Diverging;
            }
        }
        self.dynold = dyno.max(UROUND);
        Rate::Going
    }
}

/// The step-size controller's quotient `h/h_new` from the error's root `err_root`
/// (err^(1/(order of the estimate + 1))) after `newt` of at most `nit` Newton iterations.
pub(super) fn step_quotient(err_root: f64, newt: usize, nit: usize) -> f64 {
    let nit = nit as f64;
    let fac = SAFE.min(SAFE * (1.0 + 2.0 * nit) / (newt as f64 + 2.0 * nit));
    (err_root / fac).clamp(FACR, FACL)
}

/// Gustafsson's predictive quotient from the last accepted step `h_acc` and the root of
/// `err² / err_acc`.
pub(super) fn gustafsson_quotient(h_acc: f64, h: f64, ratio_root: f64) -> f64 {
    ((h_acc / h) * ratio_root / SAFE).clamp(FACR, FACL)
}

/// The step after an accepted one of size `h` whose proposal was `h_new` (already bounded
/// by max_step): `h` kept (with its Jacobian and LU factors) where Newton's method
/// converged fast and the proposal is within [1, 1.2] h, else `h_new` (at most `h` after
/// a rejection).
pub(super) fn next_step(h: f64, h_new: f64, rejected: bool, theta: f64) -> f64 {
    let h_new = if rejected { h_new.min(h) } else { h_new };
    let qt = h_new / h;
    if theta <= THET && (QUOT1..=QUOT2).contains(&qt) {
        h
    } else {
        h_new
    }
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
                self.compute_jacobian()?;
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

    /// Forms the Jacobian at (t, x): analytic if the system provides it, else by forward
    /// differences. Column j is perturbed by
    ///     delta_j = s_j * sqrt(u * max(1e-5, |x_j|/s_j) * max(1, |x_j|/s_j)),
    /// u = f64::EPSILON, s_j the component's natural scale: RADAU5's
    /// sqrt(u * max(1e-5, |x_j|)) in units of s_j for |x_j| <= s_j, and the usual
    /// sqrt(u) |x_j| for larger values. If f fails at x + delta_j e_j, the backward
    /// difference is used.
    fn compute_jacobian(&mut self) -> Result<(), SolverError> {
        let core = &mut self.core;
        core.stats.jacobian_evaluations += 1;
        // A partial refresh (the fast columns only) where a whole Jacobian exists and the
        // last refresh was not a partial one that Newton outran at once: made here, or
        // followed by fewer than two accepted steps.
        let partial = !core.fast.is_empty()
            && core.jac_whole
            && !(core.partial_last && core.accepted_since_jac < 2);
        let analytic = !partial
            && core
                .system
                .jacobian(core.t, &core.x, &core.f0, &mut core.jac);
        if !analytic {
            let columns = if partial {
                std::mem::take(&mut core.fast)
            } else {
                (0..core.n).collect()
            };
            let result = Self::difference_columns(core, &columns);
            if partial {
                core.fast = columns;
            }
            result?;
        }
        if !all_finite(core.jac.as_slice()) {
            return Err(SolverError::NonFiniteState { t: core.t });
        }
        if partial {
            core.stats.partial_jacobians += 1;
        } else {
            core.jac_whole = true;
        }
        core.ctl.need_jac = false;
        core.ctl.jac_current = !partial;
        core.partial_current = partial;
        core.partial_last = partial;
        core.accepted_since_jac = 0;
        core.ctl.lu_h = f64::NAN;
        Ok(())
    }

    /// Finite-difference columns `columns` of the Jacobian at (t, x).
    fn difference_columns(core: &mut Core<S>, columns: &[usize]) -> Result<(), SolverError> {
        let at = DifferencePoint {
            t: core.t,
            x: &core.x,
            f0: &core.f0,
            scale: &core.scale,
        };
        at.columns(
            &mut core.system,
            columns,
            &mut core.jac,
            &mut core.ytmp,
            &mut core.gtmp,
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

/// The LU factors of the two Newton matrices `E1 = γ I − J` (real, γ = GAMMA/h) and
/// `E2 = (α + iβ) I − J` (complex).
///
/// For a second-order system (the first `m1` components obey `x_i' = x_{m1+i}`,
/// [`OdeSystem::second_order`]) the top `m1` rows of J are `[0 | I 0]` and each system
/// `(c I − J) z = r` (c = γ or α + iβ) reduces to its lower `m = n − m1` rows (RADAU5's
/// M1 structure): with `z = (z_y, z_l)`, `r = (r_y, r_l)`, `J_ly`, `J_ll` the lower
/// blocks of J and `P z_l` the first `m1` entries of `z_l`,
///
/// ```text
/// (c I − J_ll − J_ly P / c) z_l = r_l + J_ly r_y / c,    z_y = (r_y + P z_l) / c,
/// ```
///
/// so the factorised matrices are m × m instead of n × n (a quarter of the storage, an
/// eighth of the factorisation work, about a third of a solve's).
#[derive(Clone, Debug)]
pub struct Factors {
    n: usize,
    m1: usize,
    /// `c` of E1, and `(α, β)` of E2, of the current factors.
    gamma: f64,
    alpha: f64,
    beta: f64,
    e1: Vec<f64>,
    piv1: Vec<usize>,
    e2r: Vec<f64>,
    e2i: Vec<f64>,
    piv2: Vec<usize>,
    /// `J_ly` (m × m1, column-major) of the current factors.
    jly: Vec<f64>,
}

impl Factors {
    pub(super) fn new(n: usize, m1: usize) -> Self {
        let m = n - m1;
        Factors {
            n,
            m1,
            gamma: f64::NAN,
            alpha: f64::NAN,
            beta: f64::NAN,
            e1: vec![0.0; m * m],
            piv1: vec![0; m],
            e2r: vec![0.0; m * m],
            e2i: vec![0.0; m * m],
            piv2: vec![0; m],
            jly: vec![0.0; m * m1],
        }
    }

    /// Forms and factorises E1 = γ I − J and E2 = (α + iβ) I − J.
    pub(super) fn factorize(
        &mut self,
        jac: &DMatrix<f64>,
        gamma: f64,
        alpha: f64,
        beta: f64,
    ) -> bool {
        let (n, m1) = (self.n, self.m1);
        let m = n - m1;
        self.gamma = gamma;
        for j in 0..m {
            for i in 0..m {
                self.e1[j * m + i] = -jac[(m1 + i, m1 + j)];
            }
        }
        for j in 0..m1 {
            for i in 0..m {
                // − J_ly / c in the first m1 columns.
                self.e1[j * m + i] -= jac[(m1 + i, j)] / gamma;
            }
        }
        for i in 0..m {
            self.e1[i * m + i] += gamma;
        }
        lu_factor(m, &mut self.e1, &mut self.piv1) && self.factorize_complex(jac, alpha, beta)
    }

    /// Forms and factorises E2 = (α + iβ) I − J alone (E1 is left as it was; a five-stage
    /// method's second complex pair).
    pub(super) fn factorize_complex(&mut self, jac: &DMatrix<f64>, alpha: f64, beta: f64) -> bool {
        let (n, m1) = (self.n, self.m1);
        let m = n - m1;
        (self.alpha, self.beta) = (alpha, beta);
        let norm = alpha * alpha + beta * beta;
        let (inv_r, inv_i) = (alpha / norm, -beta / norm);
        for j in 0..m {
            for i in 0..m {
                self.e2r[j * m + i] = -jac[(m1 + i, m1 + j)];
                self.e2i[j * m + i] = 0.0;
            }
        }
        for j in 0..m1 {
            for i in 0..m {
                let jly = jac[(m1 + i, j)];
                self.jly[j * m + i] = jly;
                self.e2r[j * m + i] -= jly * inv_r;
                self.e2i[j * m + i] -= jly * inv_i;
            }
        }
        for i in 0..m {
            let d = i * m + i;
            self.e2r[d] += alpha;
            self.e2i[d] += beta;
        }
        lu_factor_split(m, &mut self.e2r, &mut self.e2i, &mut self.piv2)
    }

    /// Solves `E1 z = b` in place (b of length n).
    pub(super) fn solve_real(&self, b: &mut [f64]) {
        let (m1, m) = (self.m1, self.n - self.m1);
        let (ry, rl) = b.split_at_mut(m1);
        for (j, &y) in ry.iter().enumerate() {
            let t = y / self.gamma;
            for (v, &a) in rl.iter_mut().zip(&self.jly[j * m..(j + 1) * m]) {
                *v += a * t;
            }
        }
        lu_solve(m, &self.e1, &self.piv1, rl);
        for (y, &z) in ry.iter_mut().zip(rl.iter()) {
            *y = (*y + z) / self.gamma;
        }
    }

    /// Solves `E2 z = b` in place, b = br + i bi (each of length n).
    pub(super) fn solve_complex(&self, br: &mut [f64], bi: &mut [f64]) {
        let (m1, m) = (self.m1, self.n - self.m1);
        let norm = self.alpha * self.alpha + self.beta * self.beta;
        let (inv_r, inv_i) = (self.alpha / norm, -self.beta / norm);
        let (yr, lr) = br.split_at_mut(m1);
        let (yi, li) = bi.split_at_mut(m1);
        for j in 0..m1 {
            // (r_y / c)_j
            let tr = yr[j] * inv_r - yi[j] * inv_i;
            let ti = yr[j] * inv_i + yi[j] * inv_r;
            for ((vr, vi), &a) in lr
                .iter_mut()
                .zip(li.iter_mut())
                .zip(&self.jly[j * m..(j + 1) * m])
            {
                *vr += a * tr;
                *vi += a * ti;
            }
        }
        lu_solve_split(m, &self.e2r, &self.e2i, &self.piv2, lr, li);
        for j in 0..m1 {
            let (sr, si) = (yr[j] + lr[j], yi[j] + li[j]);
            yr[j] = sr * inv_r - si * inv_i;
            yi[j] = sr * inv_i + si * inv_r;
        }
    }
}

/// Scalar for the generic in-place LU: f64 (the solver), Complex<f64> (benchmark only).
trait LuScalar:
    Copy + Mul<Output = Self> + Div<Output = Self> + Neg<Output = Self> + AddAssign
{
    fn one() -> Self;
    /// Pivoting magnitude (|re| + |im| for complex numbers, as Hairer's DECC).
    fn magnitude(self) -> f64;
}

impl LuScalar for f64 {
    fn one() -> Self {
        1.0
    }
    fn magnitude(self) -> f64 {
        self.abs()
    }
}

#[cfg(test)]
impl LuScalar for Complex<f64> {
    fn one() -> Self {
        Complex::new(1.0, 0.0)
    }
    fn magnitude(self) -> f64 {
        self.re.abs() + self.im.abs()
    }
}

/// In-place LU factorisation with partial pivoting of the column-major n x n matrix `a`
/// (LINPACK DGEFA: the multipliers are stored negated below the diagonal). Returns false
/// on a zero or non-finite pivot.
fn lu_factor<T: LuScalar>(n: usize, a: &mut [T], piv: &mut [usize]) -> bool {
    for k in 0..n {
        let ck = k * n;
        let mut p = k;
        let mut pmax = a[ck + k].magnitude();
        for i in k + 1..n {
            let m = a[ck + i].magnitude();
            if m > pmax {
                p = i;
                pmax = m;
            }
        }
        piv[k] = p;
        if !(pmax > 0.0 && pmax.is_finite()) {
            return false;
        }
        if p != k {
            a.swap(ck + p, ck + k);
        }
        let inv = T::one() / a[ck + k];
        let (left, right) = a.split_at_mut(ck + n);
        let mult = &mut left[ck + k + 1..];
        for v in mult.iter_mut() {
            *v = -(*v * inv);
        }
        let mult = &*mult;
        for col in right.chunks_exact_mut(n) {
            if p != k {
                col.swap(p, k);
            }
            let t = col[k];
            for (v, &m) in col[k + 1..].iter_mut().zip(mult) {
                *v += t * m;
            }
        }
    }
    true
}

/// Solves A x = b in place with the factors of [`lu_factor`] (LINPACK DGESL).
fn lu_solve<T: LuScalar>(n: usize, a: &[T], piv: &[usize], b: &mut [T]) {
    for k in 0..n {
        let p = piv[k];
        if p != k {
            b.swap(p, k);
        }
        let t = b[k];
        let col = &a[k * n + k + 1..k * n + n];
        for (v, &m) in b[k + 1..n].iter_mut().zip(col) {
            *v += t * m;
        }
    }
    for k in (0..n).rev() {
        b[k] = b[k] / a[k * n + k];
        let t = -b[k];
        let col = &a[k * n..k * n + k];
        for (v, &m) in b[..k].iter_mut().zip(col) {
            *v += t * m;
        }
    }
}

/// In-place complex LU with partial pivoting in split storage: real parts in `ar`, imaginary
/// parts in `ai`, both column-major n x n (as Hairer's DECC). The split layout lets the
/// compiler vectorise the rank-1 updates, which interleaved `Complex<f64>` does not. The
/// multipliers are stored negated below the diagonal and the diagonal holds the reciprocal
/// pivots. Returns false on a zero or non-finite pivot.
fn lu_factor_split(n: usize, ar: &mut [f64], ai: &mut [f64], piv: &mut [usize]) -> bool {
    for k in 0..n {
        let ck = k * n;
        let mut p = k;
        let mut pmax = ar[ck + k].abs() + ai[ck + k].abs();
        for i in k + 1..n {
            let m = ar[ck + i].abs() + ai[ck + i].abs();
            if m > pmax {
                p = i;
                pmax = m;
            }
        }
        piv[k] = p;
        if !(pmax > 0.0 && pmax.is_finite()) {
            return false;
        }
        if p != k {
            ar.swap(ck + p, ck + k);
            ai.swap(ck + p, ck + k);
        }
        // Reciprocal of the pivot, scaled against overflow of re^2 + im^2.
        let (pr, pi) = (ar[ck + k] / pmax, ai[ck + k] / pmax);
        let den = (pr * pr + pi * pi) * pmax;
        let (ir, ii) = (pr / den, -pi / den);
        ar[ck + k] = ir;
        ai[ck + k] = ii;
        let (lr, rr) = ar.split_at_mut(ck + n);
        let (li, ri) = ai.split_at_mut(ck + n);
        let mr = &mut lr[ck + k + 1..];
        let mi = &mut li[ck + k + 1..];
        for (vr, vi) in mr.iter_mut().zip(mi.iter_mut()) {
            let (xr, xi) = (*vr, *vi);
            *vr = -(xr * ir - xi * ii);
            *vi = -(xr * ii + xi * ir);
        }
        let (mr, mi) = (&*mr, &*mi);
        for (cr, ci) in rr.chunks_exact_mut(n).zip(ri.chunks_exact_mut(n)) {
            if p != k {
                cr.swap(p, k);
                ci.swap(p, k);
            }
            let (tr, ti) = (cr[k], ci[k]);
            for (((vr, vi), &mr), &mi) in cr[k + 1..]
                .iter_mut()
                .zip(ci[k + 1..].iter_mut())
                .zip(mr)
                .zip(mi)
            {
                *vr += tr * mr - ti * mi;
                *vi += tr * mi + ti * mr;
            }
        }
    }
    true
}

/// Solves A (x_re + i x_im) = b_re + i b_im in place with the factors of
/// [`lu_factor_split`].
fn lu_solve_split(n: usize, ar: &[f64], ai: &[f64], piv: &[usize], br: &mut [f64], bi: &mut [f64]) {
    for k in 0..n {
        let p = piv[k];
        if p != k {
            br.swap(p, k);
            bi.swap(p, k);
        }
        let (tr, ti) = (br[k], bi[k]);
        let cr = &ar[k * n + k + 1..k * n + n];
        let ci = &ai[k * n + k + 1..k * n + n];
        for (((vr, vi), &mr), &mi) in br[k + 1..n]
            .iter_mut()
            .zip(bi[k + 1..n].iter_mut())
            .zip(cr)
            .zip(ci)
        {
            *vr += tr * mr - ti * mi;
            *vi += tr * mi + ti * mr;
        }
    }
    for k in (0..n).rev() {
        let (dr, di) = (ar[k * n + k], ai[k * n + k]);
        let (xr, xi) = (br[k], bi[k]);
        let (yr, yi) = (xr * dr - xi * di, xr * di + xi * dr);
        br[k] = yr;
        bi[k] = yi;
        let (tr, ti) = (-yr, -yi);
        let cr = &ar[k * n..k * n + k];
        let ci = &ai[k * n..k * n + k];
        for (((vr, vi), &mr), &mi) in br[..k].iter_mut().zip(bi[..k].iter_mut()).zip(cr).zip(ci) {
            *vr += tr * mr - ti * mi;
            *vi += tr * mi + ti * mr;
        }
    }
}

#[cfg(test)]
// Tests index several parallel arrays (solution, reference, tableau) by component.
#[allow(clippy::needless_range_loop)]
mod tests {
    use super::*;
    use crate::radau5::*;
    use crate::Radau5;
    use nalgebra::{Matrix3, Vector3};
    use std::time::Instant;

    /// A system given by closures.
    struct FnSystem<F> {
        n: usize,
        f: F,
    }

    impl<F> OdeSystem for FnSystem<F>
    where
        F: FnMut(f64, &DVector<f64>, &mut DVector<f64>) -> Result<(), String>,
    {
        fn dimension(&self) -> usize {
            self.n
        }
        fn rhs(&mut self, t: f64, x: &DVector<f64>, dxdt: &mut DVector<f64>) -> Result<(), String> {
            (self.f)(t, x, dxdt)
        }
    }

    fn sys<F>(n: usize, f: F) -> FnSystem<F>
    where
        F: FnMut(f64, &DVector<f64>, &mut DVector<f64>) -> Result<(), String>,
    {
        FnSystem { n, f }
    }

    fn opts(rtol: f64, atol: f64) -> RadauOptions {
        RadauOptions {
            rtol,
            atol,
            ..RadauOptions::default()
        }
    }

    fn run_to<S: OdeSystem>(s: &mut Radau5<S>, t_end: f64) -> Result<(), SolverError> {
        while s.t() < t_end {
            s.step(t_end)?;
        }
        Ok(())
    }

    /// Butcher matrix of Radau IIA (s = 3) from its closed form.
    fn butcher_a() -> Matrix3<f64> {
        let s6 = 6f64.sqrt();
        Matrix3::new(
            (88.0 - 7.0 * s6) / 360.0,
            (296.0 - 169.0 * s6) / 1800.0,
            (-2.0 + 3.0 * s6) / 225.0,
            (296.0 + 169.0 * s6) / 1800.0,
            (88.0 + 7.0 * s6) / 360.0,
            (-2.0 - 3.0 * s6) / 225.0,
            (16.0 - s6) / 36.0,
            (16.0 + s6) / 36.0,
            1.0 / 9.0,
        )
    }

    #[test]
    fn transformation_and_tableau_constants() {
        let t = Matrix3::new(T11, T12, T13, T21, T22, T23, T31, T32, T33);
        let ti = Matrix3::new(TI11, TI12, TI13, TI21, TI22, TI23, TI31, TI32, TI33);
        // Hairer's constants have 20 digits: T T^-1 = I up to rounding of 3-term sums of
        // O(5) products, i.e. a few 1e-15.
        let id = t * ti;
        assert!((id - Matrix3::identity()).abs().max() < 1e-14, "{id}");
        let a = butcher_a();
        let ainv = a.try_inverse().unwrap();
        let lambda = ti * ainv * t;
        let expected = Matrix3::new(GAMMA, 0.0, 0.0, 0.0, ALPHA, -BETA, 0.0, BETA, ALPHA);
        // A^-1 has entries O(10) and is computed in f64: 1e-12 leaves a wide margin.
        assert!((lambda - expected).abs().max() < 1e-12, "{lambda}");
        // gamma, alpha, beta from Hairer's closed form.
        let u1 = (6.0 + 81f64.cbrt() - 9f64.cbrt()) / 30.0;
        let al = (12.0 - 81f64.cbrt() + 9f64.cbrt()) / 60.0;
        let be = (81f64.cbrt() + 9f64.cbrt()) * 3f64.sqrt() / 60.0;
        let cno = al * al + be * be;
        assert!((GAMMA - 1.0 / u1).abs() < 1e-14);
        assert!((ALPHA - al / cno).abs() < 1e-14);
        assert!((BETA - be / cno).abs() < 1e-14);
        // Nodes, weights (= last row of A), d_i.
        let s6 = 6f64.sqrt();
        assert!((SQ6 - s6).abs() < 1e-15);
        assert!((RADAU_C[0] - (4.0 - s6) / 10.0).abs() < 1e-16);
        assert!((RADAU_C[1] - (4.0 + s6) / 10.0).abs() < 1e-16);
        let b = radau_b();
        for j in 0..3 {
            assert!((b[j] - a[(2, j)]).abs() < 1e-15);
        }
        assert!((DD1 + (13.0 + 7.0 * s6) / 3.0).abs() < 1e-14);
        assert!((DD2 - (-13.0 + 7.0 * s6) / 3.0).abs() < 1e-14);
        // Order conditions: the quadrature (b, c) is exact for polynomials of degree 4
        // (sum b_i c_i^(k-1) = 1/k, k = 1..5) and the stage order is 3
        // (sum_j a_ij c_j^(k-1) = c_i^k / k, k = 1..3).
        for k in 1..=5 {
            let q: f64 = (0..3).map(|i| b[i] * RADAU_C[i].powi(k - 1)).sum();
            assert!((q - 1.0 / k as f64).abs() < 1e-15, "k = {k}");
        }
        for k in 1..=3 {
            let ck = Vector3::from_fn(|i, _| RADAU_C[i].powi(k - 1));
            let lhs = a * ck;
            for i in 0..3 {
                assert!((lhs[i] - RADAU_C[i].powi(k) / k as f64).abs() < 1e-15);
            }
        }
        // The error-estimate polynomial: (d1, d2, d3) annihilates the stage values of
        // polynomials of degree <= 2 up to the f(x_n) term (d . c^k = 0 for k = 1, 2 and
        // d . c^0 ... ): check d . (c_i) = -1/gamma... left to the convergence tests.
    }

    #[test]
    fn lu_real_and_complex_match_nalgebra() {
        let n = 7;
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        let m = DMatrix::from_fn(n, n, |_, _| rnd());
        let rhs = DVector::from_fn(n, |_, _| rnd());
        let mut a = m.as_slice().to_vec();
        let mut piv = vec![0; n];
        assert!(lu_factor(n, &mut a, &mut piv));
        let mut x = rhs.as_slice().to_vec();
        lu_solve(n, &a, &piv, &mut x);
        let xr = m.clone().lu().solve(&rhs).unwrap();
        for i in 0..n {
            assert!((x[i] - xr[i]).abs() < 1e-12);
        }
        let mc = DMatrix::from_fn(n, n, |_, _| Complex::new(rnd(), rnd()));
        let rc = DVector::from_fn(n, |_, _| Complex::new(rnd(), rnd()));
        let mut a = mc.as_slice().to_vec();
        assert!(lu_factor(n, &mut a, &mut piv));
        let mut x = rc.as_slice().to_vec();
        lu_solve(n, &a, &piv, &mut x);
        let res = &mc * DVector::from_vec(x) - &rc;
        assert!(res.iter().all(|r| r.norm() < 1e-12));
        // The split-storage complex LU used by the solver.
        let mut ar: Vec<f64> = mc.iter().map(|c| c.re).collect();
        let mut ai: Vec<f64> = mc.iter().map(|c| c.im).collect();
        assert!(lu_factor_split(n, &mut ar, &mut ai, &mut piv));
        let mut br: Vec<f64> = rc.iter().map(|c| c.re).collect();
        let mut bi: Vec<f64> = rc.iter().map(|c| c.im).collect();
        lu_solve_split(n, &ar, &ai, &piv, &mut br, &mut bi);
        let x = DVector::from_fn(n, |i, _| Complex::new(br[i], bi[i]));
        let res = &mc * x - &rc;
        assert!(res.iter().all(|r| r.norm() < 1e-12), "{res}");
        let mut zr = vec![0.0; 4];
        let mut zi = vec![0.0; 4];
        assert!(!lu_factor_split(2, &mut zr, &mut zi, &mut piv));
        // Singular matrices are reported.
        let mut s = vec![1.0, 2.0, 2.0, 4.0];
        assert!(!lu_factor(2, &mut s, &mut piv));
    }

    /// y' = lambda y, y(0) = 1 over [0, 1]; returns (max abs error over accepted steps, stats).
    fn linear_scalar(lambda: f64, rtol: f64) -> (f64, SolverStats) {
        let system = sys(1, move |_, x, d| {
            d[0] = lambda * x[0];
            Ok(())
        });
        let mut s =
            Radau5::new(system, 0.0, DVector::from_element(1, 1.0), opts(rtol, rtol)).unwrap();
        let mut max_err: f64 = 0.0;
        while s.t() < 1.0 {
            let t = s.step(1.0).unwrap();
            max_err = max_err.max((s.state()[0] - (lambda * t).exp()).abs());
        }
        assert_eq!(s.t(), 1.0);
        (max_err, s.stats())
    }

    #[test]
    fn linear_scalar_nonstiff_and_stiff() {
        // The solution is O(1) and atol = rtol, so the weight is ~rtol: a global error
        // below 10 rtol is what a tolerance-proportional method must deliver.
        for rtol in [1e-6, 1e-9] {
            let (err, st) = linear_scalar(-1.0, rtol);
            eprintln!("lambda = -1, rtol {rtol:e}: err {err:.3e}, {st:?}");
            assert!(err < 10.0 * rtol, "rtol {rtol}: err {err}");
            let (err, st) = linear_scalar(-1e6, rtol);
            eprintln!("lambda = -1e6, rtol {rtol:e}: err {err:.3e}, {st:?}");
            assert!(err < 10.0 * rtol, "stiff, rtol {rtol}: err {err}");
            // L-stability: once the transient (t ~ 1e-5) has decayed the steps grow up to
            // the end of the interval; an explicit method would need ~1e6 steps.
            assert!(st.accepted < 100, "stiff: {st:?}");
            assert_eq!(st.steps, st.accepted + st.rejected);
        }
    }

    /// Harmonic oscillator x'' = -w^2 x, w = 2 pi 50, over 1 s (50 periods); returns the
    /// max error of (x, v/w) at t = 1.
    fn oscillator_error(rtol: f64) -> (f64, SolverStats) {
        let w = 2.0 * std::f64::consts::PI * 50.0;
        let system = sys(2, move |_, x, d| {
            d[0] = x[1];
            d[1] = -w * w * x[0];
            Ok(())
        });
        let o = RadauOptions {
            scale: Some(DVector::from_vec(vec![1.0, w])),
            ..opts(rtol, rtol)
        };
        let mut s = Radau5::new(system, 0.0, DVector::from_vec(vec![1.0, 0.0]), o).unwrap();
        run_to(&mut s, 1.0).unwrap();
        let x = s.state();
        let e = (x[0] - w.cos()).abs().max((x[1] / w + w.sin()).abs());
        (e, s.stats())
    }

    #[test]
    fn harmonic_oscillator_error_tracks_rtol() {
        let (e6, s6) = oscillator_error(1e-6);
        let (e8, s8) = oscillator_error(1e-8);
        eprintln!("oscillator rtol 1e-6: err {e6:.3e} {s6:?}");
        eprintln!("oscillator rtol 1e-8: err {e8:.3e} {s8:?}");
        // Amplitude and phase error after 50 periods (~1400 steps) stay within a small
        // multiple of the tolerance (measured 2.6e-5 at rtol 1e-6).
        assert!(e6 < 1e-4, "{e6}");
        // Tolerance proportionality: 100x tighter rtol, >= 20x smaller error (expected
        // ~100^(5/6) = 46 from h ~ rtol'^(1/4), error ~ h^5, rtol' ~ rtol^(2/3)).
        assert!(e8 * 20.0 < e6, "e6 {e6}, e8 {e8}");
    }

    /// Van der Pol in Hairer's scaled form, eps = 1e-6 (mu = 1000), y(0) = (2, 0),
    /// on [0, 2].
    fn van_der_pol(rtol: f64, atol: f64) -> (DVector<f64>, SolverStats, f64) {
        let eps = 1e-6;
        let system = sys(2, move |_, y, d| {
            d[0] = y[1];
            d[1] = ((1.0 - y[0] * y[0]) * y[1] - y[0]) / eps;
            Ok(())
        });
        let o = RadauOptions {
            initial_step: Some(1e-6),
            ..opts(rtol, atol)
        };
        let start = Instant::now();
        let mut s = Radau5::new(system, 0.0, DVector::from_vec(vec![2.0, 0.0]), o).unwrap();
        run_to(&mut s, 2.0).unwrap();
        let el = start.elapsed().as_secs_f64();
        (s.state().clone(), s.stats(), el)
    }

    #[test]
    fn van_der_pol_stiff() {
        let (yref, sref, _) = van_der_pol(1e-12, 1e-12);
        eprintln!("vdp rtol 1e-12: y = {:?} {sref:?}", yref.as_slice());
        // Published reference (Hairer & Wanner's test set, vdpol at x = 2).
        assert!(
            (yref[0] - 1.706_167_732_170_483).abs() < 1e-8 * 1.71,
            "{}",
            yref[0]
        );
        assert!(
            (yref[1] + 0.892_809_701_024_797_5).abs() < 1e-8,
            "{}",
            yref[1]
        );
        let (y, st, el) = van_der_pol(1e-7, 1e-7);
        eprintln!("vdp rtol 1e-7: y = {:?} {st:?} {el:.3e} s", y.as_slice());
        for i in 0..2 {
            let rel = (y[i] - yref[i]).abs() / yref[i].abs();
            assert!(rel < 1e-4, "component {i}: rel err {rel}");
        }
        assert_eq!(st.steps, st.accepted + st.rejected);
        // The same with the initial-step heuristic instead of h0 = 1e-6.
        let eps = 1e-6;
        let system = sys(2, move |_, y: &DVector<f64>, d: &mut DVector<f64>| {
            d[0] = y[1];
            d[1] = ((1.0 - y[0] * y[0]) * y[1] - y[0]) / eps;
            Ok(())
        });
        let mut s = Radau5::new(
            system,
            0.0,
            DVector::from_vec(vec![2.0, 0.0]),
            opts(1e-7, 1e-7),
        )
        .unwrap();
        run_to(&mut s, 2.0).unwrap();
        eprintln!("vdp rtol 1e-7, heuristic h0: {:?}", s.stats());
        for i in 0..2 {
            let rel = (s.state()[i] - yref[i]).abs() / yref[i].abs();
            assert!(rel < 1e-4, "heuristic h0, component {i}: rel err {rel}");
        }
        // RADAU5's own driver setting (rtol = atol = 1e-4, h0 = 1e-6), for comparison.
        let (y, st, _) = van_der_pol(1e-4, 1e-4);
        eprintln!("vdp rtol 1e-4: y = {:?} {st:?}", y.as_slice());
        assert!(st.accepted < 1000, "{st:?}");
    }

    /// Robertson's chemical kinetics.
    struct Robertson;
    impl OdeSystem for Robertson {
        fn dimension(&self) -> usize {
            3
        }
        fn rhs(&mut self, _: f64, y: &DVector<f64>, d: &mut DVector<f64>) -> Result<(), String> {
            d[0] = -0.04 * y[0] + 1e4 * y[1] * y[2];
            d[2] = 3e7 * y[1] * y[1];
            d[1] = -d[0] - d[2];
            Ok(())
        }
    }

    #[test]
    fn robertson_kinetics() {
        // y2 peaks at 3.6e-5 and is 9.2e-6 at t = 40: its natural scale is 1e-6, so that
        // atol_2 = 1e-14 resolves it to ~1e-6 relative at rtol = atol = 1e-8.
        let o = RadauOptions {
            scale: Some(DVector::from_vec(vec![1.0, 1e-6, 1.0])),
            ..opts(1e-8, 1e-8)
        };
        let mut s = Radau5::new(Robertson, 0.0, DVector::from_vec(vec![1.0, 0.0, 0.0]), o).unwrap();
        let mut max_mass_err: f64 = 0.0;
        while s.t() < 40.0 {
            s.step(40.0).unwrap();
            max_mass_err = max_mass_err.max((s.state().sum() - 1.0).abs());
        }
        assert_eq!(s.t(), 40.0);
        let y = s.state().clone();
        eprintln!("robertson t = 40: {:?} {:?}", y.as_slice(), s.stats());
        let reference = [0.715_827_068_7, 9.185_534_764e-6, 0.284_163_745_7];
        for i in 0..3 {
            let rel = (y[i] - reference[i]).abs() / reference[i];
            assert!(
                rel < 1e-5,
                "component {i}: {} vs {}, rel {rel}",
                y[i],
                reference[i]
            );
        }
        while s.t() < 1e5 {
            s.step(1e5).unwrap();
            max_mass_err = max_mass_err.max((s.state().sum() - 1.0).abs());
            assert!(s.state()[1] > -1e-12, "y2 went negative: {}", s.state()[1]);
        }
        eprintln!(
            "robertson t = 1e5: {:?} {:?} mass err {max_mass_err:e}",
            s.state().as_slice(),
            s.stats()
        );
        // The sum is a linear invariant; Radau IIA with a (finite-difference) Jacobian whose
        // column sums vanish preserves it up to rounding accumulated over the steps.
        // Measured ~1e-15; 1e-12 leaves room for other platforms' rounding.
        assert!(max_mass_err < 1e-12, "{max_mass_err}");
        // Reference at t = 1e5 (Radau5 at rtol 1e-10 in other implementations agrees to
        // ~1e-13): y1 = 1.786592114210887e-2, y2 = 7.274751468440222e-8, y3 = 0.9821340061103758.
        let reference = [
            1.786_592_114_210_887e-2,
            7.274_751_468_440_222e-8,
            0.982_134_006_110_375_8,
        ];
        for i in 0..3 {
            let rel = (s.state()[i] - reference[i]).abs() / reference[i];
            eprintln!("robertson t = 1e5 component {i}: rel err {rel:.2e}");
            assert!(
                rel < 1e-4,
                "component {i}: {} vs {}",
                s.state()[i],
                reference[i]
            );
        }
    }

    /// `component_reach` bounds the polynomial's excursion from the step's end over the
    /// whole step (the contact-event scan skips steps by it), and is not loose by orders
    /// of magnitude.
    #[test]
    fn component_reach_bounds_the_step_polynomial() {
        let system = sys(2, |_, x, d| {
            d[0] = x[1];
            d[1] = -400.0 * x[0] - 0.5 * x[1];
            Ok(())
        });
        let mut x0 = DVector::zeros(2);
        x0[0] = 1.0;
        let mut s = Radau5::new(system, 0.0, x0, opts(1e-6, 1e-6)).unwrap();
        assert_eq!(
            s.component_reach(0),
            0.0,
            "no polynomial before the first step"
        );
        let mut tightest: f64 = f64::INFINITY;
        while s.t() < 2.0 {
            s.step(2.0).unwrap();
            let (t0, t1) = (s.t_previous(), s.t());
            for i in 0..2 {
                let reach = s.component_reach(i);
                let mut largest: f64 = 0.0;
                for k in 0..=200 {
                    let t = t0 + (t1 - t0) * k as f64 / 200.0;
                    largest = largest.max((s.interpolate_component(t, i) - s.state()[i]).abs());
                }
                assert!(largest <= reach * (1.0 + 1e-12), "{largest} > {reach}");
                if largest > 0.0 {
                    tightest = tightest.min(reach / largest);
                }
            }
        }
        assert!(
            tightest < 10.0,
            "the bound is {tightest} × the excursion at best"
        );
    }

    /// `combination_reach` bounds the excursion of a combination of components (here the
    /// projection of a circular orbit onto its end direction, which moves far less than
    /// either component), and equals `component_reach` for a single one.
    #[test]
    fn combination_reach_bounds_a_projection() {
        let system = sys(4, |_, x, d| {
            d[0] = x[2];
            d[1] = x[3];
            d[2] = -100.0 * x[0];
            d[3] = -100.0 * x[1];
            Ok(())
        });
        let x0 = DVector::from_vec(vec![1.0, 0.0, 0.0, 10.0]);
        let mut s = Radau5::new(system, 0.0, x0, opts(1e-8, 1e-8)).unwrap();
        let mut steps = 0;
        while s.t() < 1.0 {
            s.step(1.0).unwrap();
            steps += 1;
            assert_eq!(s.combination_reach(&[(1, 1.0)]), s.component_reach(1));
            let end = s.state().clone();
            let norm = end[0].hypot(end[1]);
            let u = [end[0] / norm, end[1] / norm];
            let reach = s.combination_reach(&[(0, u[0]), (1, u[1])]);
            let (t0, t1) = (s.t_previous(), s.t());
            let mut largest: f64 = 0.0;
            for k in 0..=200 {
                let t = t0 + (t1 - t0) * k as f64 / 200.0;
                let p = [s.interpolate_component(t, 0), s.interpolate_component(t, 1)];
                largest = largest.max(((p[0] - end[0]) * u[0] + (p[1] - end[1]) * u[1]).abs());
            }
            assert!(largest <= reach * (1.0 + 1e-12), "{largest} > {reach}");
            let full = s.component_reach(0).hypot(s.component_reach(1));
            assert!(reach < full, "projection {reach} against {full}");
        }
        assert!(steps > 10);
    }

    #[test]
    fn dense_output_and_derivative() {
        let system = sys(1, |t, _, d| {
            d[0] = t.cos();
            Ok(())
        });
        let mut s = Radau5::new(system, 0.0, DVector::zeros(1), opts(1e-6, 1e-6)).unwrap();
        let mut out = DVector::zeros(1);
        let (mut max_int, mut max_lin, mut max_der, mut max_sec): (f64, f64, f64, f64) =
            (0.0, 0.0, 0.0, 0.0);
        let mut y_prev = 0.0;
        while s.t() < 10.0 {
            s.step(10.0).unwrap();
            let (t0, t1) = (s.t_previous(), s.t());
            let y1 = s.state()[0];
            // Continuity at both ends.
            s.interpolate(t0, &mut out);
            assert!((out[0] - y_prev).abs() < 1e-13, "{} vs {}", out[0], y_prev);
            s.interpolate(t1, &mut out);
            assert_eq!(out[0], y1);
            for frac in [0.25, 0.5, 0.75] {
                let tm = t0 + frac * (t1 - t0);
                s.interpolate(tm, &mut out);
                assert_eq!(s.interpolate_component(tm, 0), out[0]);
                max_int = max_int.max((out[0] - tm.sin()).abs());
                let lin = y_prev + frac * (y1 - y_prev);
                max_lin = max_lin.max((lin - tm.sin()).abs());
                s.interpolate_derivative(tm, &mut out);
                max_der = max_der.max((out[0] - tm.cos()).abs());
                max_sec = max_sec.max(((y1 - y_prev) / (t1 - t0) - tm.cos()).abs());
            }
            // The derivative of the collocation polynomial equals f at the nodes.
            for (tc, _) in s.stages() {
                s.interpolate_derivative(tc, &mut out);
                assert!((out[0] - tc.cos()).abs() < 1e-12);
            }
            y_prev = y1;
        }
        eprintln!(
            "dense: interp {max_int:.2e} linear {max_lin:.2e} deriv {max_der:.2e} secant {max_sec:.2e} {:?}",
            s.stats()
        );
        // The cubic collocation polynomial is O(h^4) accurate inside the step, the chord
        // only O(h^2): demand two orders of magnitude, and an absolute error of the order
        // of the tolerance.
        assert!(max_int < 1e-2 * max_lin, "{max_int} vs {max_lin}");
        assert!(max_int < 20.0 * 1e-6, "{max_int}");
        assert!(max_der < 1e-2 * max_sec, "{max_der} vs {max_sec}");
    }

    #[test]
    fn quadrature_through_stages() {
        let system = sys(1, |_, x, d| {
            d[0] = -x[0];
            Ok(())
        });
        let rtol = 1e-8;
        let mut s =
            Radau5::new(system, 0.0, DVector::from_element(1, 1.0), opts(rtol, rtol)).unwrap();
        let b = radau_b();
        let (mut q1, mut q2) = (0.0, 0.0);
        while s.t() < 2.0 {
            s.step(2.0).unwrap();
            let h = s.t() - s.t_previous();
            assert!((h - s.step_size()).abs() <= 1e-15 * s.t().abs().max(1.0));
            for (i, (ti, yi)) in s.stages().iter().enumerate() {
                q1 += h * b[i] * yi[0] * yi[0];
                q2 += h * b[i] * ti * yi[0];
            }
        }
        let e1 = (1.0 - (-4f64).exp()) / 2.0; // int_0^2 e^{-2t} dt
        let e2 = 1.0 - 3.0 * (-2f64).exp(); // int_0^2 t e^{-t} dt
                                            // The quadrature inherits the (tolerance-controlled) accuracy of the stages.
        assert!((q1 - e1).abs() < 10.0 * rtol * e1, "{q1} vs {e1}");
        assert!((q2 - e2).abs() < 10.0 * rtol * e2, "{q2} vs {e2}");
    }

    /// y' = -y + sin t with an analytic Jacobian.
    #[derive(Default)]
    struct Forced {
        jac_calls: usize,
    }
    impl OdeSystem for Forced {
        fn dimension(&self) -> usize {
            1
        }
        fn rhs(&mut self, t: f64, x: &DVector<f64>, d: &mut DVector<f64>) -> Result<(), String> {
            d[0] = -x[0] + t.sin();
            Ok(())
        }
        fn jacobian(
            &mut self,
            _: f64,
            _: &DVector<f64>,
            _: &DVector<f64>,
            j: &mut DMatrix<f64>,
        ) -> bool {
            self.jac_calls += 1;
            j[(0, 0)] = -1.0;
            true
        }
    }

    /// The numerical damping of an undamped oscillation over N steps of size h is
    /// `|R(i h ω)|^N` (what `structural::ModeMonitor` accumulates): y = h ω = 2, N = 40.
    #[test]
    fn numerical_damping_of_an_oscillation_is_the_stability_function() {
        let omega = 50.0;
        let h = 2.0 / omega;
        let o = RadauOptions {
            rtol: 0.5,
            atol: 1e3,
            initial_step: Some(h),
            max_step: h,
            ..RadauOptions::default()
        };
        let f = move |_t: f64, x: &DVector<f64>, d: &mut DVector<f64>| {
            d[0] = x[1];
            d[1] = -omega * omega * x[0];
            Ok(())
        };
        let mut s = Radau5::new(sys(2, f), 0.0, DVector::from_vec(vec![1.0, 0.0]), o).unwrap();
        let end = 40.0 * h;
        let mut predicted = 1.0;
        while s.t() < end {
            let t = s.step(end).unwrap();
            predicted *= crate::oscillation_amplification((t - s.t_previous()) * omega);
        }
        assert_eq!(s.stats().rejected, 0, "{:?}", s.stats());
        let x = s.state();
        let amplitude = (x[0] * x[0] + (x[1] / omega).powi(2)).sqrt();
        assert!(predicted < 0.9, "not a damping test: {predicted}");
        assert!(
            (amplitude - predicted).abs() < 1e-10,
            "{amplitude} vs {predicted}"
        );
    }

    #[test]
    fn fixed_step_convergence_order_five() {
        // h = 2^-k lands exactly on the grid; loose tolerances (error estimates ~h^4 << tol')
        // and max_step = h keep the step fixed. Radau IIA is superconvergent of order 2s-1 = 5
        // at the grid points.
        let exact = |t: f64| 0.5 * (t.sin() - t.cos() + (-t).exp());
        let mut errs = vec![];
        for k in 1..=4 {
            let h = 0.5f64.powi(k);
            let o = RadauOptions {
                initial_step: Some(h),
                max_step: h,
                ..opts(0.1, 0.1)
            };
            let mut s = Radau5::new(Forced::default(), 0.0, DVector::zeros(1), o).unwrap();
            run_to(&mut s, 2.0).unwrap();
            let st = s.stats();
            assert_eq!(st.rejected, 0);
            assert_eq!(st.accepted, (2.0 / h) as usize);
            errs.push((s.state()[0] - exact(2.0)).abs());
        }
        eprintln!("fixed-step errors {errs:?}");
        for w in errs.windows(2) {
            let ratio = w[0] / w[1];
            // 2^5 = 32 (measured 31.3 .. 31.9); the asymptotic regime is reached from
            // h = 1/2 on.
            assert!(
                (28.0..36.0).contains(&ratio),
                "ratio {ratio}, errors {errs:?}"
            );
        }
    }

    #[test]
    fn invalid_options_are_named() {
        let mk = || {
            sys(2, |_, _, d| {
                d.fill(0.0);
                Ok(())
            })
        };
        let x0 = DVector::zeros(2);
        let cases: Vec<(RadauOptions, &str)> = vec![
            (opts(-1.0, 1e-6), "rtol = -1"),
            (opts(1.0, 1e-6), "rtol = 1"),
            (opts(1e-17, 1e-6), "rtol = "),
            (opts(f64::NAN, 1e-6), "rtol = NaN"),
            (opts(1e-6, -1.0), "atol = -1"),
            (opts(1e-6, f64::INFINITY), "atol = inf"),
            (
                RadauOptions {
                    scale: Some(DVector::from_element(3, 1.0)),
                    ..opts(1e-6, 1e-6)
                },
                "scale has length 3",
            ),
            (
                RadauOptions {
                    scale: Some(DVector::from_vec(vec![1.0, 0.0])),
                    ..opts(1e-6, 1e-6)
                },
                "scale[1] = 0",
            ),
            (
                RadauOptions {
                    initial_step: Some(-0.1),
                    ..opts(1e-6, 1e-6)
                },
                "initial_step = -0.1",
            ),
            (
                RadauOptions {
                    max_step: 0.0,
                    ..opts(1e-6, 1e-6)
                },
                "max_step = 0",
            ),
            (
                RadauOptions {
                    max_steps: 0,
                    ..opts(1e-6, 1e-6)
                },
                "max_steps = 0",
            ),
            (
                RadauOptions {
                    max_newton_iterations: 0,
                    ..opts(1e-6, 1e-6)
                },
                "max_newton_iterations = 0",
            ),
        ];
        for (o, needle) in cases {
            match Radau5::new(mk(), 0.0, x0.clone(), o) {
                Err(SolverError::InvalidOptions(m)) => {
                    assert!(m.contains(needle), "{m:?} should contain {needle:?}");
                    assert!(m.contains("must"), "{m:?} should state the rule");
                }
                Err(e) => panic!("{needle}: unexpected {e:?}"),
                Ok(_) => panic!("{needle}: accepted"),
            }
        }
        // Wrong x0 length, non-finite x0, t_stop in the past.
        assert!(matches!(
            Radau5::new(mk(), 0.0, DVector::zeros(3), RadauOptions::default()),
            Err(SolverError::InvalidOptions(m)) if m.contains("x0 has length 3")
        ));
        assert!(matches!(
            Radau5::new(mk(), 1.0, DVector::from_vec(vec![0.0, f64::NAN]), RadauOptions::default()),
            Err(SolverError::NonFiniteState { t }) if t == 1.0
        ));
        let mut s = Radau5::new(mk(), 1.0, x0.clone(), RadauOptions::default()).unwrap();
        assert!(
            matches!(s.step(0.5), Err(SolverError::InvalidOptions(m)) if m.contains("t_stop = 0.5"))
        );
        assert_eq!(s.step(1.0), Ok(1.0));
    }

    #[test]
    fn failing_rhs_is_reported_near_the_failure_time() {
        let system = sys(1, |t, x, d| {
            if t > 0.5 {
                return Err(format!("cannot assemble at t = {t}"));
            }
            d[0] = -x[0];
            Ok(())
        });
        let mut s = Radau5::new(
            system,
            0.0,
            DVector::from_element(1, 1.0),
            RadauOptions::default(),
        )
        .unwrap();
        let e = run_to(&mut s, 1.0).unwrap_err();
        let msg = e.to_string();
        eprintln!("{msg} {:?}", s.stats());
        match &e {
            SolverError::RhsFailure { t, message } => {
                assert!((t - 0.5).abs() < 1e-9 && *t <= 0.5, "{t}");
                assert!(message.contains("cannot assemble"));
            }
            SolverError::StepSizeTooSmall { t, .. } => assert!((t - 0.5).abs() < 1e-9, "{t}"),
            other => panic!("unexpected {other:?}"),
        }
        assert!(
            msg.contains("t = 0.5") || msg.contains("t = 0.4999"),
            "{msg}"
        );
        // The solution up to the failure is still correct.
        assert!((s.state()[0] - (-s.t()).exp()).abs() < 1e-5);

        // An rhs that fails at the initial point.
        let bad = sys(1, |_, _, _| Err("no".to_string()));
        assert!(matches!(
            Radau5::new(bad, 0.0, DVector::zeros(1), RadauOptions::default()),
            Err(SolverError::RhsFailure { t, .. }) if t == 0.0
        ));
    }

    #[test]
    fn non_finite_derivative_is_reported() {
        let system = sys(1, |t, x, d| {
            d[0] = if t > 0.5 { f64::NAN } else { -x[0] };
            Ok(())
        });
        let mut s = Radau5::new(
            system,
            0.0,
            DVector::from_element(1, 1.0),
            RadauOptions::default(),
        )
        .unwrap();
        let e = run_to(&mut s, 1.0).unwrap_err();
        assert!(
            matches!(e, SolverError::NonFiniteState { t } if (t - 0.5).abs() < 1e-9),
            "{e:?}"
        );
    }

    #[test]
    fn too_many_steps() {
        let system = sys(1, |_, x, d| {
            d[0] = -x[0];
            Ok(())
        });
        let o = RadauOptions {
            max_steps: 5,
            ..opts(1e-10, 1e-10)
        };
        let mut s = Radau5::new(system, 0.0, DVector::from_element(1, 1.0), o).unwrap();
        let e = run_to(&mut s, 100.0).unwrap_err();
        assert!(
            matches!(e, SolverError::TooManySteps { max_steps: 5, .. }),
            "{e:?}"
        );
        assert_eq!(s.stats().steps, 5);
    }

    #[test]
    fn tiny_stop_intervals_do_not_collapse_the_step() {
        let decay = || {
            sys(1, |_, x: &DVector<f64>, d: &mut DVector<f64>| {
                d[0] = -x[0];
                Ok(())
            })
        };
        let run = |tiny: bool| {
            let mut s = Radau5::new(
                decay(),
                0.0,
                DVector::from_element(1, 1.0),
                opts(1e-8, 1e-8),
            )
            .unwrap();
            run_to(&mut s, 0.3).unwrap();
            let before = s.stats().accepted;
            if tiny {
                // A 1e-10 step (clipped to the stop), then a stop one ulp away (below the
                // resolvable step: advanced by an Euler update).
                assert_eq!(s.step(0.3 + 1e-10).unwrap(), 0.3 + 1e-10);
                let next = f64::from_bits(s.t().to_bits() + 1);
                assert_eq!(s.step(next).unwrap(), next);
                assert!((s.state()[0] - (-next).exp()).abs() < 1e-8);
            }
            run_to(&mut s, 1.0).unwrap();
            assert!((s.state()[0] - (-1f64).exp()).abs() < 1e-8);
            s.stats().accepted - before
        };
        let plain = run(false);
        let tiny = run(true);
        // The two extra stops cost two steps; the planned step size survives them.
        assert!(tiny <= plain + 3, "{tiny} vs {plain}");
    }

    #[test]
    fn lands_on_every_stop_and_restarts() {
        let system = sys(1, |_, x, d| {
            d[0] = -x[0];
            Ok(())
        });
        let mut s =
            Radau5::new(system, 0.0, DVector::from_element(1, 1.0), opts(1e-8, 1e-8)).unwrap();
        assert_eq!(s.t_previous(), 0.0);
        for k in 1..=10 {
            let stop = 0.1 * k as f64;
            while s.t() < stop {
                let t = s.step(stop).unwrap();
                assert!(t <= stop);
            }
            assert_eq!(s.t(), stop);
        }
        assert!((s.state()[0] - (-1f64).exp()).abs() < 1e-7);
        let before = s.stats();
        // Restart at t = 1 with a doubled state (a discontinuity).
        let x = s.state() * 2.0;
        s.restart(1.0, x, None).unwrap();
        assert_eq!(s.t_previous(), 1.0);
        assert_eq!(s.step_size(), 0.0);
        assert_eq!(s.stats().accepted, before.accepted);
        run_to(&mut s, 2.0).unwrap();
        assert!((s.state()[0] - 2.0 * (-2f64).exp()).abs() < 1e-7);
        assert!(s.stats().jacobian_evaluations > before.jacobian_evaluations);
        let st = s.stats();
        assert_eq!(st.steps, st.accepted + st.rejected);
        // Restart with a given step: the first step uses it.
        let x = s.state().clone();
        s.restart(2.0, x, Some(1e-3)).unwrap();
        s.step(3.0).unwrap();
        assert!((s.step_size() - 1e-3).abs() < 1e-18);
    }

    #[test]
    fn analytic_jacobian_is_used() {
        let mut s =
            Radau5::new(Forced::default(), 0.0, DVector::zeros(1), opts(1e-8, 1e-8)).unwrap();
        run_to(&mut s, 5.0).unwrap();
        let exact = 0.5 * (5f64.sin() - 5f64.cos() + (-5f64).exp());
        assert!((s.state()[0] - exact).abs() < 1e-7);
        // Every Jacobian came from the system, so the rhs count contains no
        // finite-difference columns; the same problem with finite differences takes the
        // same steps (up to rounding-driven decisions) and one more rhs call per Jacobian.
        let st = s.stats();
        assert!(st.jacobian_evaluations >= 1);
        assert_eq!(st.jacobian_evaluations, s.system().jac_calls);
        let fd = sys(1, |t, x, d| {
            d[0] = -x[0] + t.sin();
            Ok(())
        });
        let mut s2 = Radau5::new(fd, 0.0, DVector::zeros(1), opts(1e-8, 1e-8)).unwrap();
        run_to(&mut s2, 5.0).unwrap();
        let st2 = s2.stats();
        eprintln!("analytic {st:?}\nfinite differences {st2:?}");
        assert!(st2.accepted.abs_diff(st.accepted) <= 2);
        let fd_free = st2.rhs_evaluations - st2.jacobian_evaluations;
        assert!(fd_free.abs_diff(st.rhs_evaluations) <= 12, "{fd_free}");
    }

    #[test]
    fn natural_scales_make_the_solver_unit_invariant() {
        // Van der Pol (mu = 10) in O(1) units, and the same with the second component
        // expressed in a unit 1e10 times larger (values ~1e-10) and scale = 1e-10.
        let mu = 10.0;
        let f = move |y0: f64, y1: f64| (y1, mu * ((1.0 - y0 * y0) * y1 - y0));
        let a = sys(2, move |_, y, d| {
            let (p, q) = f(y[0], y[1]);
            d[0] = p;
            d[1] = q;
            Ok(())
        });
        let k = 1e-10;
        let b = sys(2, move |_, y, d| {
            let (p, q) = f(y[0], y[1] / k);
            d[0] = p;
            d[1] = q * k;
            Ok(())
        });
        let mut sa =
            Radau5::new(a, 0.0, DVector::from_vec(vec![2.0, 0.0]), opts(1e-7, 1e-7)).unwrap();
        let ob = RadauOptions {
            scale: Some(DVector::from_vec(vec![1.0, k])),
            ..opts(1e-7, 1e-7)
        };
        let mut sb = Radau5::new(b, 0.0, DVector::from_vec(vec![2.0, 0.0]), ob).unwrap();
        run_to(&mut sa, 20.0).unwrap();
        run_to(&mut sb, 20.0).unwrap();
        let (ya, yb) = (sa.state(), sb.state());
        eprintln!("unit invariance: {:?} {:?}", sa.stats(), sb.stats());
        // Identical algorithm up to rounding: same step counts (+-2 for rounding-driven
        // decisions) and the same solution far below the tolerance.
        assert!(sa.stats().accepted.abs_diff(sb.stats().accepted) <= 2);
        assert!((ya[0] - yb[0]).abs() < 1e-6);
        assert!((ya[1] - yb[1] / k).abs() < 1e-6 * ya[1].abs().max(1.0));
    }

    /// Chain of 10 unit masses between walls with springs k_j (stiffness ratio ~1e4),
    /// undamped: 20 states, frequencies from ~3 to ~900 rad/s.
    struct Chain {
        k: Vec<f64>,
    }
    impl Chain {
        fn new() -> Self {
            Chain {
                k: (0..11)
                    .map(|j| 10.0 * 10f64.powf(4.0 * j as f64 / 10.0))
                    .collect(),
            }
        }
    }
    impl OdeSystem for Chain {
        fn dimension(&self) -> usize {
            20
        }
        fn rhs(&mut self, _: f64, x: &DVector<f64>, d: &mut DVector<f64>) -> Result<(), String> {
            let m = 10;
            for i in 0..m {
                let left = if i == 0 { 0.0 } else { x[i - 1] };
                let right = if i + 1 == m { 0.0 } else { x[i + 1] };
                d[i] = x[m + i];
                d[m + i] = self.k[i] * (left - x[i]) + self.k[i + 1] * (right - x[i]);
            }
            Ok(())
        }
    }

    #[test]
    fn chain_of_oscillators_energy() {
        // 20-dim undamped linear system: the energy is conserved by the exact flow and
        // Radau IIA dissipates only the unresolved modes (L-stability); with all modes
        // resolved by the tolerance the energy drift stays small.
        let x0 = DVector::from_fn(
            20,
            |i, _| if i < 10 { 0.01 * (i as f64 + 1.0) } else { 0.0 },
        );
        let energy = |c: &Chain, x: &DVector<f64>| {
            let mut e = 0.0;
            for i in 0..10 {
                e += 0.5 * x[10 + i] * x[10 + i];
            }
            for j in 0..11 {
                let l = if j == 0 { 0.0 } else { x[j - 1] };
                let r = if j == 10 { 0.0 } else { x[j] };
                e += 0.5 * c.k[j] * (r - l) * (r - l);
            }
            e
        };
        let mut s = Radau5::new(Chain::new(), 0.0, x0.clone(), opts(1e-8, 1e-8)).unwrap();
        let e0 = energy(s.system(), &x0);
        run_to(&mut s, 1.0).unwrap();
        let e1 = energy(s.system(), s.state());
        eprintln!("chain: energy {e0} -> {e1}, {:?}", s.stats());
        assert!(((e1 - e0) / e0).abs() < 1e-4);
    }

    /// The chain with velocity damping and a first-order state `z' = −50 z + x_0` that
    /// pushes the first mass (so the reduced systems have a lower block larger than the
    /// position block, as a free crank's current does), declared second-order or not.
    struct DampedChain {
        chain: Chain,
        structured: bool,
    }
    impl OdeSystem for DampedChain {
        fn dimension(&self) -> usize {
            21
        }
        fn second_order(&self) -> usize {
            if self.structured {
                10
            } else {
                0
            }
        }
        fn rhs(&mut self, t: f64, x: &DVector<f64>, d: &mut DVector<f64>) -> Result<(), String> {
            self.chain.rhs(t, x, d)?;
            for i in 0..10 {
                d[10 + i] -= 0.3 * x[10 + i] * (1.0 + i as f64);
            }
            d[10] += 40.0 * x[20];
            d[20] = -50.0 * x[20] + x[0];
            Ok(())
        }
    }

    #[test]
    fn second_order_structure_gives_the_same_solution() {
        let x0 = DVector::from_fn(
            21,
            |i, _| if i < 10 { 0.01 * (i as f64 + 1.0) } else { 0.0 },
        );
        let run = |structured| {
            let system = DampedChain {
                chain: Chain::new(),
                structured,
            };
            let mut s = Radau5::new(system, 0.0, x0.clone(), opts(1e-8, 1e-8)).unwrap();
            run_to(&mut s, 0.5).unwrap();
            (s.state().clone(), s.stats())
        };
        let (full, full_stats) = run(false);
        let (reduced, reduced_stats) = run(true);
        let size = full.amax();
        // The same method: round-off in the linear algebra changes the step sequence a
        // little, so the two agree to the integration error (internal rtol' ≈ 5e-7), not
        // to round-off; the linear systems themselves agree to round-off (next test).
        assert!(
            (&full - &reduced).amax() < 1e-7 * size,
            "difference {:e} of {size:e}",
            (&full - &reduced).amax()
        );
        let (a, b) = (full_stats.accepted as f64, reduced_stats.accepted as f64);
        assert!(
            (a - b).abs() <= 0.02 * a,
            "{full_stats:?} vs {reduced_stats:?}"
        );
    }

    /// A mass bouncing on a Hertz wall (`y'' = −g + K max(−y, 0)^1.5`) that carries two
    /// stiff, damped linear modes: the Jacobian's `y` columns change within a few steps
    /// at each impact, the modes' not at all. `fast` is the declared fast set.
    struct Bouncer {
        fast: Vec<usize>,
    }
    impl OdeSystem for Bouncer {
        fn dimension(&self) -> usize {
            6
        }
        fn second_order(&self) -> usize {
            3
        }
        fn fast_components(&self) -> Vec<usize> {
            self.fast.clone()
        }
        fn rhs(&mut self, _: f64, x: &DVector<f64>, d: &mut DVector<f64>) -> Result<(), String> {
            let (y, q) = (x[0], [x[1], x[2]]);
            let contact = 1e7 * (-y).max(0.0).powf(1.5);
            let modes = [(3e3, 0.2), (2e4, 0.1)];
            let mut back = 0.0;
            for (i, (w, zeta)) in modes.into_iter().enumerate() {
                let stretch = q[i] - 0.1 * y;
                d[1 + i] = x[4 + i];
                d[4 + i] = -w * w * stretch - 2.0 * zeta * w * x[4 + i];
                back += 1e-3 * w * w * stretch;
            }
            d[0] = x[3];
            d[3] = -10.0 + contact + back;
            Ok(())
        }
    }

    #[test]
    fn partial_jacobians_refresh_the_fast_columns_and_keep_the_solution() {
        let x0 = DVector::from_row_slice(&[0.05, 0.005, 0.005, 0.0, 0.0, 0.0]);
        let run = |fast: Vec<usize>, rtol: f64| {
            let options = RadauOptions {
                max_newton_iterations: 15,
                jacobian_reuse: 0.02,
                max_steps: 1_000_000,
                ..opts(rtol, rtol)
            };
            let mut s = Radau5::new(Bouncer { fast }, 0.0, x0.clone(), options).unwrap();
            run_to(&mut s, 0.2).unwrap();
            (s.state().clone(), s.stats())
        };
        let (reference, _) = run(Vec::new(), 1e-12);
        let (whole, whole_stats) = run(Vec::new(), 1e-8);
        let (partial, partial_stats) = run(vec![0, 3], 1e-8);
        // A declaration that misses the nonlinearity: Newton's method then outruns the
        // partial refreshes, and whole ones take over.
        let (wrong, wrong_stats) = run(vec![1, 4], 1e-8);
        eprintln!("whole {whole_stats:?}\npartial {partial_stats:?}\nwrong {wrong_stats:?}");
        let error = |x: &DVector<f64>| {
            (x - &reference)
                .abs()
                .component_div(&x0.abs().add_scalar(1e-3))
                .amax()
        };
        let (e_whole, e_partial, e_wrong) = (error(&whole), error(&partial), error(&wrong));
        eprintln!("errors: whole {e_whole:e}, partial {e_partial:e}, wrong {e_wrong:e}");
        // The Jacobian changes the Newton iterations, not the method: each run is as
        // accurate as the whole-Jacobian one, to within a factor of the error itself.
        assert!(e_whole < 1e-4, "{e_whole:e}");
        assert!(
            e_partial < 3.0 * e_whole.max(1e-6),
            "{e_partial:e} vs {e_whole:e}"
        );
        // A stale Jacobian loosens Newton's stopping test, which estimates the remaining
        // error from the contraction (measured: 2.8e-4 against 1.8e-5); the run still
        // finishes, near the solution.
        assert!(e_wrong < 1e-3, "{e_wrong:e}");
        assert_eq!(whole_stats.partial_jacobians, 0);
        assert!(partial_stats.partial_jacobians > partial_stats.jacobian_evaluations / 2);
        assert!(partial_stats.rhs_evaluations < whole_stats.rhs_evaluations);
        // Every partial refresh that Newton outran at once is followed by a whole one.
        assert!(
            wrong_stats.jacobian_evaluations - wrong_stats.partial_jacobians
                >= wrong_stats.partial_jacobians / 3,
            "{wrong_stats:?}"
        );
    }

    /// The Jacobian policy is the solver's, whatever the stage count: five stages refresh
    /// the fast columns alone as three do and keep the solution, and `partial_jacobians =
    /// false` makes every refresh whole, the run of a system that declares no fast
    /// components to the bit.
    #[test]
    fn both_stage_counts_share_the_jacobian_policy() {
        let x0 = DVector::from_row_slice(&[0.05, 0.005, 0.005, 0.0, 0.0, 0.0]);
        let run = |fast: Vec<usize>, rtol: f64, partial_jacobians: bool| {
            let options = RadauOptions {
                max_newton_iterations: 15,
                jacobian_reuse: 0.02,
                partial_jacobians,
                ..opts(rtol, rtol)
            };
            let mut s = crate::Radau9::new(Bouncer { fast }, 0.0, x0.clone(), options).unwrap();
            while s.t() < 0.2 {
                s.step(0.2).unwrap();
            }
            (s.state().clone(), s.stats())
        };
        let (reference, _) = run(Vec::new(), 1e-12, true);
        let (whole, whole_stats) = run(Vec::new(), 1e-8, true);
        let (partial, partial_stats) = run(vec![0, 3], 1e-8, true);
        let (off, off_stats) = run(vec![0, 3], 1e-8, false);
        let error = |x: &DVector<f64>| {
            (x - &reference)
                .abs()
                .component_div(&x0.abs().add_scalar(1e-3))
                .amax()
        };
        let (e_whole, e_partial) = (error(&whole), error(&partial));
        eprintln!("five stages: whole {whole_stats:?} ({e_whole:e})\npartial {partial_stats:?} ({e_partial:e})");
        // The Hertz law's kink inside a step costs the order-9 method its order: at
        // rtol 1e-8 it ends 3.8e-2 from the reference in this measure (the rebound speed
        // off by 3.8e-5 of its 1 m/s), where three stages end within 1e-4 (linkdyn's
        // runs end a step at every contact onset and separation). The Jacobian does not
        // change that: the partial refreshes end as close as the whole ones.
        assert!(e_whole < 0.1, "{e_whole:e}");
        assert!(
            e_partial < 3.0 * e_whole.max(1e-6),
            "{e_partial:e} vs {e_whole:e}"
        );
        assert!(partial_stats.partial_jacobians > partial_stats.jacobian_evaluations / 2);
        assert_eq!(off, whole);
        assert_eq!(off_stats.partial_jacobians, 0);
        assert_eq!(
            (
                off_stats.steps,
                off_stats.rhs_evaluations,
                off_stats.jacobian_evaluations
            ),
            (
                whole_stats.steps,
                whole_stats.rhs_evaluations,
                whole_stats.jacobian_evaluations
            )
        );
    }

    #[test]
    fn reduced_newton_systems_equal_the_full_ones() {
        // J of a second-order system with n = 7, m1 = 3: top rows [0 | I 0].
        let (n, m1) = (7, 3);
        let mut jac = DMatrix::from_fn(n, n, |i, j| ((3 * i + 7 * j) % 11) as f64 / 5.0 - 1.0);
        for i in 0..m1 {
            for j in 0..n {
                jac[(i, j)] = if j == m1 + i { 1.0 } else { 0.0 };
            }
        }
        let (gamma, alpha, beta) = (GAMMA / 0.01, ALPHA / 0.01, BETA / 0.01);
        let mut full = Factors::new(n, 0);
        let mut reduced = Factors::new(n, m1);
        assert!(full.factorize(&jac, gamma, alpha, beta));
        assert!(reduced.factorize(&jac, gamma, alpha, beta));
        let b: Vec<f64> = (0..n).map(|i| (i as f64 * 0.7).sin()).collect();
        let c: Vec<f64> = (0..n).map(|i| (i as f64 * 1.3).cos()).collect();
        let (mut x1, mut x2) = (b.clone(), b.clone());
        full.solve_real(&mut x1);
        reduced.solve_real(&mut x2);
        let (mut r1, mut i1, mut r2, mut i2) = (b.clone(), c.clone(), b.clone(), c.clone());
        full.solve_complex(&mut r1, &mut i1);
        reduced.solve_complex(&mut r2, &mut i2);
        for k in 0..n {
            assert!(
                (x1[k] - x2[k]).abs() < 1e-12 * x1[k].abs().max(1e-3),
                "real {k}"
            );
            assert!(
                (r1[k] - r2[k]).abs() < 1e-12 * r1[k].abs().max(1e-3),
                "re {k}"
            );
            assert!(
                (i1[k] - i2[k]).abs() < 1e-12 * i1[k].abs().max(1e-3),
                "im {k}"
            );
        }
        // And they solve the systems: (γ I − J) x = b.
        let e1 = DMatrix::identity(n, n) * gamma - &jac;
        let residual = &e1 * DVector::from_vec(x2) - DVector::from_vec(b);
        assert!(residual.amax() < 1e-12 * gamma);
    }

    #[test]
    fn a_wrong_second_order_declaration_is_an_error() {
        struct Wrong;
        impl OdeSystem for Wrong {
            fn dimension(&self) -> usize {
                2
            }
            fn second_order(&self) -> usize {
                1
            }
            fn rhs(
                &mut self,
                _: f64,
                x: &DVector<f64>,
                d: &mut DVector<f64>,
            ) -> Result<(), String> {
                d[0] = 2.0 * x[1];
                d[1] = -x[0];
                Ok(())
            }
        }
        let x0 = DVector::from_vec(vec![1.0, 1.0]);
        match Radau5::new(Wrong, 0.0, x0, opts(1e-6, 1e-6)) {
            Err(SolverError::InvalidOptions(m)) => assert!(m.contains("second_order"), "{m}"),
            other => panic!("expected InvalidOptions, got {:?}", other.map(|_| ())),
        }
    }

    #[test]
    #[ignore = "benchmark: cargo test --release -- --ignored --nocapture bench"]
    fn bench_chain_time_per_step() {
        let x0 = DVector::from_fn(
            20,
            |i, _| if i < 10 { 0.01 * (i as f64 + 1.0) } else { 0.0 },
        );
        for (rtol, t_end) in [(1e-6, 1.0), (1e-8, 0.5)] {
            let mut best = f64::INFINITY;
            let mut st = SolverStats::default();
            for _ in 0..5 {
                let start = Instant::now();
                let mut s = Radau5::new(Chain::new(), 0.0, x0.clone(), opts(rtol, rtol)).unwrap();
                run_to(&mut s, t_end).unwrap();
                best = best.min(start.elapsed().as_secs_f64());
                st = s.stats();
            }
            println!(
                "chain n=20 rtol {rtol:e} on [0, {t_end}]: {best:.3e} s (best of 5), {:.2} us/step, {st:?}",
                1e6 * best / st.accepted as f64
            );
        }
        for rtol in [1e-4, 1e-7] {
            let mut best = f64::INFINITY;
            let mut stats = SolverStats::default();
            for _ in 0..5 {
                let (_, st, el) = van_der_pol(rtol, rtol);
                best = best.min(el);
                stats = st;
            }
            println!("vdp rtol {rtol:e}: {best:.3e} s, {stats:?}");
        }
    }

    /// Best time per call (seconds) of `f` over 7 rounds of `reps` calls.
    fn best_time(reps: usize, mut f: impl FnMut()) -> f64 {
        (0..7)
            .map(|_| {
                let start = Instant::now();
                for _ in 0..reps {
                    f();
                }
                start.elapsed().as_secs_f64() / reps as f64
            })
            .fold(f64::INFINITY, f64::min)
    }

    #[test]
    #[ignore = "benchmark: cargo test --release -- --ignored --nocapture bench"]
    fn bench_complex_vs_real_2n() {
        let n = 20;
        let mut seed = 987654321u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        let jac = DMatrix::from_fn(n, n, |_, _| 100.0 * rnd());
        let h = 1e-3;
        let (al, be) = (ALPHA / h, BETA / h);
        let rhs_re = DVector::from_fn(n, |_, _| rnd());
        let rhs_im = DVector::from_fn(n, |_, _| rnd());
        let reps = 5000;

        // Complex n x n, split storage (the solver's choice).
        let mut er = vec![0.0; n * n];
        let mut ei = vec![0.0; n * n];
        let mut piv = vec![0; n];
        let (mut br, mut bi) = (vec![0.0; n], vec![0.0; n]);
        let t_fac_s = best_time(reps, || {
            for (k, &j) in jac.as_slice().iter().enumerate() {
                er[k] = -j;
            }
            ei.fill(0.0);
            for i in 0..n {
                er[i * n + i] += al;
                ei[i * n + i] = be;
            }
            assert!(lu_factor_split(n, &mut er, &mut ei, &mut piv));
        });
        let t_sol_s = best_time(reps, || {
            br.copy_from_slice(rhs_re.as_slice());
            bi.copy_from_slice(rhs_im.as_slice());
            lu_solve_split(n, &er, &ei, &piv, &mut br, &mut bi);
        });

        // Complex n x n, interleaved Complex<f64>.
        let mut e2 = vec![Complex::new(0.0, 0.0); n * n];
        let mut pivc = vec![0; n];
        let mut b = vec![Complex::new(0.0, 0.0); n];
        let t_fac_c = best_time(reps, || {
            for (k, &j) in jac.as_slice().iter().enumerate() {
                e2[k] = Complex::new(-j, 0.0);
            }
            for i in 0..n {
                e2[i * n + i] = Complex::new(al - jac[(i, i)], be);
            }
            assert!(lu_factor(n, &mut e2, &mut pivc));
        });
        let t_sol_c = best_time(reps, || {
            for i in 0..n {
                b[i] = Complex::new(rhs_re[i], rhs_im[i]);
            }
            lu_solve(n, &e2, &pivc, &mut b);
        });

        // Real n x n (the gamma/h I - J system), for scale.
        let mut e1 = vec![0.0; n * n];
        let mut piv1 = vec![0; n];
        let mut b1 = vec![0.0; n];
        let t_fac_1 = best_time(reps, || {
            for (k, &j) in jac.as_slice().iter().enumerate() {
                e1[k] = -j;
            }
            for i in 0..n {
                e1[i * n + i] += GAMMA / h;
            }
            assert!(lu_factor(n, &mut e1, &mut piv1));
        });
        let t_sol_1 = best_time(reps, || {
            b1.copy_from_slice(rhs_re.as_slice());
            lu_solve(n, &e1, &piv1, &mut b1);
        });

        // Real 2n x 2n: [[al I - J, -be I], [be I, al I - J]].
        let m = 2 * n;
        let mut e = vec![0.0; m * m];
        let mut piv2 = vec![0; m];
        let mut b2 = vec![0.0; m];
        let t_fac_r = best_time(reps, || {
            e.fill(0.0);
            for c in 0..n {
                for r in 0..n {
                    let v = -jac[(r, c)];
                    e[c * m + r] = v;
                    e[(c + n) * m + r + n] = v;
                }
                e[c * m + c] += al;
                e[(c + n) * m + c + n] += al;
                e[(c + n) * m + c] = -be;
                e[c * m + c + n] = be;
            }
            assert!(lu_factor(m, &mut e, &mut piv2));
        });
        let t_sol_r = best_time(reps, || {
            b2[..n].copy_from_slice(rhs_re.as_slice());
            b2[n..].copy_from_slice(rhs_im.as_slice());
            lu_solve(m, &e, &piv2, &mut b2);
        });
        for i in 0..n {
            assert!((b[i].re - b2[i]).abs() < 1e-12 && (b[i].im - b2[i + n]).abs() < 1e-12);
            assert!((br[i] - b2[i]).abs() < 1e-12 && (bi[i] - b2[i + n]).abs() < 1e-12);
        }

        // nalgebra's complex LU (allocating), for reference.
        let mut acc = 0.0;
        let t_na = best_time(reps, || {
            let mut mc = jac.map(|j| Complex::new(-j, 0.0));
            for i in 0..n {
                mc[(i, i)] += Complex::new(al, be);
            }
            let rhs = DVector::from_fn(n, |i, _| Complex::new(rhs_re[i], rhs_im[i]));
            acc += mc.lu().solve(&rhs).unwrap()[0].re;
        });
        println!("n = {n} (factor / solve, microseconds, best of 7 x {reps}):");
        println!(
            "  complex n x n, split re/im (kept): {:.2} / {:.3}",
            1e6 * t_fac_s,
            1e6 * t_sol_s
        );
        println!(
            "  complex n x n, Complex<f64>:        {:.2} / {:.3}",
            1e6 * t_fac_c,
            1e6 * t_sol_c
        );
        println!(
            "  real 2n x 2n:                       {:.2} / {:.3}",
            1e6 * t_fac_r,
            1e6 * t_sol_r
        );
        println!(
            "  real n x n (gamma system):          {:.2} / {:.3}",
            1e6 * t_fac_1,
            1e6 * t_sol_1
        );
        println!(
            "  nalgebra complex lu() + solve:      {:.2} (allocating) ({acc:.1e})",
            1e6 * t_na
        );
    }
}
