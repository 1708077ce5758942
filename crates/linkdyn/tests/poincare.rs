//! The Poincaré section: taken at the section angle, after the transient, for a
//! prescribed and a free crank; periodic responses repeat there to the integrator's
//! tolerance and are classified `periodic-1`.
#[path = "common/runs.rs"]
mod runs;
use linkdyn::scenario::{DriveMode, JointKind, Scenario};
use runs::*;
use std::f64::consts::PI;

/// The section's crank angles are θ_P + 2π k (to round-off, or to the bisection's
/// resolution for a free crank), one per revolution after `discard_cycles`.
#[test]
fn the_section_is_taken_at_its_angle_once_per_revolution() {
    let mut s = Scenario::rigid();
    s.simulation.cycles = 6.0;
    s.analysis.poincare_angle = Some(1.0);
    s.analysis.discard_cycles = Some(2.0);
    let r = run(&s);
    // Crossings at θ2 = 1, 1 + 2π, …, 1 + 10π (t < 6 s): 6, of which 2 are discarded.
    assert_eq!(r.poincare.len(), 4);
    for (k, theta) in r.poincare.theta2.iter().enumerate() {
        let expected = 1.0 + 2.0 * PI * (k + 2) as f64;
        assert!(
            (theta - expected).abs() < 1e-12,
            "{theta} against {expected}"
        );
    }
    s.drive.mode = DriveMode::ClosedLoop;
    let r = run(&s);
    assert_eq!(r.poincare.len(), 4);
    for (k, theta) in r.poincare.theta2.iter().enumerate() {
        let expected = 1.0 + 2.0 * PI * (k + 2) as f64;
        assert!(
            (theta - expected).abs() < 1e-9,
            "free crank: {theta} against {expected}"
        );
    }
}

/// Periodic responses: rigid links (algebraic: the points agree to round-off), flexible
/// links with 2 % modal damping (the start's free vibration decays, e^{−ζωt} < 1e-40
/// after 5 s at 900 Hz) and the clearance link (damped by C_α): each `periodic-1`, its
/// points agreeing to the integrator's tolerance.
#[test]
fn periodic_responses_repeat_on_the_section() {
    let mut rigid = Scenario::rigid();
    rigid.simulation.cycles = 10.0;
    let mut damped = Scenario::default();
    damped.simulation.cycles = 10.0;
    damped.set_all_links(|l| l.modal_damping = 0.02);
    let mut clearance = Scenario::rigid();
    clearance.simulation.cycles = 10.0;
    clearance.joint.model = JointKind::ClearanceLink;
    for (s, bound) in [(rigid, 1e-14), (damped, 1e-6), (clearance, 1e-6)] {
        let r = run(&s);
        let response = r.summary.response.clone().unwrap();
        assert_eq!(response.class, "periodic-1", "{response:?}");
        assert_eq!(response.points, 6);
        assert!(response.closure.unwrap() < bound, "{response:?}");
        let spread = |v: &[f64]| {
            v.iter().fold(f64::NEG_INFINITY, |m, x| m.max(*x))
                - v.iter().fold(f64::INFINITY, |m, x| m.min(*x))
        };
        let range = spread(&r.series.current);
        assert!(
            spread(&r.poincare.current) < bound.max(1e-12) * range * 10.0,
            "{:?}",
            r.poincare.current
        );
    }
}

/// A section point is the whole state: with the contact joint and flexible links, the
/// journal's and every mode's coordinate and rate (the rate the integrator carries, so
/// that ex_rate is the derivative of ex: checked against a difference of the time
/// series sampled around the section instants). Where modes are condensed (the default
/// contact run condenses the crank's, which no joint law reaches) the state is the
/// integrated one: a condensed mode has its coordinate, its static deflection, and no rate.
#[test]
fn section_points_hold_the_whole_state() {
    let mut s = Scenario::default();
    s.joint.model = JointKind::Contact;
    s.simulation.cycles = 1.1;
    let condensed = run(&s);
    let names: Vec<&str> = condensed
        .poincare
        .columns()
        .iter()
        .map(|c| c.name)
        .collect();
    for n in ["q_crank_1", "q_rocker_3", "q_rocker_3_rate", "ex_rate"] {
        assert!(names.contains(&n), "no {n} in {names:?}");
    }
    assert!(!names.contains(&"q_crank_1_rate"), "{names:?}");
    s.simulation.condensation_cutoff = Some(1e9);
    s.simulation.cycles = 1.5;
    s.simulation.output_step = 1e-5;
    s.analysis.discard_cycles = Some(0.0);
    let r = run(&s);
    let p = &r.poincare;
    let names: Vec<&str> = p.columns().iter().map(|c| c.name).collect();
    for n in [
        "ex",
        "ey",
        "ex_rate",
        "ey_rate",
        "q_coupler_1",
        "q_coupler_1_rate",
        "q_rocker_3_rate",
        "omega2",
        "current",
    ] {
        assert!(names.contains(&n), "no {n} in {names:?}");
    }
    // The section instants (0 and 1 s) are output instants at this step: the rate is the
    // central difference of the series there (h = 10 µs, inside the contact's 1 ms
    // vibration: a truncation of about (hω)²/6 = 6e-4).
    for (k, t) in p.t.iter().enumerate() {
        let i = r
            .series
            .t
            .iter()
            .position(|x| (x - t).abs() < 1e-9)
            .unwrap();
        if i == 0 || i + 1 >= r.series.len() {
            continue;
        }
        let rate =
            (r.series.ex[i + 1] - r.series.ex[i - 1]) / (r.series.t[i + 1] - r.series.t[i - 1]);
        let given = p.column("ex_rate").unwrap()[k];
        assert!(
            (rate - given).abs() <= 1e-2 * given.abs().max(1e-6),
            "t = {t}: {given} against {rate}"
        );
    }
}
