//! The structural vibration at default settings against converged references, the
//! warnings of runs that damp it, the quasi-static condensation's convergence to the full
//! model, and long contact runs at flat cost.
//!
//! The references (`tests/data/ripple_reference/*.csv`) are the ripple `i − i_rigid` of the
//! paper's cases computed by `examples/ripple_reference.rs`: the classical fourth-order
//! Runge–Kutta method at a fixed step of 0.1 / ω_max (ω_max the fastest mode), an explicit
//! method unrelated to linkdyn's integrators, on the same equations. Each file's first line
//! is the command that made it. Halving the step (0.2 / ω_max against 0.1 / ω_max) changes
//! them by 1.0e-6 (EI = 2.37e3), 4.3e-6 (47.4e3) and 1.2e-4 (47.4e6) of their rms with the
//! ideal joint, and by 1e-9 with the clearance link: converged far below the 1 % the tests
//! ask for.
#[path = "common/runs.rs"]
mod runs;

use linkdyn::scenario::{IntegratorChoice, JointKind, Scenario};
use runs::*;

/// The stored reference ripple of a case, one value per output sample (0.5 ms).
fn reference(name: &str) -> Vec<f64> {
    let path = format!(
        "{}/tests/data/ripple_reference/{name}.csv",
        env!("CARGO_MANIFEST_DIR")
    );
    std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("{path}: {e}"))
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with('t'))
        .map(|l| l.split(',').nth(1).unwrap().parse().unwrap())
        .collect()
}

/// (rms of the difference / rms of the reference, relative error of the largest |value|)
/// over the first `reference.len()` samples (or fewer).
fn errors(ripple: &[f64], reference: &[f64]) -> (f64, f64) {
    let n = ripple.len().min(reference.len());
    let (a, b) = (&ripple[..n], &reference[..n]);
    let rms = |v: &mut dyn Iterator<Item = f64>| {
        let (s, k) = v.fold((0.0, 0), |(s, k), x| (s + x * x, k + 1));
        (s / k as f64).sqrt()
    };
    let diff = rms(&mut a.iter().zip(b).map(|(x, y)| x - y));
    let largest = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    (
        diff / rms(&mut b.iter().copied()),
        (largest(a) - largest(b)).abs() / largest(b),
    )
}

fn case(ei: f64, joint: JointKind) -> Scenario {
    let mut s = Scenario::flexible(ei);
    s.joint.model = joint;
    s
}

/// Runs the paper's three EI with `joint` at default settings and checks the ripple
/// against the references `<prefix>_<EI>`: within 1 % rms and 1 % in its largest value,
/// on `methods` (one per EI), with no warning.
fn assert_defaults_match_the_references(joint: JointKind, prefix: &str, methods: [&str; 3]) {
    let cases = [(2.37e3, "2.37e3"), (47.4e3, "47.4e3"), (47.4e6, "47.4e6")];
    for ((ei, label), method) in cases.into_iter().zip(methods) {
        let name = format!("{prefix}_{label}");
        let r = run(&case(ei, joint));
        let (rms, max) = errors(&r.series.current_deviation(), &reference(&name));
        eprintln!("{name}: rms {rms:.1e}, max {max:.1e}");
        assert!(rms < 0.01 && max < 0.01, "{name}: rms {rms:e}, max {max:e}");
        assert_eq!(r.summary.solver.method, method);
        assert!(r.summary.warnings.is_empty(), "{:?}", r.summary.warnings);
    }
}

/// The paper's Fig. 6 cases (ideal joint, quasi-static start, ζ = 0, S = 3) at default
/// settings. Measured (rms / largest value): 1.3e-7 / 1.1e-7 (EI = 2.37e3), 4.9e-6 /
/// 1.2e-6 (47.4e3), 3.1e-3 / 3.2e-4 (47.4e6). The exponential integrator propagates every
/// mode exactly, so the run resolves all of them and warns of nothing.
#[test]
fn fig6_ripple_at_defaults_matches_the_converged_reference() {
    assert_defaults_match_the_references(JointKind::Ideal, "ideal", ["exponential"; 3]);
}

/// The Fig. 10 cases (clearance link) at default settings, on Radau IIA with the automatic
/// cut-off. Measured 1.0e-3 / 2.3e-4 (2.37e3), 4.8e-5 / 1.2e-6 (47.4e3), 2.9e-5 / 2.0e-7
/// (47.4e6).
#[test]
fn fig10_ripple_at_defaults_matches_the_converged_reference() {
    // The automatic cut-off resolves modes at EI = 2.37e3 and 47.4e3 (five stages), none at
    // 47.4e6 (every mode above 28 kHz; three stages).
    assert_defaults_match_the_references(
        JointKind::ClearanceLink,
        "clearance-link",
        ["radau9", "radau9", "radau"],
    );
}

/// A run that damps the vibration the user looks at says so: the baseline (EI = 47.4e3)
/// on Radau IIA with every mode quasi-static loses 96 % of the ripple's rms (the free
/// vibration of the coupler's first mode), and warns naming that mode, its frequency and
/// the key to set; the resolved run (the default cut-off) warns of nothing.
#[test]
fn an_under_resolved_run_warns_and_a_resolved_one_does_not() {
    let mut s = case(47.4e3, JointKind::Ideal);
    s.simulation.integrator = IntegratorChoice::Radau;
    s.simulation.cycles = 1.0;
    s.simulation.mode_cutoff = Some(0.0);
    let damped = run(&s);
    let reference = reference("ideal_47.4e3");
    let (rms, _) = errors(&damped.series.current_deviation(), &reference);
    assert!(rms > 0.5, "not an under-resolved run: rms error {rms}");
    let w = &damped.summary.warnings;
    assert!(
        w.iter().any(|w| w.contains("coupler mode 1 (906.8 Hz)")
            && w.contains("simulation.mode_cutoff ≥ 907")),
        "{w:?}"
    );
    // Radau IIA at its automatic cut-off resolves the modes that matter (1.3 % rms
    // error over the first revolution, each quasi-static mode under 1 %): no warning.
    s.simulation.mode_cutoff = None;
    let resolved = run(&s);
    assert!(
        resolved.summary.warnings.is_empty(),
        "{:?}",
        resolved.summary.warnings
    );
    let (rms, _) = errors(&resolved.series.current_deviation(), &reference);
    assert!(rms < 0.02, "resolved: rms error {rms}");
}

/// The monitor measures the damping a run's equations apply, not only the step's: a
/// model whose coupler's first mode carries ζ = 0.1 where the scenario says 0 (a damping a
/// run might add) loses the free vibration that mode carries, with steps short enough to
/// keep it (three stages at the automatic cut-off resolve it, |R(ihω)| ≈ 1), and the run
/// warns, naming the mode and both ratios; its summary line says the damping was added.
/// The same model without it warns of nothing. (Before 2026-12-24 the reference envelope
/// decayed by the damping applied, and such a run kept 0.99999999 of the amplitude in its
/// summary, silently.)
#[test]
fn damping_beyond_the_scenarios_warns_whatever_the_step() {
    use linkdyn::model::Model;
    use linkdyn::simulation::simulate;
    let mut s = case(47.4e3, JointKind::Ideal);
    s.simulation.integrator = IntegratorChoice::Radau;
    s.simulation.cycles = 1.0;
    let model = Model::new(&s).unwrap();
    let plain = simulate(&model, &mut |_| {}).unwrap();
    assert!(
        plain.summary.warnings.is_empty(),
        "{:?}",
        plain.summary.warnings
    );
    let mut damped = model.clone();
    damped.link_mut(1).damp_mode_at_least(0, 0.1);
    let r = simulate(&damped, &mut |_| {}).unwrap();
    let line = r
        .summary
        .numerical_damping
        .iter()
        .find(|m| m.link == "coupler" && m.mode == 1)
        .unwrap();
    assert_eq!(line.treatment, "resolved");
    assert!(line.amplitude_retained > 0.999, "{line:?}");
    assert!((line.damping_ratio - 0.1).abs() < 1e-12, "{line:?}");
    assert_eq!(line.damping_source, "added");
    let w = &r.summary.warnings;
    assert!(
        w.iter().any(|w| w.starts_with("coupler mode 1 (906.8 Hz)")
            && w.contains("1.000e-1")
            && w.contains("0.000e0")),
        "{w:?}"
    );
    // The vibration is really gone: most of the ripple, against the stored reference.
    let (rms, _) = errors(&r.series.current_deviation(), &reference("ideal_47.4e3"));
    assert!(rms > 0.5, "rms error {rms}");
}

/// A quasi-static mode's warning says what following its advice costs: the clearance
/// link over two revolutions with every mode quasi-static warns of the coupler's first
/// mode with the steps its step bound takes; the run at that cut-off takes those steps
/// (measured: the estimate 3.6e4, the run 36 054; the bound, not the error control, sets
/// the step there).
#[test]
fn a_quasi_static_warning_states_the_steps_its_advice_costs() {
    let mut s = case(47.4e3, JointKind::ClearanceLink);
    s.simulation.mode_cutoff = Some(0.0);
    let damped = run(&s);
    let warning = damped
        .summary
        .warnings
        .iter()
        .find(|w| w.contains("coupler mode 1 (906.8 Hz)"))
        .unwrap_or_else(|| panic!("{:?}", damped.summary.warnings));
    assert!(
        warning.contains("simulation.mode_cutoff ≥ 907"),
        "{warning}"
    );
    assert!(!warning.contains("raise that too"), "{warning}");
    let estimate: f64 = warning
        .split("takes about ")
        .nth(1)
        .and_then(|rest| rest.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no step estimate in {warning}"));
    s.simulation.mode_cutoff = Some(907.0);
    let resolved = run(&s);
    let steps = resolved.summary.solver.accepted_steps as f64;
    // The estimate is printed to two digits (1.4 % at most).
    assert!(
        (steps / estimate - 1.0).abs() < 0.03,
        "estimate {estimate}, steps {steps}"
    );
}

/// The quasi-static condensation converges to the full model as the cut-off rises (first
/// revolution, EI = 47.4e3, Radau IIA): every mode quasi-static, then the coupler's first
/// mode resolved (906.8 Hz), then the rocker's too (2246.9 Hz), then the coupler's second
/// and the crank's first (3627 and 6381 Hz). Measured rms errors 0.96, 0.097, 0.013,
/// 0.0005.
#[test]
fn condensation_converges_to_the_full_model_as_the_cutoff_rises() {
    let reference = reference("ideal_47.4e3");
    let mut s = case(47.4e3, JointKind::Ideal);
    s.simulation.integrator = IntegratorChoice::Radau;
    s.simulation.cycles = 1.0;
    let errors: Vec<f64> = [0.0, 1000.0, 2500.0, 7000.0]
        .iter()
        .map(|&cutoff| {
            s.simulation.mode_cutoff = Some(cutoff);
            errors(&run(&s).series.current_deviation(), &reference).0
        })
        .collect();
    assert!(errors[0] > 0.5, "{errors:?}");
    for w in errors.windows(2) {
        assert!(w[1] < 0.3 * w[0], "{errors:?}");
    }
    assert!(errors[3] < 0.002, "{errors:?}");
}

/// `simulation.max_steps` is a key, and a run that uses it up says what set the step size
/// and which key would help; the exponential integrator's fixed steps are counted before
/// it starts.
#[test]
fn a_run_out_of_steps_names_the_step_bound_and_the_keys() {
    for (joint, bound, key) in [
        (
            JointKind::Ideal,
            "exponential integrator's fixed step",
            "simulation.rtol",
        ),
        (
            JointKind::ClearanceLink,
            "rocker mode 1 (2246.9 Hz)",
            "simulation.mode_cutoff",
        ),
    ] {
        let mut s = case(47.4e3, joint);
        s.simulation.max_steps = Some(2000);
        let e = run_err(&s);
        assert!(
            e.contains("simulation.max_steps = 2000") && e.contains(bound) && e.contains(key),
            "{e}"
        );
    }
}

/// The default contact scenario (flexible links, EI = 47.4e3, ζ = 0) runs 100 revolutions
/// at a flat cost per revolution (the last ten cost at most 1.5 × the first ten; measured
/// 0.98) with the energy balance closed to 1e-6 of the throughput (measured 3e-11) and
/// nothing dissipated but the contact's hysteresis (ζ = 0, no friction): the automatic
/// cut-off (10 × the contact's own rate, 10.2 kHz) resolves over such a span what it
/// resolves over two revolutions, every reached mode but the rocker's third (20.2 kHz),
/// which is integrated with the scenario's damping (none) and warns of nothing, and the
/// crank's three (no joint law reaches them) are condensed, out of the integrated model
/// whose balance this is.
#[test]
fn hundred_revolutions_of_contact_at_flat_cost() {
    let mut s = case(47.4e3, JointKind::Contact);
    s.simulation.cycles = 100.0;
    let r = run(&s);
    let per_rev = &r.summary.solver.steps_per_revolution;
    assert_eq!(per_rev.len(), 100);
    let first: usize = per_rev[..10].iter().sum();
    let last: usize = per_rev[90..].iter().sum();
    assert!(
        (last as f64) <= 1.5 * first as f64,
        "steps per revolution {per_rev:?}"
    );
    assert_energy_closes(&r);
    let modes = &r.summary.numerical_damping;
    assert_eq!(
        modes.iter().filter(|m| m.treatment == "condensed").count(),
        3
    );
    assert_eq!(
        modes.iter().filter(|m| m.treatment == "resolved").count(),
        5
    );
    assert!(r.summary.warnings.is_empty(), "{:?}", r.summary.warnings);
    for m in modes {
        assert_eq!(
            (m.damping_ratio, m.damping_source.as_str()),
            (0.0, "scenario")
        );
    }
    let contact = r.summary.contact.unwrap();
    assert!(contact.impacts_per_revolution > 1.0, "{contact:?}");
}

/// The exponential integrator's premise: at a prescribed crank with an ideal joint the
/// modal accelerations are `a_i = −w_i(t) q_i − c_i q̇_i + F_i(t)` with the oscillator
/// coefficients the system states (`w = ω² − θ̇_j²`, `c = 2ζω`), and nothing else depends
/// on the state: the finite-difference Jacobian of `a` equals `−diag(w)` and `−diag(c)`
/// to 1e-7 of the largest coefficient, at an arbitrary state and time.
#[test]
fn the_modal_equations_are_the_stated_oscillators() {
    use linkdyn::integration::OscillatorSystem;
    use linkdyn::model::Model;
    use linkdyn::simulation::ConstantSpeed;
    let mut s = case(2.37e3, JointKind::Ideal);
    s.set_all_links(|l| l.modal_damping = 0.01);
    let model = Model::new(&s).unwrap();
    let mut sys = ConstantSpeed::new(&model);
    let n = sys.free_coordinates();
    let t = 0.37;
    let y: Vec<f64> = (0..n).map(|k| 1e-5 * (k as f64 - 3.0)).collect();
    let v: Vec<f64> = (0..n).map(|k| 1e-3 * (2.0 - k as f64)).collect();
    let (mut w, mut c) = (vec![0.0; n], vec![0.0; n]);
    sys.oscillators(t, &mut w, &mut c).unwrap();
    let largest = w.iter().copied().fold(0.0, f64::max);
    let largest_c = c.iter().copied().fold(0.0, f64::max);
    let accel = |sys: &mut ConstantSpeed, y: &[f64], v: &[f64]| {
        sys.evaluate(t, y, v).unwrap();
        sys.accelerations().to_vec()
    };
    let base = accel(&mut sys, &y, &v);
    for k in 0..n {
        for (wrt_rate, expected) in [(false, &w), (true, &c)] {
            let (mut yp, mut vp) = (y.clone(), v.clone());
            let delta = if wrt_rate { 1e-3 } else { 1e-8 };
            if wrt_rate {
                vp[k] += delta;
            } else {
                yp[k] += delta;
            }
            let a = accel(&mut sys, &yp, &vp);
            for i in 0..n {
                let derivative = (a[i] - base[i]) / delta;
                let want = if i == k { -expected[k] } else { 0.0 };
                // Finite-difference round-off: 1e-7 of the largest coefficient.
                let tol = 1e-7 * if wrt_rate { largest_c } else { largest };
                assert!(
                    (derivative - want).abs() < tol,
                    "∂a_{i}/∂{}_{k} = {derivative}, expected {want}",
                    if wrt_rate { "v" } else { "q" }
                );
            }
        }
    }
}

/// A run that resolves modes takes five stages by default, and they reproduce the three
/// stages' solution: the clearance link at EI = 47.4e3 over two revolutions (the coupler's
/// and the rocker's first modes resolved) agrees with the run forced onto three stages to
/// 5e-5 of the ripple's rms (measured 1.2e-5 at rtol 1e-8), each keeps its resolved modes'
/// free vibration above 99.5 %, and neither warns. The quasi-static modes (the coupler's
/// and the rocker's second and third) carry the scenario's damping, none, so the small
/// free vibration the quasi-static start leaves in them is kept where a method's steps are
/// short against its period and damped where they are long, and the two methods' steps
/// differ (five stages take 5.7 × fewer): that, not the resolved modes, is the difference.
/// (With the quasi-static modes damped at ζ ≥ 0.1, as before 2026-12-24, it was 9e-8.)
#[test]
fn five_stages_reproduce_three_on_a_resolved_run() {
    let five = run(&case(47.4e3, JointKind::ClearanceLink));
    let mut s = case(47.4e3, JointKind::ClearanceLink);
    s.simulation.integrator = IntegratorChoice::Radau;
    let three = run(&s);
    assert_eq!(five.summary.solver.method, "radau9");
    assert_eq!(three.summary.solver.method, "radau");
    let (rms, max) = errors(
        &five.series.current_deviation(),
        &three.series.current_deviation(),
    );
    assert!(rms < 5e-5 && max < 5e-5, "rms {rms:e}, max {max:e}");
    for r in [&five, &three] {
        assert!(r.summary.warnings.is_empty(), "{:?}", r.summary.warnings);
        let resolved: Vec<_> = r
            .summary
            .numerical_damping
            .iter()
            .filter(|m| m.treatment == "resolved")
            .collect();
        assert_eq!(resolved.len(), 2);
        for m in resolved {
            assert!(m.amplitude_retained > 0.995, "{m:?}");
        }
    }
}
