//! Why a scenario cannot become a model: [`ModelError`], and the helpers that build its
//! messages (the key, the value as a message shows it, the rule). A leaf of the crate's
//! layers: the schema's rules and the model's builders both report through it.

use crate::kinematics::KinematicsError;
use std::fmt;

/// Why a scenario cannot be turned into a model.
#[derive(Clone, Debug, PartialEq)]
pub enum ModelError {
    /// A value breaks a rule: names the key, the value and what was expected.
    InvalidValue {
        /// Dotted key path, e.g. `links.coupler.length`.
        key: String,
        /// The offending value as written.
        value: String,
        /// What was expected.
        rule: String,
    },
    /// The mechanism cannot assemble (or reaches a toggle) at some crank angle of the run.
    Geometry(KinematicsError),
    /// A free crank (closed-loop or voltage drive) can reach any angle, and the loop does
    /// not close over the whole revolution (`mode` is the drive mode's word).
    FreeCrankGeometry {
        mode: &'static str,
        source: KinematicsError,
    },
    /// A custom mechanism's bodies and joints are not a mechanism with one degree of
    /// freedom.
    Topology(crate::mechanism::TopologyError),
}

impl fmt::Display for ModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ModelError::InvalidValue { key, value, rule } => write!(f, "{key} = {value}: {rule}"),
            ModelError::Geometry(e) => write!(f, "mechanism: {e}"),
            ModelError::Topology(e) => write!(f, "joints: {e}"),
            ModelError::FreeCrankGeometry { mode, source } => write!(
                f,
                "mechanism: drive.mode = \"{mode}\" leaves the crank free to turn to any angle, and {source}; a free crank needs a loop that closes over the whole revolution (a crank-rocker: the crank the shortest link, Grashof's condition); change the lengths (links.*.length, mechanism.ground_length) or prescribe the crank (drive.mode = \"constant-speed\")"
            ),
        }
    }
}

impl std::error::Error for ModelError {}

pub(crate) fn invalid(key: &str, value: impl fmt::Display, rule: impl Into<String>) -> ModelError {
    ModelError::InvalidValue {
        key: key.to_string(),
        value: value.to_string(),
        rule: rule.into(),
    }
}

/// A number as an error message shows it: plainly between 1e-4 and 1e6, in exponent form
/// outside (never 300 digits).
pub fn show(value: f64) -> String {
    let a = value.abs();
    if a == 0.0 || !a.is_finite() || (1e-4..1e6).contains(&a) {
        value.to_string()
    } else {
        format!("{value:e}")
    }
}

/// Check that `value` is finite and satisfies `ok`, else name the rule.
pub(crate) fn check(key: &str, value: f64, ok: bool, rule: &str) -> Result<f64, ModelError> {
    if !value.is_finite() {
        return Err(invalid(key, value, "must be a finite number"));
    }
    if !ok {
        return Err(invalid(key, show(value), rule));
    }
    Ok(value)
}
