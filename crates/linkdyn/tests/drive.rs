//! The free crank: the DC motor under PI speed control, or at a given voltage.
#[path = "common/runs.rs"]
mod runs;
use linkdyn::model::Model;
use linkdyn::scenario::{DriveMode, DriveStart, Scenario, VoltageSpec};
use runs::*;

fn closed_loop(mut s: Scenario, kp: f64, ki: f64) -> Scenario {
    s.drive.mode = DriveMode::ClosedLoop;
    s.drive.controller.kp = kp;
    s.drive.controller.ki = ki;
    s.drive.controller.voltage_limit = 1e6;
    s
}

/// Stiff PI gains converge to the constant-speed current and voltage: each ×10 in the
/// gains cuts the current error and the speed ripple by more than 5.
#[test]
fn stiff_gains_converge_to_the_constant_speed_drive() {
    let mut errors = Vec::new();
    let mut ripples = Vec::new();
    for kp in [100.0, 1000.0, 10000.0] {
        let mut s = closed_loop(Scenario::rigid(), kp, 10.0 * kp);
        s.simulation.cycles = 1.0;
        let r = run(&s);
        errors.push(max_deviation_from_ideal(&r));
        ripples.push(r.summary.drive.unwrap().speed_ripple);
        if kp == 10000.0 {
            // The voltage approaches the constant-speed voltage too.
            let mut cs = Scenario::rigid();
            cs.simulation.cycles = 1.0;
            let v = run(&cs).summary.voltage;
            let vcl = r.summary.voltage;
            assert!(
                (vcl.max - v.max).abs() < 0.05 * v.max
                    && (vcl.min - v.min).abs() < 0.05 * v.min.abs(),
                "{vcl:?} vs {v:?}"
            );
        }
    }
    for w in errors.windows(2) {
        assert!(w[1] < 0.2 * w[0], "current errors {errors:?}");
    }
    for w in ripples.windows(2) {
        assert!(w[1] < 0.2 * w[0], "speed ripples {ripples:?}");
    }
}

/// An unloaded motor (a featherweight mechanism, no gravity, no load torque) at constant
/// voltage settles at θ̇2 = Km V / (n (R B + Km Kg)) on the crank side.
#[test]
fn unloaded_motor_settles_at_its_no_load_speed() {
    let mut s = Scenario::rigid();
    s.set_all_links(|l| {
        l.mass = 1e-9;
        l.inertia = 1e-12;
    });
    s.gravity = 0.0;
    s.motor.gear_ratio = 2.0;
    s.motor.load_torque = 0.0;
    s.drive.mode = DriveMode::Voltage;
    s.drive.voltage = VoltageSpec::Constant(12.0);
    s.initial.drive = DriveStart::Rest;
    s.simulation.duration = Some(4.0);
    s.simulation.rtol = 1e-10;
    let r = run(&s);
    let m = &s.motor;
    let expected = m.torque_constant * 12.0
        / (m.gear_ratio * (m.resistance * m.damping + m.torque_constant * m.emf_constant));
    let last = *r.series.omega2.last().unwrap();
    // Slowest time constant ≈ 0.1 s: after 4 s the transient is below e^-30.
    assert!(
        (last - expected).abs() < 1e-6 * expected,
        "θ̇2 = {last}, expected {expected}"
    );
    assert_eq!(r.series.omega2[0], 0.0);
}

/// ∫ V i dt = ∫ R i² dt + Δ(½ L i²) + Δ(½ n² J θ̇2²) + ΔE_mech + viscous and load work +
/// mechanism dissipation, to integrator tolerance, rigid and flexible links, with the
/// clearance link.
#[test]
fn electrical_energy_balance_closes() {
    let cases = [Scenario::rigid(), Scenario::flexible(2.37e3), {
        let mut s = Scenario::rigid();
        s.joint.model = linkdyn::scenario::JointKind::ClearanceLink;
        s
    }];
    for s in cases {
        let mut s = closed_loop(s, 50.0, 500.0);
        s.drive.controller.voltage_limit = 40.0;
        s.simulation.rtol = 1e-9;
        let r = run(&s);
        assert_energy_closes(&r);
        let copper: f64 = r.series.copper_loss.iter().sum::<f64>() * s.simulation.output_step;
        assert!(copper > 1.0, "copper loss {copper} J");
    }
}

/// The output never exceeds its limit, and after a saturating step (spin-up from rest) the
/// back-calculation keeps the integral from winding up: the speed overshoot stays small.
#[test]
fn voltage_limit_holds_and_the_integral_does_not_wind_up() {
    let mut s = closed_loop(Scenario::rigid(), 50.0, 500.0);
    s.drive.controller.voltage_limit = 24.0;
    s.initial.drive = DriveStart::Rest;
    s.simulation.cycles = 3.0;
    let r = run(&s);
    let peak_v = r.summary.voltage.max.max(-r.summary.voltage.min);
    assert!(peak_v <= 24.0 * (1.0 + 1e-12), "peak voltage {peak_v}");
    let d = r.summary.drive.unwrap();
    assert!(
        d.time_at_voltage_limit_s > 0.05,
        "the step should saturate: {d:?}"
    );
    // The integral stays within what the limit can use: |I| ≤ V_max + kp |e| at all times.
    let worst = r
        .series
        .controller_integral
        .iter()
        .zip(&r.series.omega2)
        .map(|(i, w)| i.abs() - 24.0 - 50.0 * (s.drive.speed - w).abs())
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(worst < 1.0, "integral wound up by {worst} V");
    let peak_speed = r.series.omega2.iter().copied().fold(0.0, f64::max);
    assert!(
        peak_speed < 2.0 * s.drive.speed,
        "overshoot to {peak_speed} rad/s"
    );
}

#[test]
fn drive_parameters_are_validated() {
    let err = |f: &dyn Fn(&mut Scenario)| {
        let mut s = closed_loop(Scenario::default(), 50.0, 500.0);
        f(&mut s);
        Model::new(&s).unwrap_err().to_string()
    };
    assert_eq!(
        err(&|s| s.drive.controller.kp = 0.0),
        "drive.controller.kp = 0: must be > 0"
    );
    assert_eq!(
        err(&|s| s.drive.controller.voltage_limit = -1.0),
        "drive.controller.voltage_limit = -1: must be > 0"
    );
    assert!(err(&|s| s.motor.inductance = 0.0)
        .starts_with("motor.inductance = 0: must be > 0 when the crank is free"));
    let msg = err(&|s| {
        s.drive.mode = DriveMode::Voltage;
        s.drive.voltage = VoltageSpec::Table(vec![[0.0, 0.0], [1.0, 5.0], [0.5, 6.0]]);
    });
    assert_eq!(
        msg,
        "drive.voltage[2][0] = 0.5: times must increase (previous 1)"
    );
}

/// "Settled" means the speed stays within ±2 % of the reference from that time to the
/// end, for at least the last revolution: loose gains (kp = 50, ki = 500) leave a 71 %
/// speed ripple on the baseline, which never settles; stiff gains on rigid links settle,
/// and stay in the band after.
#[test]
fn settling_is_reported_only_when_the_speed_stays_in_the_band() {
    let s = closed_loop(Scenario::rigid(), 50.0, 500.0);
    let loose = run(&s).summary.drive.unwrap();
    assert!(loose.speed_ripple > 0.5, "{loose:?}");
    assert_eq!(loose.settling_time_s, None, "{loose:?}");
    let r = run(&closed_loop(Scenario::rigid(), 1000.0, 10_000.0));
    let settled = r.summary.drive.unwrap().settling_time_s.expect("settles");
    let band = 0.02 * s.drive.speed;
    for (t, w) in r.series.t.iter().zip(&r.series.omega2) {
        if *t >= settled {
            assert!((w - s.drive.speed).abs() <= band, "outside at t = {t}: {w}");
        }
    }
}

/// The default gains hold the baseline (flexible links, EI = 47.4e3) within ±2 % of the
/// set speed from the steady start on, below the Routh bound and without a warning; from
/// rest they settle within the first revolution of a two-revolution run.
#[test]
fn default_gains_hold_the_baseline_within_two_percent() {
    let mut s = Scenario::default();
    s.drive.mode = DriveMode::ClosedLoop;
    let r = run(&s);
    let d = r.summary.drive.unwrap();
    assert!(d.speed_ripple < 0.02, "{d:?}");
    assert_eq!(d.settling_time_s, Some(0.0), "{d:?}");
    assert!(r.summary.warnings.is_empty(), "{:?}", r.summary.warnings);
    let band = 0.02 * s.drive.speed;
    assert!(r
        .series
        .omega2
        .iter()
        .all(|w| (w - s.drive.speed).abs() <= band));
    s.initial.drive = DriveStart::Rest;
    let d = run(&s).summary.drive.unwrap();
    let settled = d.settling_time_s.expect("settles from rest");
    assert!(settled < 1.0, "{d:?}");
}

/// Above the Routh bound of the motor's loop, ki/kp > R/L + B/J, the run says so.
#[test]
fn an_integral_gain_above_the_routh_bound_is_warned() {
    let s = closed_loop(Scenario::rigid(), 1000.0, 13_000.0);
    let w = run(&s).summary.warnings;
    assert!(
        w.iter()
            .any(|w| w.contains("drive.controller.ki = 13000") && w.contains("Routh")),
        "{w:?}"
    );
}

/// A rest start in voltage mode on the flexible baseline (EI = 47.4e3) runs to the end at
/// the defaults (it used to stop on the 1e6-step limit) and spins the crank up: at 24 V the
/// last revolution's mean speed is positive, the current stays below the stall current
/// V/R = 60 A, and the energy balance closes.
#[test]
fn a_rest_start_in_voltage_mode_runs_at_the_defaults() {
    let mut s = Scenario::default();
    s.drive.mode = DriveMode::Voltage;
    s.initial.drive = DriveStart::Rest;
    let r = run(&s);
    assert_eq!(r.summary.duration, 2.0);
    let d = r.summary.drive.unwrap();
    assert!(d.mean_speed_last_cycle > 1.0, "{d:?}");
    let stall = 24.0 / s.motor.resistance;
    assert!(r.summary.current.max < stall, "{:?}", r.summary.current);
    assert_energy_closes(&r);
}
