//! The Jacobian policy of a Radau IIA solver, the same for every stage count: when a
//! refresh is whole or partial (the system's fast columns only), analytic or by finite
//! differences, and the forward (or backward) differences themselves
//! ([`DifferencePoint`]). It works on the solver state [`Core`] of [`super::kernel`] and
//! uses the unit roundoff and the finiteness test of [`super::linalg`].

use nalgebra::{DMatrix, DVector};

use super::kernel::Core;
use super::linalg::{all_finite, UROUND};
use super::{OdeSystem, SolverError, SolverStats};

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
    /// [`Core::compute_jacobian`]), the backward one where f fails forward.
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

impl<S: OdeSystem> Core<S> {
    /// Forms the Jacobian at (t, x): analytic if the system provides it, else by forward
    /// differences. Column j is perturbed by
    ///     delta_j = s_j * sqrt(u * max(1e-5, |x_j|/s_j) * max(1, |x_j|/s_j)),
    /// u = f64::EPSILON, s_j the component's natural scale: RADAU5's
    /// sqrt(u * max(1e-5, |x_j|)) in units of s_j for |x_j| <= s_j, and the usual
    /// sqrt(u) |x_j| for larger values. If f fails at x + delta_j e_j, the backward
    /// difference is used.
    pub fn compute_jacobian(&mut self) -> Result<(), SolverError> {
        let core = self;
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
            let result = difference_columns(core, &columns);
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
}

/// Finite-difference columns `columns` of the Jacobian at (t, x).
fn difference_columns<S: OdeSystem>(
    core: &mut Core<S>,
    columns: &[usize],
) -> Result<(), SolverError> {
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
