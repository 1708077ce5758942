//! The interface of Radau5 as a simulation drives it: dense output and its reach, stages
//! and quadratures, landing on stops, restarts, and the errors it reports (invalid
//! options, failing or non-finite right-hand sides, too many steps).
// Tests index several parallel arrays (solution, reference, tableau) by component.
#![allow(clippy::needless_range_loop)]

mod common;

use common::*;
use linkdyn_ode::{radau_b, Radau5, RadauOptions, SolverError};
use nalgebra::DVector;

/// `component_reach` bounds the polynomial's excursion from the step's end over the
/// whole step (the contact-event scan skips steps by it), and is not loose by orders
/// of magnitude.
#[test]
fn component_reach_bounds_the_step_polynomial() {
    let system = sys(2, |_, x, d| {
        d[0] = x[1];
        d[1] = -400.0 * x[0] - 0.5 * x[1];
        Ok(())
    });
    let mut x0 = DVector::zeros(2);
    x0[0] = 1.0;
    let mut s = Radau5::new(system, 0.0, x0, opts(1e-6, 1e-6)).unwrap();
    assert_eq!(
        s.component_reach(0),
        0.0,
        "no polynomial before the first step"
    );
    let mut tightest: f64 = f64::INFINITY;
    while s.t() < 2.0 {
        s.step(2.0).unwrap();
        let (t0, t1) = (s.t_previous(), s.t());
        for i in 0..2 {
            let reach = s.component_reach(i);
            let mut largest: f64 = 0.0;
            for k in 0..=200 {
                let t = t0 + (t1 - t0) * k as f64 / 200.0;
                largest = largest.max((s.interpolate_component(t, i) - s.state()[i]).abs());
            }
            assert!(largest <= reach * (1.0 + 1e-12), "{largest} > {reach}");
            if largest > 0.0 {
                tightest = tightest.min(reach / largest);
            }
        }
    }
    assert!(
        tightest < 10.0,
        "the bound is {tightest} × the excursion at best"
    );
}

/// `combination_reach` bounds the excursion of a combination of components (here the
/// projection of a circular orbit onto its end direction, which moves far less than
/// either component), and equals `component_reach` for a single one.
#[test]
fn combination_reach_bounds_a_projection() {
    let system = sys(4, |_, x, d| {
        d[0] = x[2];
        d[1] = x[3];
        d[2] = -100.0 * x[0];
        d[3] = -100.0 * x[1];
        Ok(())
    });
    let x0 = DVector::from_vec(vec![1.0, 0.0, 0.0, 10.0]);
    let mut s = Radau5::new(system, 0.0, x0, opts(1e-8, 1e-8)).unwrap();
    let mut steps = 0;
    while s.t() < 1.0 {
        s.step(1.0).unwrap();
        steps += 1;
        assert_eq!(s.combination_reach(&[(1, 1.0)]), s.component_reach(1));
        let end = s.state().clone();
        let norm = end[0].hypot(end[1]);
        let u = [end[0] / norm, end[1] / norm];
        let reach = s.combination_reach(&[(0, u[0]), (1, u[1])]);
        let (t0, t1) = (s.t_previous(), s.t());
        let mut largest: f64 = 0.0;
        for k in 0..=200 {
            let t = t0 + (t1 - t0) * k as f64 / 200.0;
            let p = [s.interpolate_component(t, 0), s.interpolate_component(t, 1)];
            largest = largest.max(((p[0] - end[0]) * u[0] + (p[1] - end[1]) * u[1]).abs());
        }
        assert!(largest <= reach * (1.0 + 1e-12), "{largest} > {reach}");
        let full = s.component_reach(0).hypot(s.component_reach(1));
        assert!(reach < full, "projection {reach} against {full}");
    }
    assert!(steps > 10);
}

#[test]
fn dense_output_and_derivative() {
    let system = sys(1, |t, _, d| {
        d[0] = t.cos();
        Ok(())
    });
    let mut s = Radau5::new(system, 0.0, DVector::zeros(1), opts(1e-6, 1e-6)).unwrap();
    let mut out = DVector::zeros(1);
    let (mut max_int, mut max_lin, mut max_der, mut max_sec): (f64, f64, f64, f64) =
        (0.0, 0.0, 0.0, 0.0);
    let mut y_prev = 0.0;
    while s.t() < 10.0 {
        s.step(10.0).unwrap();
        let (t0, t1) = (s.t_previous(), s.t());
        let y1 = s.state()[0];
        // Continuity at both ends.
        s.interpolate(t0, &mut out);
        assert!((out[0] - y_prev).abs() < 1e-13, "{} vs {}", out[0], y_prev);
        s.interpolate(t1, &mut out);
        assert_eq!(out[0], y1);
        for frac in [0.25, 0.5, 0.75] {
            let tm = t0 + frac * (t1 - t0);
            s.interpolate(tm, &mut out);
            assert_eq!(s.interpolate_component(tm, 0), out[0]);
            max_int = max_int.max((out[0] - tm.sin()).abs());
            let lin = y_prev + frac * (y1 - y_prev);
            max_lin = max_lin.max((lin - tm.sin()).abs());
            s.interpolate_derivative(tm, &mut out);
            max_der = max_der.max((out[0] - tm.cos()).abs());
            max_sec = max_sec.max(((y1 - y_prev) / (t1 - t0) - tm.cos()).abs());
        }
        // The derivative of the collocation polynomial equals f at the nodes.
        for (tc, _) in s.stages() {
            s.interpolate_derivative(tc, &mut out);
            assert!((out[0] - tc.cos()).abs() < 1e-12);
        }
        y_prev = y1;
    }
    eprintln!(
        "dense: interp {max_int:.2e} linear {max_lin:.2e} deriv {max_der:.2e} secant {max_sec:.2e} {:?}",
        s.stats()
    );
    // The cubic collocation polynomial is O(h^4) accurate inside the step, the chord
    // only O(h^2): demand two orders of magnitude, and an absolute error of the order
    // of the tolerance.
    assert!(max_int < 1e-2 * max_lin, "{max_int} vs {max_lin}");
    assert!(max_int < 20.0 * 1e-6, "{max_int}");
    assert!(max_der < 1e-2 * max_sec, "{max_der} vs {max_sec}");
}

#[test]
fn quadrature_through_stages() {
    let system = sys(1, |_, x, d| {
        d[0] = -x[0];
        Ok(())
    });
    let rtol = 1e-8;
    let mut s = Radau5::new(system, 0.0, DVector::from_element(1, 1.0), opts(rtol, rtol)).unwrap();
    let b = radau_b();
    let (mut q1, mut q2) = (0.0, 0.0);
    while s.t() < 2.0 {
        s.step(2.0).unwrap();
        let h = s.t() - s.t_previous();
        assert!((h - s.step_size()).abs() <= 1e-15 * s.t().abs().max(1.0));
        for (i, (ti, yi)) in s.stages().iter().enumerate() {
            q1 += h * b[i] * yi[0] * yi[0];
            q2 += h * b[i] * ti * yi[0];
        }
    }
    let e1 = (1.0 - (-4f64).exp()) / 2.0; // int_0^2 e^{-2t} dt
    let e2 = 1.0 - 3.0 * (-2f64).exp(); // int_0^2 t e^{-t} dt
                                        // The quadrature inherits the (tolerance-controlled) accuracy of the stages.
    assert!((q1 - e1).abs() < 10.0 * rtol * e1, "{q1} vs {e1}");
    assert!((q2 - e2).abs() < 10.0 * rtol * e2, "{q2} vs {e2}");
}

#[test]
fn tiny_stop_intervals_do_not_collapse_the_step() {
    let decay = || {
        sys(1, |_, x: &DVector<f64>, d: &mut DVector<f64>| {
            d[0] = -x[0];
            Ok(())
        })
    };
    let run = |tiny: bool| {
        let mut s = Radau5::new(
            decay(),
            0.0,
            DVector::from_element(1, 1.0),
            opts(1e-8, 1e-8),
        )
        .unwrap();
        run_to(&mut s, 0.3).unwrap();
        let before = s.stats().accepted;
        if tiny {
            // A 1e-10 step (clipped to the stop), then a stop one ulp away (below the
            // resolvable step: advanced by an Euler update).
            assert_eq!(s.step(0.3 + 1e-10).unwrap(), 0.3 + 1e-10);
            let next = f64::from_bits(s.t().to_bits() + 1);
            assert_eq!(s.step(next).unwrap(), next);
            assert!((s.state()[0] - (-next).exp()).abs() < 1e-8);
        }
        run_to(&mut s, 1.0).unwrap();
        assert!((s.state()[0] - (-1f64).exp()).abs() < 1e-8);
        s.stats().accepted - before
    };
    let plain = run(false);
    let tiny = run(true);
    // The two extra stops cost two steps; the planned step size survives them.
    assert!(tiny <= plain + 3, "{tiny} vs {plain}");
}

#[test]
fn lands_on_every_stop_and_restarts() {
    let system = sys(1, |_, x, d| {
        d[0] = -x[0];
        Ok(())
    });
    let mut s = Radau5::new(system, 0.0, DVector::from_element(1, 1.0), opts(1e-8, 1e-8)).unwrap();
    assert_eq!(s.t_previous(), 0.0);
    for k in 1..=10 {
        let stop = 0.1 * k as f64;
        while s.t() < stop {
            let t = s.step(stop).unwrap();
            assert!(t <= stop);
        }
        assert_eq!(s.t(), stop);
    }
    assert!((s.state()[0] - (-1f64).exp()).abs() < 1e-7);
    let before = s.stats();
    // Restart at t = 1 with a doubled state (a discontinuity).
    let x = s.state() * 2.0;
    s.restart(1.0, x, None).unwrap();
    assert_eq!(s.t_previous(), 1.0);
    assert_eq!(s.step_size(), 0.0);
    assert_eq!(s.stats().accepted, before.accepted);
    run_to(&mut s, 2.0).unwrap();
    assert!((s.state()[0] - 2.0 * (-2f64).exp()).abs() < 1e-7);
    assert!(s.stats().jacobian_evaluations > before.jacobian_evaluations);
    let st = s.stats();
    assert_eq!(st.steps, st.accepted + st.rejected);
    // Restart with a given step: the first step uses it.
    let x = s.state().clone();
    s.restart(2.0, x, Some(1e-3)).unwrap();
    s.step(3.0).unwrap();
    assert!((s.step_size() - 1e-3).abs() < 1e-18);
}

#[test]
fn invalid_options_are_named() {
    let mk = || {
        sys(2, |_, _, d| {
            d.fill(0.0);
            Ok(())
        })
    };
    let x0 = DVector::zeros(2);
    let cases: Vec<(RadauOptions, &str)> = vec![
        (opts(-1.0, 1e-6), "rtol = -1"),
        (opts(1.0, 1e-6), "rtol = 1"),
        (opts(1e-17, 1e-6), "rtol = "),
        (opts(f64::NAN, 1e-6), "rtol = NaN"),
        (opts(1e-6, -1.0), "atol = -1"),
        (opts(1e-6, f64::INFINITY), "atol = inf"),
        (
            RadauOptions {
                scale: Some(DVector::from_element(3, 1.0)),
                ..opts(1e-6, 1e-6)
            },
            "scale has length 3",
        ),
        (
            RadauOptions {
                scale: Some(DVector::from_vec(vec![1.0, 0.0])),
                ..opts(1e-6, 1e-6)
            },
            "scale[1] = 0",
        ),
        (
            RadauOptions {
                initial_step: Some(-0.1),
                ..opts(1e-6, 1e-6)
            },
            "initial_step = -0.1",
        ),
        (
            RadauOptions {
                max_step: 0.0,
                ..opts(1e-6, 1e-6)
            },
            "max_step = 0",
        ),
        (
            RadauOptions {
                max_steps: 0,
                ..opts(1e-6, 1e-6)
            },
            "max_steps = 0",
        ),
        (
            RadauOptions {
                max_newton_iterations: 0,
                ..opts(1e-6, 1e-6)
            },
            "max_newton_iterations = 0",
        ),
    ];
    for (o, needle) in cases {
        match Radau5::new(mk(), 0.0, x0.clone(), o) {
            Err(SolverError::InvalidOptions(m)) => {
                assert!(m.contains(needle), "{m:?} should contain {needle:?}");
                assert!(m.contains("must"), "{m:?} should state the rule");
            }
            Err(e) => panic!("{needle}: unexpected {e:?}"),
            Ok(_) => panic!("{needle}: accepted"),
        }
    }
    // Wrong x0 length, non-finite x0, t_stop in the past.
    assert!(matches!(
        Radau5::new(mk(), 0.0, DVector::zeros(3), RadauOptions::default()),
        Err(SolverError::InvalidOptions(m)) if m.contains("x0 has length 3")
    ));
    assert!(matches!(
        Radau5::new(mk(), 1.0, DVector::from_vec(vec![0.0, f64::NAN]), RadauOptions::default()),
        Err(SolverError::NonFiniteState { t }) if t == 1.0
    ));
    let mut s = Radau5::new(mk(), 1.0, x0.clone(), RadauOptions::default()).unwrap();
    assert!(
        matches!(s.step(0.5), Err(SolverError::InvalidOptions(m)) if m.contains("t_stop = 0.5"))
    );
    assert_eq!(s.step(1.0), Ok(1.0));
}

#[test]
fn failing_rhs_is_reported_near_the_failure_time() {
    let system = sys(1, |t, x, d| {
        if t > 0.5 {
            return Err(format!("cannot assemble at t = {t}"));
        }
        d[0] = -x[0];
        Ok(())
    });
    let mut s = Radau5::new(
        system,
        0.0,
        DVector::from_element(1, 1.0),
        RadauOptions::default(),
    )
    .unwrap();
    let e = run_to(&mut s, 1.0).unwrap_err();
    let msg = e.to_string();
    eprintln!("{msg} {:?}", s.stats());
    match &e {
        SolverError::RhsFailure { t, message } => {
            assert!((t - 0.5).abs() < 1e-9 && *t <= 0.5, "{t}");
            assert!(message.contains("cannot assemble"));
        }
        SolverError::StepSizeTooSmall { t, .. } => assert!((t - 0.5).abs() < 1e-9, "{t}"),
        other => panic!("unexpected {other:?}"),
    }
    assert!(
        msg.contains("t = 0.5") || msg.contains("t = 0.4999"),
        "{msg}"
    );
    // The solution up to the failure is still correct.
    assert!((s.state()[0] - (-s.t()).exp()).abs() < 1e-5);

    // An rhs that fails at the initial point.
    let bad = sys(1, |_, _, _| Err("no".to_string()));
    assert!(matches!(
        Radau5::new(bad, 0.0, DVector::zeros(1), RadauOptions::default()),
        Err(SolverError::RhsFailure { t, .. }) if t == 0.0
    ));
}

#[test]
fn non_finite_derivative_is_reported() {
    let system = sys(1, |t, x, d| {
        d[0] = if t > 0.5 { f64::NAN } else { -x[0] };
        Ok(())
    });
    let mut s = Radau5::new(
        system,
        0.0,
        DVector::from_element(1, 1.0),
        RadauOptions::default(),
    )
    .unwrap();
    let e = run_to(&mut s, 1.0).unwrap_err();
    assert!(
        matches!(e, SolverError::NonFiniteState { t } if (t - 0.5).abs() < 1e-9),
        "{e:?}"
    );
}

#[test]
fn too_many_steps() {
    let system = sys(1, |_, x, d| {
        d[0] = -x[0];
        Ok(())
    });
    let o = RadauOptions {
        max_steps: 5,
        ..opts(1e-10, 1e-10)
    };
    let mut s = Radau5::new(system, 0.0, DVector::from_element(1, 1.0), o).unwrap();
    let e = run_to(&mut s, 100.0).unwrap_err();
    assert!(
        matches!(e, SolverError::TooManySteps { max_steps: 5, .. }),
        "{e:?}"
    );
    assert_eq!(s.stats().steps, 5);
}
