//! The clearance-link model of the crank–coupler joint.
#[path = "common/runs.rs"]
mod runs;
use linkdyn::model::Model;
use linkdyn::scenario::{JointKind, Scenario};
use runs::*;

fn clearance(mut s: Scenario, c: f64) -> Scenario {
    s.joint.model = JointKind::ClearanceLink;
    s.joint.clearance = c;
    s
}

/// c → 0 with C_α > 0 converges to the ideal joint, at first order: once the restoring
/// moment c |F| is far below C_α ω the link turns with the crank and only the offset
/// ε = c e(α2) remains, whose effect on the current is proportional to c.
#[test]
fn vanishing_clearance_converges_to_the_ideal_joint_at_first_order() {
    let deviation = |c: f64| {
        let mut s = clearance(Scenario::rigid(), c);
        s.simulation.cycles = 1.0;
        // The deviation at c = 1e-8 m is 1e-5 A: resolve it well below that.
        s.simulation.rtol = 1e-11;
        max_deviation_from_ideal(&run(&s))
    };
    let d: Vec<f64> = [1e-6, 1e-7, 1e-8].into_iter().map(deviation).collect();
    for w in d.windows(2) {
        let ratio = w[0] / w[1];
        // First order: a factor 10 per decade of c (measured 10.65 and 10.06).
        assert!((9.0..11.5).contains(&ratio), "deviations {d:?}");
    }
}

/// The energy balance closes with the clearance link's dissipation counted, rigid and
/// flexible, at rtol 1e-9.
#[test]
fn energy_balance_closes_with_the_clearance_link() {
    for s in [Scenario::rigid(), Scenario::flexible(2.37e3)] {
        let mut s = clearance(s, 0.2e-3);
        s.simulation.rtol = 1e-9;
        let r = run(&s);
        assert_energy_closes(&r);
        // The link's damping (0.06 J over the run) is resolved far above the residual.
        assert_dissipation_resolved(&r);
    }
}

/// The default start: the link at its stable quasi-static angle, turning with the crank,
/// i.e. in tension along the joint force (the force on the coupler is −|F| e(α2)).
#[test]
fn the_link_starts_in_tension_along_the_joint_force() {
    let mut s = clearance(Scenario::flexible(47.4e3), 0.2e-3);
    s.simulation.duration = Some(0.01);
    let r = run(&s);
    let alpha = r.series.alpha2[0];
    let (fx, fy) = (r.series.joint_force_x[0], r.series.joint_force_y[0]);
    let along = -(fx * alpha.cos() + fy * alpha.sin());
    let across = -fx * alpha.sin() + fy * alpha.cos();
    assert!(along > 0.0, "the link pushes: along = {along} N");
    // Turning with the crank, the damping moment C_α (α̇2 − θ̇2) vanishes, so no force
    // acts across the link (to the balance's tolerance).
    assert!(
        across.abs() < 1e-6 * along,
        "across = {across} N, along = {along} N"
    );
    assert!((r.series.omega2[0] - s.drive.speed).abs() < 1e-12);
}

/// The paper's result: with the clearance the current shows spikes where the joint force
/// turns faster than the light link can follow; at C_α ≈ critical they reach tens of
/// amperes beyond the ideal joint's current, for rigid and flexible links alike.
#[test]
fn clearance_puts_spikes_in_the_current() {
    for s in [Scenario::rigid(), Scenario::flexible(47.4e3)] {
        let r = run(&clearance(s, 0.2e-3));
        let spike = max_deviation_from_ideal(&r);
        assert!(spike > 10.0, "largest deviation {spike} A");
        let cl = r.summary.clearance_link.unwrap();
        // At 1 rev/s the link stays in tension: the constant-contact model is in range.
        assert!(cl.max_lag_rad < 0.5 * std::f64::consts::PI, "{cl:?}");
    }
}

/// At 10 rev/s the link lags the force by more than π/2 at times: the summary says that
/// the constant-contact model has left its range.
#[test]
fn the_summary_flags_a_compressed_clearance_link() {
    let mut s = clearance(Scenario::rigid(), 0.2e-3);
    s.drive.speed = 20.0 * std::f64::consts::PI;
    let r = run(&s);
    let cl = r.summary.clearance_link.unwrap();
    assert!(
        cl.max_lag_rad > 0.5 * std::f64::consts::PI && cl.compressed_fraction > 0.0,
        "{cl:?}"
    );
}

#[test]
fn clearance_parameters_are_validated() {
    let err = |f: &dyn Fn(&mut Scenario)| {
        let mut s = clearance(Scenario::default(), 0.2e-3);
        f(&mut s);
        Model::new(&s).unwrap_err().to_string()
    };
    assert_eq!(
        err(&|s| s.joint.clearance = 0.0),
        "joint.clearance = 0: must be > 0"
    );
    assert_eq!(
        err(&|s| s.joint.damping = -1e-4),
        "joint.damping = -0.0001: must be ≥ 0"
    );
    assert_eq!(
        err(&|s| s.joint.initial_angle = Some(f64::NAN)),
        "joint.initial_angle = NaN: must be a finite number"
    );
    // A clearance so large that the loop cannot close for some joint position.
    let msg = err(&|s| s.joint.clearance = 0.2);
    assert!(
        msg.contains("mechanism: the loop cannot close at crank angle θ2 = "),
        "{msg}"
    );
}
