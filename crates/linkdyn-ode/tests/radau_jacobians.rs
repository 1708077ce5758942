//! The Jacobians of the Radau IIA solvers through the public API: analytic ones, the
//! second-order structure (reduced Newton systems), partial refreshes of the fast
//! columns for both stage counts, and a wrong second-order declaration.
// Tests index several parallel arrays (solution, reference, tableau) by component.
#![allow(clippy::needless_range_loop)]

mod common;

use common::*;
use linkdyn_ode::{OdeSystem, Radau5, Radau9, RadauOptions, SolverError};
use nalgebra::DVector;

#[test]
fn analytic_jacobian_is_used() {
    let mut s = Radau5::new(Forced::default(), 0.0, DVector::zeros(1), opts(1e-8, 1e-8)).unwrap();
    run_to(&mut s, 5.0).unwrap();
    let exact = 0.5 * (5f64.sin() - 5f64.cos() + (-5f64).exp());
    assert!((s.state()[0] - exact).abs() < 1e-7);
    // Every Jacobian came from the system, so the rhs count contains no
    // finite-difference columns; the same problem with finite differences takes the
    // same steps (up to rounding-driven decisions) and one more rhs call per Jacobian.
    let st = s.stats();
    assert!(st.jacobian_evaluations >= 1);
    assert_eq!(st.jacobian_evaluations, s.system().jac_calls);
    let fd = sys(1, |t, x, d| {
        d[0] = -x[0] + t.sin();
        Ok(())
    });
    let mut s2 = Radau5::new(fd, 0.0, DVector::zeros(1), opts(1e-8, 1e-8)).unwrap();
    run_to(&mut s2, 5.0).unwrap();
    let st2 = s2.stats();
    eprintln!("analytic {st:?}\nfinite differences {st2:?}");
    assert!(st2.accepted.abs_diff(st.accepted) <= 2);
    let fd_free = st2.rhs_evaluations - st2.jacobian_evaluations;
    assert!(fd_free.abs_diff(st.rhs_evaluations) <= 12, "{fd_free}");
}

/// The chain with velocity damping and a first-order state `z' = −50 z + x_0` that
/// pushes the first mass (so the reduced systems have a lower block larger than the
/// position block, as a free crank's current does), declared second-order or not.
struct DampedChain {
    chain: Chain,
    structured: bool,
}
impl OdeSystem for DampedChain {
    fn dimension(&self) -> usize {
        21
    }
    fn second_order(&self) -> usize {
        if self.structured {
            10
        } else {
            0
        }
    }
    fn rhs(&mut self, t: f64, x: &DVector<f64>, d: &mut DVector<f64>) -> Result<(), String> {
        self.chain.rhs(t, x, d)?;
        for i in 0..10 {
            d[10 + i] -= 0.3 * x[10 + i] * (1.0 + i as f64);
        }
        d[10] += 40.0 * x[20];
        d[20] = -50.0 * x[20] + x[0];
        Ok(())
    }
}

#[test]
fn second_order_structure_gives_the_same_solution() {
    let x0 = DVector::from_fn(
        21,
        |i, _| if i < 10 { 0.01 * (i as f64 + 1.0) } else { 0.0 },
    );
    let run = |structured| {
        let system = DampedChain {
            chain: Chain::new(),
            structured,
        };
        let mut s = Radau5::new(system, 0.0, x0.clone(), opts(1e-8, 1e-8)).unwrap();
        run_to(&mut s, 0.5).unwrap();
        (s.state().clone(), s.stats())
    };
    let (full, full_stats) = run(false);
    let (reduced, reduced_stats) = run(true);
    let size = full.amax();
    // The same method: round-off in the linear algebra changes the step sequence a
    // little, so the two agree to the integration error (internal rtol' ≈ 5e-7), not
    // to round-off; the linear systems themselves agree to round-off (next test).
    assert!(
        (&full - &reduced).amax() < 1e-7 * size,
        "difference {:e} of {size:e}",
        (&full - &reduced).amax()
    );
    let (a, b) = (full_stats.accepted as f64, reduced_stats.accepted as f64);
    assert!(
        (a - b).abs() <= 0.02 * a,
        "{full_stats:?} vs {reduced_stats:?}"
    );
}

/// A mass bouncing on a Hertz wall (`y'' = −g + K max(−y, 0)^1.5`) that carries two
/// stiff, damped linear modes: the Jacobian's `y` columns change within a few steps
/// at each impact, the modes' not at all. `fast` is the declared fast set.
struct Bouncer {
    fast: Vec<usize>,
}
impl OdeSystem for Bouncer {
    fn dimension(&self) -> usize {
        6
    }
    fn second_order(&self) -> usize {
        3
    }
    fn fast_components(&self) -> Vec<usize> {
        self.fast.clone()
    }
    fn rhs(&mut self, _: f64, x: &DVector<f64>, d: &mut DVector<f64>) -> Result<(), String> {
        let (y, q) = (x[0], [x[1], x[2]]);
        let contact = 1e7 * (-y).max(0.0).powf(1.5);
        let modes = [(3e3, 0.2), (2e4, 0.1)];
        let mut back = 0.0;
        for (i, (w, zeta)) in modes.into_iter().enumerate() {
            let stretch = q[i] - 0.1 * y;
            d[1 + i] = x[4 + i];
            d[4 + i] = -w * w * stretch - 2.0 * zeta * w * x[4 + i];
            back += 1e-3 * w * w * stretch;
        }
        d[0] = x[3];
        d[3] = -10.0 + contact + back;
        Ok(())
    }
}

#[test]
fn partial_jacobians_refresh_the_fast_columns_and_keep_the_solution() {
    let x0 = DVector::from_row_slice(&[0.05, 0.005, 0.005, 0.0, 0.0, 0.0]);
    let run = |fast: Vec<usize>, rtol: f64| {
        let options = RadauOptions {
            max_newton_iterations: 15,
            jacobian_reuse: 0.02,
            max_steps: 1_000_000,
            ..opts(rtol, rtol)
        };
        let mut s = Radau5::new(Bouncer { fast }, 0.0, x0.clone(), options).unwrap();
        run_to(&mut s, 0.2).unwrap();
        (s.state().clone(), s.stats())
    };
    let (reference, _) = run(Vec::new(), 1e-12);
    let (whole, whole_stats) = run(Vec::new(), 1e-8);
    let (partial, partial_stats) = run(vec![0, 3], 1e-8);
    // A declaration that misses the nonlinearity: Newton's method then outruns the
    // partial refreshes, and whole ones take over.
    let (wrong, wrong_stats) = run(vec![1, 4], 1e-8);
    eprintln!("whole {whole_stats:?}\npartial {partial_stats:?}\nwrong {wrong_stats:?}");
    let error = |x: &DVector<f64>| {
        (x - &reference)
            .abs()
            .component_div(&x0.abs().add_scalar(1e-3))
            .amax()
    };
    let (e_whole, e_partial, e_wrong) = (error(&whole), error(&partial), error(&wrong));
    eprintln!("errors: whole {e_whole:e}, partial {e_partial:e}, wrong {e_wrong:e}");
    // The Jacobian changes the Newton iterations, not the method: each run is as
    // accurate as the whole-Jacobian one, to within a factor of the error itself.
    assert!(e_whole < 1e-4, "{e_whole:e}");
    assert!(
        e_partial < 3.0 * e_whole.max(1e-6),
        "{e_partial:e} vs {e_whole:e}"
    );
    // A stale Jacobian loosens Newton's stopping test, which estimates the remaining
    // error from the contraction (measured: 2.8e-4 against 1.8e-5); the run still
    // finishes, near the solution.
    assert!(e_wrong < 1e-3, "{e_wrong:e}");
    assert_eq!(whole_stats.partial_jacobians, 0);
    assert!(partial_stats.partial_jacobians > partial_stats.jacobian_evaluations / 2);
    assert!(partial_stats.rhs_evaluations < whole_stats.rhs_evaluations);
    // Every partial refresh that Newton outran at once is followed by a whole one.
    assert!(
        wrong_stats.jacobian_evaluations - wrong_stats.partial_jacobians
            >= wrong_stats.partial_jacobians / 3,
        "{wrong_stats:?}"
    );
}

/// The Jacobian policy is the solver's, whatever the stage count: five stages refresh
/// the fast columns alone as three do and keep the solution, and `partial_jacobians =
/// false` makes every refresh whole, the run of a system that declares no fast
/// components to the bit.
#[test]
fn both_stage_counts_share_the_jacobian_policy() {
    let x0 = DVector::from_row_slice(&[0.05, 0.005, 0.005, 0.0, 0.0, 0.0]);
    let run = |fast: Vec<usize>, rtol: f64, partial_jacobians: bool| {
        let options = RadauOptions {
            max_newton_iterations: 15,
            jacobian_reuse: 0.02,
            partial_jacobians,
            ..opts(rtol, rtol)
        };
        let mut s = Radau9::new(Bouncer { fast }, 0.0, x0.clone(), options).unwrap();
        while s.t() < 0.2 {
            s.step(0.2).unwrap();
        }
        (s.state().clone(), s.stats())
    };
    let (reference, _) = run(Vec::new(), 1e-12, true);
    let (whole, whole_stats) = run(Vec::new(), 1e-8, true);
    let (partial, partial_stats) = run(vec![0, 3], 1e-8, true);
    let (off, off_stats) = run(vec![0, 3], 1e-8, false);
    let error = |x: &DVector<f64>| {
        (x - &reference)
            .abs()
            .component_div(&x0.abs().add_scalar(1e-3))
            .amax()
    };
    let (e_whole, e_partial) = (error(&whole), error(&partial));
    eprintln!("five stages: whole {whole_stats:?} ({e_whole:e})\npartial {partial_stats:?} ({e_partial:e})");
    // The Hertz law's kink inside a step costs the order-9 method its order: at
    // rtol 1e-8 it ends 3.8e-2 from the reference in this measure (the rebound speed
    // off by 3.8e-5 of its 1 m/s), where three stages end within 1e-4 (linkdyn's
    // runs end a step at every contact onset and separation). The Jacobian does not
    // change that: the partial refreshes end as close as the whole ones.
    assert!(e_whole < 0.1, "{e_whole:e}");
    assert!(
        e_partial < 3.0 * e_whole.max(1e-6),
        "{e_partial:e} vs {e_whole:e}"
    );
    assert!(partial_stats.partial_jacobians > partial_stats.jacobian_evaluations / 2);
    assert_eq!(off, whole);
    assert_eq!(off_stats.partial_jacobians, 0);
    assert_eq!(
        (
            off_stats.steps,
            off_stats.rhs_evaluations,
            off_stats.jacobian_evaluations
        ),
        (
            whole_stats.steps,
            whole_stats.rhs_evaluations,
            whole_stats.jacobian_evaluations
        )
    );
}

#[test]
fn a_wrong_second_order_declaration_is_an_error() {
    struct Wrong;
    impl OdeSystem for Wrong {
        fn dimension(&self) -> usize {
            2
        }
        fn second_order(&self) -> usize {
            1
        }
        fn rhs(&mut self, _: f64, x: &DVector<f64>, d: &mut DVector<f64>) -> Result<(), String> {
            d[0] = 2.0 * x[1];
            d[1] = -x[0];
            Ok(())
        }
    }
    let x0 = DVector::from_vec(vec![1.0, 1.0]);
    match Radau5::new(Wrong, 0.0, x0, opts(1e-6, 1e-6)) {
        Err(SolverError::InvalidOptions(m)) => assert!(m.contains("second_order"), "{m}"),
        other => panic!("expected InvalidOptions, got {:?}", other.map(|_| ())),
    }
}
