//! The step-size and Newton control of a Radau IIA solver, the same for every stage count:
//! the controller's constants, its state [`Control`], the Newton iteration's rate
//! bookkeeping ([`NewtonRate`]), the step-size quotients (the standard and Gustafsson's
//! predictive controller, the kept step) and Hairer's initial step ([`InitialStep`]).
//! Uses the vector norms of [`super::linalg`] and the crate's system and counters.

use nalgebra::DVector;

use super::linalg::{all_finite, rms, UROUND};
use super::{OdeSystem, SolverStats};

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

/// Hairer's HINIT (documented at [`crate::RadauIIA::step`]) for an error estimate of order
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
