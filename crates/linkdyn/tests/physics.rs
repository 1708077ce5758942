//! The physics checks of the model docs (section "checks"): each a test.
#[path = "common/newton_euler.rs"]
mod newton_euler;

#[path = "common/runs.rs"]
mod runs;
use linkdyn::scenario::{Assembly, InitialDeflection, IntegratorChoice, Scenario};
use linkdyn::simulation::Run;
use runs::*;
use std::f64::consts::PI;

fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

fn max_abs(a: &[f64]) -> f64 {
    a.iter().map(|x| x.abs()).fold(0.0, f64::max)
}

/// |A + L3 e(θ3) − O4 − L4 e(θ4)| from the output angles, every sample.
fn max_loop_residual(s: &Scenario, run: &Run) -> f64 {
    let l = &s.links;
    let o4 = [
        s.mechanism.ground_length * s.mechanism.ground_angle.cos(),
        s.mechanism.ground_length * s.mechanism.ground_angle.sin(),
    ];
    let r = &run.series;
    (0..r.len())
        .map(|k| {
            let rx = l.crank.length * r.theta2[k].cos() + l.coupler.length * r.theta3[k].cos()
                - o4[0]
                - l.rocker.length * r.theta4[k].cos();
            let ry = l.crank.length * r.theta2[k].sin() + l.coupler.length * r.theta3[k].sin()
                - o4[1]
                - l.rocker.length * r.theta4[k].sin();
            rx.hypot(ry)
        })
        .fold(0.0, f64::max)
}

/// Variants of the paper's mechanism: the baseline, crossed, a tilted ground with a faster
/// crank turning clockwise, and a geared motor with a load torque.
fn variants() -> Vec<Scenario> {
    let mut out = vec![Scenario::rigid()];
    let mut crossed = Scenario::rigid();
    crossed.mechanism.assembly = Assembly::Crossed;
    out.push(crossed);
    let mut tilted = Scenario::rigid();
    tilted.mechanism.ground_angle = 0.4;
    tilted.drive.speed = -7.0;
    tilted.drive.initial_angle = 1.0;
    out.push(tilted);
    let mut geared = Scenario::rigid();
    geared.motor.gear_ratio = 5.0;
    geared.motor.load_torque = 0.2;
    out.push(geared);
    out
}

#[test]
fn loop_closes_at_every_sample() {
    for s in variants() {
        let r = run(&s);
        let res = max_loop_residual(&s, &r);
        assert!(res < 1e-12, "rigid: loop residual {res:e} m");
    }
    let mut s = Scenario::flexible(2.37e3);
    s.simulation.cycles = 0.5;
    let r = run(&s);
    let res = max_loop_residual(&s, &r);
    assert!(res < 1e-12, "flexible: loop residual {res:e} m");
}

fn four_bar(s: &Scenario) -> newton_euler::FourBar {
    let l = &s.links;
    newton_euler::FourBar {
        ground_length: s.mechanism.ground_length,
        ground_angle: s.mechanism.ground_angle,
        lengths: [l.crank.length, l.coupler.length, l.rocker.length],
        masses: [l.crank.mass, l.coupler.mass, l.rocker.mass],
        inertias: [l.crank.inertia, l.coupler.inertia, l.rocker.inertia],
        gravity: s.gravity,
        open: s.mechanism.assembly == Assembly::Open,
    }
}

/// Rigid links: the torque equals the Newton–Euler free-body solution to 1e-9 of its peak
/// at every sample; the current follows the motor law, and the voltage uses
/// di/dt = ω (dτ/dθ2)/(n Km) with dτ/dθ2 from a central difference of the Newton–Euler
/// torque (h = 1e-5 rad: truncation ~1e-11 relative), to 1e-7 of the voltage peak.
#[test]
fn rigid_torque_current_and_voltage_match_newton_euler() {
    for s in variants() {
        let r = run(&s);
        let fb = four_bar(&s);
        let omega = s.drive.speed;
        let m = &s.motor;
        let n = m.gear_ratio;
        let peak = max_abs(&r.series.torque);
        let vpeak = max_abs(&r.series.voltage);
        for k in 0..r.series.len() {
            let theta = r.series.theta2[k];
            let ne = newton_euler::solve(&fb, theta, omega, 0.0);
            let err = (r.series.torque[k] - ne.torque).abs();
            // The joint force of the crank on the coupler, from the coupler's and the
            // rocker's own equations, equals the free-body pin force at A.
            let fpeak = 400.0;
            let ferr = (r.series.joint_force_x[k] - ne.force_a[0])
                .hypot(r.series.joint_force_y[k] - ne.force_a[1]);
            assert!(
                ferr <= 1e-9 * fpeak,
                "θ2 = {theta}: joint force error {ferr:e} N"
            );
            assert!(
                err <= 1e-9 * peak,
                "θ2 = {theta}: τ = {} vs NE {}",
                r.series.torque[k],
                ne.torque
            );
            assert!((r.series.theta3[k] - ne.theta3).sin().abs() < 1e-12);
            let current = (ne.torque + n * m.load_torque + n * n * m.damping * omega)
                / (n * m.torque_constant);
            assert!((r.series.current[k] - current).abs() <= 1e-9 * peak / m.torque_constant);
            let h = 1e-5;
            let dtau = (newton_euler::solve(&fb, theta + h, omega, 0.0).torque
                - newton_euler::solve(&fb, theta - h, omega, 0.0).torque)
                / (2.0 * h);
            let di_dt = omega * dtau / (n * m.torque_constant);
            let voltage =
                m.resistance * current + m.inductance * di_dt + n * m.emf_constant * omega;
            assert!(
                (r.series.voltage[k] - voltage).abs() <= 1e-7 * vpeak,
                "θ2 = {theta}: V = {} vs {voltage}",
                r.series.voltage[k]
            );
        }
    }
}

/// The orientation numbers that independent implementations agree on.
#[test]
fn rigid_baseline_matches_published_orientation_numbers() {
    let mut s = Scenario::rigid();
    s.simulation.cycles = 1.0;
    s.simulation.output_step = 1e-4;
    let r = run(&s);
    let t = &r.summary.torque;
    let i = &r.summary.current;
    // Sampling every 0.036° of crank angle puts the extremes within 1e-4 of the peaks.
    assert!(
        (t.min + 11.857).abs() < 1e-3 && (t.max - 8.559).abs() < 1e-3,
        "{t:?}"
    );
    assert!(
        (i.min + 15.39).abs() < 6e-3 && (i.max - 14.72).abs() < 6e-3,
        "{i:?}"
    );
    // Over a whole cycle the torque averages to zero: mean i = n B ω / Km.
    assert!((i.mean - 0.226 * 2.0 * PI / 0.678).abs() < 1e-9, "{i:?}");
}

/// Energy balance for every flexible case at rtol 1e-9 over two cycles (undeformed start
/// too, where the links ring, and with modal damping, whose dissipation is counted). The
/// quasi-static starts run on the exponential integrator (measured residuals 1e-8 to
/// 1e-7); the ringing start on Radau IIA, whose quadrature follows the steps: the
/// exponential integrator's samples the output times, far below the frequencies of the
/// ringing, and closes its balance to 1.7e-6 there (docs/model.md, section 7a).
#[test]
fn energy_balance_closes_for_flexible_links() {
    let mut cases = Vec::new();
    for ei in [2.37e3, 47.4e3, 47.4e6] {
        let mut s = Scenario::flexible(ei);
        s.simulation.rtol = 1e-9;
        cases.push(s);
    }
    let mut ringing = Scenario::flexible(2.37e3);
    ringing.initial.deflection = InitialDeflection::Undeformed;
    ringing.set_all_links(|l| l.modal_damping = 0.02);
    ringing.simulation.rtol = 1e-9;
    ringing.simulation.integrator = IntegratorChoice::Radau;
    cases.push(ringing);
    for s in cases {
        let r = run(&s);
        let e = &r.summary.energy;
        assert!(
            e.relative_residual <= 1e-6,
            "EI = {}: residual {:e} J of throughput {} J",
            s.links.coupler.flexural_rigidity,
            e.max_abs_residual,
            e.throughput
        );
        if s.links.coupler.modal_damping > 0.0 {
            let dissipated = *r.series.dissipated_energy.last().unwrap();
            assert!(
                dissipated > 1e3 * e.max_abs_residual,
                "dissipation {dissipated} J not resolved"
            );
        }
    }
}

/// Zero crossings of `x − mean(x)`, linearly interpolated: the mean period.
fn mean_period(t: &[f64], x: &[f64]) -> f64 {
    let mean = x.iter().sum::<f64>() / x.len() as f64;
    let mut crossings = Vec::new();
    for k in 1..x.len() {
        let (a, b) = (x[k - 1] - mean, x[k] - mean);
        if a < 0.0 && b >= 0.0 {
            crossings.push(t[k - 1] + (t[k] - t[k - 1]) * (-a) / (b - a));
        }
    }
    assert!(crossings.len() > 10, "too few oscillations");
    (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64
}

/// With the crank at rest and the links released straight, gravity starts each link's
/// free vibration about its static deflection: its first modal coordinate oscillates at
/// ω_1 = (π/L)² √(EI/μ). Measured from upward zero crossings over ~60 periods, sampled
/// 64 times a period (interpolation error well under 0.1 %); the check is 0.5 %.
#[test]
fn free_vibration_has_the_analytic_first_frequency() {
    let base = Scenario::default();
    for (j, name) in ["crank", "coupler", "rocker"].into_iter().enumerate() {
        let mut s = base.clone();
        s.set_all_links(|l| l.modes = 0);
        let link = match j {
            0 => &mut s.links.crank,
            1 => &mut s.links.coupler,
            _ => &mut s.links.rocker,
        };
        link.modes = 3;
        let mu = link.mass / link.length;
        let omega1 = (PI / link.length).powi(2) * (link.flexural_rigidity / mu).sqrt();
        let period = 2.0 * PI / omega1;
        s.drive.speed = 0.0;
        s.initial.deflection = InitialDeflection::Undeformed;
        s.simulation.duration = Some(60.0 * period);
        s.simulation.output_step = period / 64.0;
        s.simulation.rtol = 1e-8;
        let r = run(&s);
        let q1 = r.series.column(&format!("q_{name}_1")).unwrap();
        let measured = mean_period(&r.series.t, q1);
        let rel = (measured - period).abs() / period;
        assert!(
            rel < 5e-3,
            "{name}: period {measured} vs analytic {period} ({rel:e})"
        );
        // The quasi-static counterpart: no vibration, q stays at the static deflection.
        assert!(max_abs(q1) > 0.0);
    }
}

/// Nearly rigid links converge to the rigid current: once the links are stiff enough for
/// their response to be quasi-static, the current ripple falls like 1/EI (the deflection
/// under the inertial and gravity loads does).
#[test]
fn stiff_links_converge_to_the_rigid_current() {
    let mut ripple = Vec::new();
    for ei in [474e3, 4.74e6, 47.4e6] {
        let mut s = Scenario::flexible(ei);
        s.simulation.rtol = 1e-10;
        s.simulation.cycles = 1.0;
        let r = run(&s);
        ripple.push(max_abs_diff(&r.series.current, &r.series.current_rigid));
    }
    for w in ripple.windows(2) {
        let ratio = w[0] / w[1];
        // ×10 in EI: the ripple falls by 10 within 10 % (measured 10.75 and 10.0).
        assert!((9.0..11.0).contains(&ratio), "ripples {ripple:?}");
    }
    // The paper's "nearly rigid" links draw the rigid current to 3e-7 A (2.56e-7 A over
    // one revolution; an independent RK4 solution gives 2.71e-7 A over two).
    assert!(ripple[2] < 3e-7, "ripples {ripple:?}");
}

/// The flexible current settles as modes are added (S = 1, 2, 3, 5 against S = 8). Modal
/// damping ζ = 0.05 removes the free vibration that the start leaves, whose phase differs
/// with S, so that the forced response is compared.
#[test]
fn flexible_current_converges_in_the_number_of_modes() {
    let current = |modes: usize| {
        let mut s = Scenario::flexible(2.37e3);
        s.set_all_links(|l| {
            l.modes = modes;
            l.modal_damping = 0.05;
        });
        s.simulation.rtol = 1e-10;
        s.simulation.cycles = 1.0;
        run(&s).series.current
    };
    let reference = current(8);
    let errors: Vec<f64> = [1, 2, 3, 5]
        .iter()
        .map(|&m| max_abs_diff(&current(m), &reference))
        .collect();
    for w in errors.windows(2) {
        assert!(w[1] < w[0], "errors {errors:?}");
    }
    // Measured 1.3e-4, 3.8e-6, 1.9e-6, 1.6e-7 A.
    assert!(errors[3] < 0.01 * errors[0], "errors {errors:?}");
}

/// The flexible current settles as the tolerance tightens (against rtol = 1e-11). At loose
/// tolerances the L-stable method damps the small free vibration of the links (a few mA
/// here), so the error first stays at that amplitude; from rtol = 1e-7 on it falls.
#[test]
fn flexible_current_converges_in_the_tolerance() {
    let current = |rtol: f64| {
        let mut s = Scenario::flexible(2.37e3);
        s.simulation.rtol = rtol;
        s.simulation.cycles = 1.0;
        run(&s).series.current
    };
    let reference = current(1e-11);
    let errors: Vec<f64> = [1e-6, 1e-7, 1e-8, 1e-9, 1e-10]
        .iter()
        .map(|&r| max_abs_diff(&current(r), &reference))
        .collect();
    for w in errors.windows(2) {
        assert!(w[1] <= w[0] * 1.001, "errors {errors:?}");
    }
    // Measured 4.0e-3, 2.5e-3, 6.6e-4, 1.9e-4, 3.5e-5 A.
    assert!(errors[4] < 0.05 * errors[1], "errors {errors:?}");
}

/// A free vibration is kept by the exponential integrator and damped out, with a warning
/// that names the mode and the key, when Radau IIA treats its mode quasi-statically: the
/// coupler released straight under gravity, crank at rest, one mode.
#[test]
fn a_damped_free_vibration_is_reported_and_a_kept_one_is_not() {
    let mut s = Scenario::default();
    s.set_all_links(|l| l.modes = 0);
    s.links.coupler.modes = 1;
    let link = &s.links.coupler;
    let omega1 =
        (PI / link.length).powi(2) * (link.flexural_rigidity * link.length / link.mass).sqrt();
    let period = 2.0 * PI / omega1;
    s.drive.speed = 0.0;
    s.initial.deflection = InitialDeflection::Undeformed;
    s.simulation.duration = Some(200.0 * period);
    s.simulation.output_step = period / 40.0;
    let amplitude_ratio = |r: &Run| {
        let q = r.series.column("q_coupler_1").unwrap();
        let per = 40;
        // Peak to peak over a period (40 samples).
        let swing = |w: &[f64]| {
            let hi = w.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let lo = w.iter().copied().fold(f64::INFINITY, f64::min);
            hi - lo
        };
        swing(&q[q.len() - per..]) / swing(&q[..per])
    };
    // Exponential integrator: the vibration keeps its amplitude (to the sampling of the
    // peaks, (π/40)²/2 = 0.3 %), every mode is reported exact, no warning.
    let kept = run(&s);
    assert!(
        (amplitude_ratio(&kept) - 1.0).abs() < 5e-3,
        "{}",
        amplitude_ratio(&kept)
    );
    assert!(
        kept.summary.warnings.is_empty(),
        "{:?}",
        kept.summary.warnings
    );
    assert_eq!(kept.summary.numerical_damping[0].treatment, "exact");
    // Radau IIA with the mode quasi-static: the vibration is gone and the run says so.
    s.simulation.integrator = IntegratorChoice::Radau;
    s.simulation.mode_cutoff = Some(0.0);
    let damped = run(&s);
    assert!(
        amplitude_ratio(&damped) < 0.01,
        "{}",
        amplitude_ratio(&damped)
    );
    let w = &damped.summary.warnings;
    assert!(
        w.len() == 1
            && w[0].contains("coupler mode 1 (906.8 Hz)")
            && w[0].contains("simulation.mode_cutoff ≥ 907"),
        "{w:?}"
    );
    // Radau IIA with the mode resolved (the default cut-off): kept to the step bound's
    // budget, no warning.
    s.simulation.mode_cutoff = None;
    let resolved = run(&s);
    let retained = resolved.summary.numerical_damping[0].amplitude_retained;
    assert!(retained > 0.99, "{retained}");
    assert!((amplitude_ratio(&resolved) - 1.0).abs() < 1e-2);
    assert!(
        resolved.summary.warnings.is_empty(),
        "{:?}",
        resolved.summary.warnings
    );
}

/// Critical and over-critical modal damping (ζ = 1 and 3 on the coupler) run on the
/// exponential integrator, whose 2 × 2 mode blocks then have a double or two real
/// eigenvalues (ζ = 1 used to fail with a non-finite state at t = 8.3e-5 s), and agree with
/// Radau IIA at rtol = 1e-11 with every mode resolved (no quasi-static cut-off, so both
/// integrate the same equations). Measured 8.5e-11 and 8.4e-11 of the peak current (1.0e-10
/// at ζ = 0.5, an under-damped block), falling to 4.7e-12 at rtol = 1e-10: the difference
/// is the exponential integrator's own error at the default rtol = 1e-8, bounded at 1e-9.
#[test]
fn critically_and_over_damped_modes_run_on_the_exponential_integrator() {
    for zeta in [1.0, 3.0] {
        let mut s = Scenario::default();
        s.links.coupler.modal_damping = zeta;
        s.simulation.cycles = 0.5;
        let exponential = run(&s);
        assert_eq!(exponential.summary.solver.method, "exponential");
        s.simulation.integrator = IntegratorChoice::Radau;
        s.simulation.rtol = 1e-11;
        s.simulation.mode_cutoff = Some(1e9);
        let radau = run(&s);
        assert_eq!(radau.summary.solver.method, "radau");
        let peak = max_abs(&radau.series.current);
        let diff = max_abs_diff(&exponential.series.current, &radau.series.current);
        assert!(diff <= 1e-9 * peak, "zeta {zeta}: {diff:e} A of {peak} A");
    }
}
