//! The explicit initial state (`initial.deflection = "explicit"`, `initial.modal.<body>`):
//! a free vibration of a held mechanism against its closed form, the quasi-static start
//! reproduced when it is given explicitly, and the errors of a wrong description.
use std::f64::consts::PI;

use linkdyn::model::{Model, ModelError};
use linkdyn::scenario::{InitialDeflection, IntegratorChoice, JointKind, ModalStart, Scenario};
use linkdyn::simulation::{simulate, ConstantSpeed};

fn explicit(s: &mut Scenario, body: &str, coordinates: &[f64], rates: &[f64]) {
    s.initial.deflection = InitialDeflection::Explicit;
    s.initial.modal.insert(
        body.to_string(),
        ModalStart {
            coordinates: coordinates.to_vec(),
            rates: rates.to_vec(),
        },
    );
}

/// The crank held still (`drive.speed = 0`), no gravity, no damping: every chord is
/// fixed, the pinned–pinned modes are orthogonal and decoupled, and a mode started at
/// `q(0) = a`, `q̇(0) = v` vibrates as `q(t) = a cos ωt + (v/ω) sin ωt` with
/// `ω = (π/L)² √(EI L / m)`, the others stay at rest. Checked with the exponential
/// integrator (exact for a linear oscillator: to round-off) and with Radau IIA (to its
/// tolerance, 1e-10 here: 1e-6 of the amplitude over 9 periods).
#[test]
fn a_held_mechanism_vibrates_freely_as_the_closed_form() {
    let mut s = Scenario::default();
    s.drive.speed = 0.0;
    s.gravity = 0.0;
    s.simulation.duration = Some(0.01);
    s.simulation.output_step = 1e-5;
    let (a, v) = (2e-6, 0.01);
    explicit(&mut s, "coupler", &[a, 0.0, 0.0], &[v, 0.0, 0.0]);
    let l = &s.links.coupler;
    let omega = (PI / l.length).powi(2) * (l.flexural_rigidity * l.length / l.mass).sqrt();
    let amplitude = (a * a + (v / omega).powi(2)).sqrt();

    for (integrator, rtol, tolerance) in [
        (IntegratorChoice::Auto, 1e-8, 1e-9),
        (IntegratorChoice::Radau, 1e-10, 1e-6),
    ] {
        s.simulation.integrator = integrator;
        s.simulation.rtol = rtol;
        let run = simulate(&Model::new(&s).unwrap(), &mut |_| {}).unwrap();
        let series = &run.series;
        let q = series.column("q_coupler_1").unwrap();
        let mut worst: f64 = 0.0;
        for (&t, &q) in series.t.iter().zip(q) {
            let exact = a * (omega * t).cos() + v / omega * (omega * t).sin();
            worst = worst.max((q - exact).abs());
        }
        assert!(
            worst < tolerance * amplitude,
            "{integrator:?}: {worst:e} m against the amplitude {amplitude:e} m"
        );
        for other in ["q_coupler_2", "q_rocker_1", "q_crank_1"] {
            let largest = series
                .column(other)
                .unwrap()
                .iter()
                .fold(0.0f64, |m, x| m.max(x.abs()));
            assert!(largest < 1e-9 * amplitude, "{other}: {largest:e}");
        }
        // Energy: ½ (m/2) (v² + ω² a²) stays put, and the balance measures against it.
        let stored = 0.25 * l.mass * (v * v + omega * omega * a * a);
        let e0 = series.kinetic_energy[0] + series.elastic_energy[0];
        assert!(
            (e0 - stored).abs() < 1e-12 * stored,
            "{e0} against {stored}"
        );
        let energy = run.summary.energy;
        assert!(energy.scale >= stored && energy.relative_residual < 1e-6);
    }
}

/// The quasi-static start, written out as an explicit start, gives the same run: the
/// explicit coordinates and rates are taken as they are (for the ideal joint with the
/// exponential integrator, and for the clearance link with Radau IIA at a given cut-off
/// and no condensation, so that both runs resolve and integrate the same modes: the
/// quasi-static start alone condenses the crank's, which no joint law reaches; see below
/// for the tolerance of the second).
#[test]
fn an_explicit_start_at_the_quasi_static_state_is_the_quasi_static_run() {
    let mut clearance = Scenario::default();
    clearance.joint.model = JointKind::ClearanceLink;
    clearance.simulation.mode_cutoff = Some(3000.0);
    clearance.simulation.condensation_cutoff = Some(1e9);
    for base in [Scenario::default(), clearance] {
        let mut s = base.clone();
        s.simulation.cycles = 0.5;
        let model = Model::new(&s).unwrap();
        let quasi_static = simulate(&model, &mut |_| {}).unwrap();
        let run_model = match model.simulation.mode_cutoff {
            Some(_) => linkdyn::structural::StructuralPlan::new(&model).integrated(&model),
            None => model.clone(),
        };
        let (y, ydot) = ConstantSpeed::new(&run_model).initial_state().unwrap();
        let joint = y.len()
            - model
                .links()
                .iter()
                .map(|l| l.natural_frequencies().len())
                .sum::<usize>();
        let mut k = joint;
        for (link, name) in model.links().iter().zip(["crank", "coupler", "rocker"]) {
            let n = link.natural_frequencies().len();
            explicit(&mut s, name, &y[k..k + n], &ydot[k..k + n]);
            k += n;
        }
        let given = simulate(&Model::new(&s).unwrap(), &mut |_| {}).unwrap();
        let (a, b) = (&quasi_static.series.current, &given.series.current);
        assert_eq!(a.len(), b.len());
        let scale = a.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let worst = a
            .iter()
            .zip(b)
            .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
        // The clearance link's quasi-static modes carry no damping: where the steps are
        // long against their period the L-stable method damps the small free vibration
        // the start leaves in them, by how much depends on the steps, and the two runs'
        // step sequences part at round-off (4784 and 4769 steps): they agree to the size
        // of that vibration in the current, 1.3e-6 of the peak (1e-9 while those modes
        // were damped at ζ ≥ 0.1, and for the ideal joint, whose exponential method keeps
        // every mode exactly).
        let allowed = match base.joint.model {
            JointKind::Ideal => 1e-9,
            _ => 1e-5,
        };
        assert!(
            worst < allowed * scale,
            "{:?}: {worst:e} A",
            base.joint.model
        );
    }
}

fn error(s: &Scenario) -> String {
    match Model::new(s) {
        Err(e @ ModelError::InvalidValue { .. }) => e.to_string(),
        other => panic!("expected an invalid value, got {other:?}"),
    }
}

#[test]
fn a_wrong_explicit_start_names_the_key_and_what_was_expected() {
    let mut s = Scenario::default();
    explicit(&mut s, "coupler", &[0.0, 0.0], &[]);
    let e = error(&s);
    assert!(
        e.contains("initial.modal.coupler.coordinates") && e.contains("has 2 values"),
        "{e}"
    );

    let mut s = Scenario::default();
    explicit(&mut s, "rod", &[], &[0.1]);
    let e = error(&s);
    assert!(
        e.contains("initial.modal.rod") && e.contains("crank, coupler, rocker"),
        "{e}"
    );

    let mut s = Scenario::default();
    s.links.coupler.modes = 0;
    explicit(&mut s, "coupler", &[], &[0.1]);
    assert!(error(&s).contains("a rigid body has no modal coordinates"));

    let mut s = Scenario::default();
    explicit(&mut s, "rocker", &[0.1, 0.0, 0.0], &[]);
    let e = error(&s);
    assert!(e.contains("small-deflection"), "{e}");

    let mut s = Scenario::default();
    explicit(&mut s, "rocker", &[], &[f64::NAN, 0.0, 0.0]);
    assert!(error(&s).contains("finite"));

    // Modal values without the explicit start are not silently ignored.
    let mut s = Scenario::default();
    explicit(&mut s, "coupler", &[], &[0.1, 0.0, 0.0]);
    s.initial.deflection = InitialDeflection::Undeformed;
    assert!(error(&s).contains("initial.deflection = \"explicit\""));
}
