//! The flexible links with a contact joint, run at the defaults, against the full model
//! the scenario describes: every mode integrated with the scenario's damping, none
//! condensed, resolved by the five-stage Radau IIA method at a tolerance 1000 × tighter.
#[path = "common/runs.rs"]
mod runs;
use linkdyn::scenario::{JointKind, Scenario};
use runs::*;

fn contact(cycles: f64) -> Scenario {
    let mut s = Scenario::default();
    s.joint.model = JointKind::Contact;
    s.simulation.cycles = cycles;
    s
}

/// The default contact run (flexible links, EI = 47.4e3, ζ = 0) over its first revolution
/// and 50 ms more (1.06 revolutions): in contact until 0.956 s, then 17 impacts in 45 ms. Its current stays within 1e-3 of the
/// peak of the full model at rtol 1e-11 (every mode resolved, none condensed) up to the
/// first impact (measured 5.4e-10) and within 2 % in the 50 ms after it (measured 4.2e-4;
/// the full model's own runs at rtol 1e-8 and 1e-11 agree to 2.7e-4 there; a default that
/// damps the quasi-static modes at ζ ≥ 0.1 was 148 A, 60 %, apart, one that condenses the
/// rocker's third mode 19 %, one that resolves only the modes below 3 × the contact's
/// rate 4 %).
#[test]
fn the_default_run_follows_the_full_model_through_the_first_impacts() {
    let default = run(&contact(1.06));
    let mut full = contact(1.06);
    full.simulation.mode_cutoff = Some(1e6);
    full.simulation.condensation_cutoff = Some(1e9);
    full.simulation.rtol = 1e-11;
    full.simulation.max_steps = Some(10_000_000);
    let full = run(&full);
    assert!(full
        .summary
        .numerical_damping
        .iter()
        .all(|m| m.treatment == "resolved"));
    let (a, b) = (&default.series, &full.series);
    assert_eq!(a.len(), b.len());
    let peak = b.current.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let first = b.impacts.iter().position(|&n| n > 0.0).unwrap();
    let t_first = b.t[first];
    assert!(
        (0.95..0.96).contains(&t_first),
        "first impact at {t_first} s"
    );
    let worst = |range: std::ops::Range<usize>| {
        range
            .map(|k| (a.current[k] - b.current[k]).abs())
            .fold(0.0_f64, f64::max)
            / peak
    };
    let after = b.t.iter().position(|&t| t > t_first + 0.05).unwrap();
    let (before, following) = (worst(0..first), worst(first..after));
    assert!(
        before <= 1e-3,
        "{before:e} of the peak before the first impact"
    );
    assert!(
        following <= 2e-2,
        "{following:e} of the peak in the 50 ms after it"
    );
}

/// The scenario's modal damping is the run's, on every mode, resolved or quasi-static:
/// ζ = 0.02 and ζ = 0 give different runs, the damped one dissipates more (its modes'
/// `2 ζ ω` terms, counted in the energy balance, which closes for both), and the summary
/// states the ratio each mode's equations carried and that it came from the scenario.
/// (Before 2026-12-24 the quasi-static modes were damped at ζ ≥ 0.1 whatever the scenario
/// said, and 20 revolutions at ζ = 0.02 were the run at ζ = 0, bit for bit.)
#[test]
fn the_scenarios_modal_damping_is_the_runs_on_every_mode() {
    let mut runs = Vec::new();
    for zeta in [0.0, 0.02] {
        let mut s = contact(0.5);
        for link in [
            &mut s.links.crank,
            &mut s.links.coupler,
            &mut s.links.rocker,
        ] {
            link.modal_damping = zeta;
        }
        let r = run(&s);
        let modes = &r.summary.numerical_damping;
        assert_eq!(modes.len(), 9);
        for m in modes {
            assert!(
                (m.damping_ratio - zeta).abs() < 1e-15,
                "{} mode {}: ζ = {}",
                m.link,
                m.mode,
                m.damping_ratio
            );
            assert_eq!(m.damping_source, "scenario");
        }
        assert!(modes.iter().any(|m| m.treatment == "quasi-static"));
        runs.push(r);
    }
    let (a, b) = (&runs[0].series.current, &runs[1].series.current);
    let difference = a
        .iter()
        .zip(b)
        .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()));
    let peak = a.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    // Far above round-off (1e-13 of the peak between orderings of the same sums).
    assert!(
        difference > 1e-7 * peak,
        "ζ changed the current by {difference:e} A"
    );
    let dissipated = |r: &linkdyn::simulation::Run| *r.series.dissipated_energy.last().unwrap();
    assert!(
        dissipated(&runs[1]) > dissipated(&runs[0]),
        "{} J against {} J",
        dissipated(&runs[1]),
        dissipated(&runs[0])
    );
    for r in &runs {
        assert_energy_closes(r);
    }
}
