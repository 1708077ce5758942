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

/// The energy balance closes to 1e-6 of the throughput (the tolerance of the tests at
/// rtol 1e-9, where the measured residuals are 1e-9 to 1e-11).
pub fn assert_energy_closes(r: &Run) {
    let e = &r.summary.energy;
    assert!(
        e.relative_residual <= 1e-6,
        "residual {:e} J of a {} J throughput",
        e.max_abs_residual,
        e.throughput
    );
}

/// The dissipated energy at the end, asserted to be resolved far (×1e4) above the residual.
pub fn assert_dissipation_resolved(r: &Run) -> f64 {
    let dissipated = *r.series.dissipated_energy.last().unwrap();
    assert!(
        dissipated > 1e4 * r.summary.energy.max_abs_residual,
        "dissipated {dissipated} J"
    );
    dissipated
}

/// Validate and run a scenario that must fail; the error message.
pub fn run_err(s: &Scenario) -> String {
    let model = Model::new(s).unwrap_or_else(|e| panic!("{e}"));
    match simulate(&model, &mut |_| {}) {
        Ok(_) => panic!("the run succeeded"),
        Err(e) => e.to_string(),
    }
}
