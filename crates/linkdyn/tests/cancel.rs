//! `simulate_cancellable`: a run stops at the first progress report that answers
//! `Break`, on every integrator path, and says when.

use linkdyn::model::Model;
use linkdyn::scenario::{DriveMode, JointKind, Scenario};
use linkdyn::simulation::{simulate, simulate_cancellable, SimulationError};
use std::ops::ControlFlow;

fn scenarios() -> Vec<(&'static str, Scenario)> {
    let mut rigid = Scenario::default();
    for link in [
        &mut rigid.links.crank,
        &mut rigid.links.coupler,
        &mut rigid.links.rocker,
    ] {
        link.modes = 0;
    }
    let mut contact = Scenario::default();
    contact.joint.model = JointKind::Contact;
    let mut free = rigid.clone();
    free.drive.mode = DriveMode::ClosedLoop;
    let mut out = vec![
        ("algebraic", rigid),
        ("exponential", Scenario::default()),
        ("radau", contact),
        ("free crank", free),
    ];
    for (_, s) in &mut out {
        s.simulation.cycles = 20.0;
    }
    out
}

#[test]
fn a_break_stops_the_run_at_once_and_names_the_time() {
    for (name, scenario) in scenarios() {
        let model = Model::new(&scenario).unwrap();
        let end = 20.0;
        let mut calls = 0;
        let mut last = 0.0;
        let result = simulate_cancellable(&model, &mut |fraction| {
            calls += 1;
            last = fraction;
            if fraction > 0.05 {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        });
        let Err(error) = result else {
            panic!("{name}: the run was not cancelled")
        };
        let SimulationError::Cancelled { t } = error else {
            panic!("{name}: {error}")
        };
        // Stopped at the report that broke: its time is that fraction of the run, and no
        // report came after it.
        assert!(
            (t / end - last).abs() < 1e-12,
            "{name}: t = {t}, fraction {last}"
        );
        assert!(last > 0.05 && last < 0.2, "{name}: {last}");
        assert_eq!(error.time(), Some(t), "{name}");
        assert!(error.to_string().starts_with("cancelled at t = "), "{name}");
        assert!(calls > 1, "{name}");
    }
}

/// Continuing everywhere is `simulate`: the same run, value for value.
#[test]
fn never_breaking_is_the_plain_run() {
    let mut scenario = Scenario::default();
    scenario.joint.model = JointKind::Contact;
    scenario.simulation.cycles = 0.5;
    let model = Model::new(&scenario).unwrap();
    let plain = simulate(&model, &mut |_| {}).unwrap();
    let asked = simulate_cancellable(&model, &mut |_| ControlFlow::Continue(())).unwrap();
    assert_eq!(plain.series, asked.series);
    assert_eq!(plain.poincare, asked.poincare);
}
