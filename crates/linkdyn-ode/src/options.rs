//! Validation of a solver's inputs: the options ([`crate::RadauOptions`]), their
//! per-component vectors and an initial or restart state. Every failure is a
//! [`SolverError::InvalidOptions`] that names the input, its value and the rule (or a
//! [`SolverError::NonFiniteState`]). Uses the unit roundoff and the finiteness test of
//! [`super::linalg`].

use nalgebra::DVector;

use super::linalg::{all_finite, UROUND};
use super::{RadauOptions, SolverError};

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
