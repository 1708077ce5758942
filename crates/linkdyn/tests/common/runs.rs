//! Helpers shared by the integration tests.
#![allow(dead_code)]
use linkdyn::model::Model;
use linkdyn::scenario::Scenario;
use linkdyn::simulation::{simulate, Run};

/// Validate and run a scenario, panicking with the error message.
pub fn run(s: &Scenario) -> Run {
    let model = Model::new(s).unwrap_or_else(|e| panic!("{e}"));
    simulate(&model, &mut |_| {}).unwrap_or_else(|e| panic!("{e}"))
}

/// Largest |current − current_rigid|: how far the run's current is from the constant-speed
/// current of the rigid ideal mechanism (A).
pub fn max_deviation_from_ideal(r: &Run) -> f64 {
    r.series
        .current
        .iter()
        .zip(&r.series.current_rigid)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max)
}
