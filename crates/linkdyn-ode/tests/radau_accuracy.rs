//! Accuracy of Radau5 (three stages) on classic problems through the public API: linear
//! equations stiff and not, an oscillator, Van der Pol, Robertson's kinetics, the order
//! of convergence, the numerical damping, unit invariance and an oscillator chain's
//! energy.
// Tests index several parallel arrays (solution, reference, tableau) by component.
#![allow(clippy::needless_range_loop)]

mod common;

use common::*;
use linkdyn_ode::{OdeSystem, Radau5, RadauOptions, SolverStats};
use nalgebra::DVector;

/// y' = lambda y, y(0) = 1 over [0, 1]; returns (max abs error over accepted steps, stats).
fn linear_scalar(lambda: f64, rtol: f64) -> (f64, SolverStats) {
    let system = sys(1, move |_, x, d| {
        d[0] = lambda * x[0];
        Ok(())
    });
    let mut s = Radau5::new(system, 0.0, DVector::from_element(1, 1.0), opts(rtol, rtol)).unwrap();
    let mut max_err: f64 = 0.0;
    while s.t() < 1.0 {
        let t = s.step(1.0).unwrap();
        max_err = max_err.max((s.state()[0] - (lambda * t).exp()).abs());
    }
    assert_eq!(s.t(), 1.0);
    (max_err, s.stats())
}

#[test]
fn linear_scalar_nonstiff_and_stiff() {
    // The solution is O(1) and atol = rtol, so the weight is ~rtol: a global error
    // below 10 rtol is what a tolerance-proportional method must deliver.
    for rtol in [1e-6, 1e-9] {
        let (err, st) = linear_scalar(-1.0, rtol);
        eprintln!("lambda = -1, rtol {rtol:e}: err {err:.3e}, {st:?}");
        assert!(err < 10.0 * rtol, "rtol {rtol}: err {err}");
        let (err, st) = linear_scalar(-1e6, rtol);
        eprintln!("lambda = -1e6, rtol {rtol:e}: err {err:.3e}, {st:?}");
        assert!(err < 10.0 * rtol, "stiff, rtol {rtol}: err {err}");
        // L-stability: once the transient (t ~ 1e-5) has decayed the steps grow up to
        // the end of the interval; an explicit method would need ~1e6 steps.
        assert!(st.accepted < 100, "stiff: {st:?}");
        assert_eq!(st.steps, st.accepted + st.rejected);
    }
}

/// Harmonic oscillator x'' = -w^2 x, w = 2 pi 50, over 1 s (50 periods); returns the
/// max error of (x, v/w) at t = 1.
fn oscillator_error(rtol: f64) -> (f64, SolverStats) {
    let w = 2.0 * std::f64::consts::PI * 50.0;
    let system = sys(2, move |_, x, d| {
        d[0] = x[1];
        d[1] = -w * w * x[0];
        Ok(())
    });
    let o = RadauOptions {
        scale: Some(DVector::from_vec(vec![1.0, w])),
        ..opts(rtol, rtol)
    };
    let mut s = Radau5::new(system, 0.0, DVector::from_vec(vec![1.0, 0.0]), o).unwrap();
    run_to(&mut s, 1.0).unwrap();
    let x = s.state();
    let e = (x[0] - w.cos()).abs().max((x[1] / w + w.sin()).abs());
    (e, s.stats())
}

#[test]
fn harmonic_oscillator_error_tracks_rtol() {
    let (e6, s6) = oscillator_error(1e-6);
    let (e8, s8) = oscillator_error(1e-8);
    eprintln!("oscillator rtol 1e-6: err {e6:.3e} {s6:?}");
    eprintln!("oscillator rtol 1e-8: err {e8:.3e} {s8:?}");
    // Amplitude and phase error after 50 periods (~1400 steps) stay within a small
    // multiple of the tolerance (measured 2.6e-5 at rtol 1e-6).
    assert!(e6 < 1e-4, "{e6}");
    // Tolerance proportionality: 100x tighter rtol, >= 20x smaller error (expected
    // ~100^(5/6) = 46 from h ~ rtol'^(1/4), error ~ h^5, rtol' ~ rtol^(2/3)).
    assert!(e8 * 20.0 < e6, "e6 {e6}, e8 {e8}");
}

#[test]
fn van_der_pol_stiff() {
    let (yref, sref) = van_der_pol(1e-12, 1e-12);
    eprintln!("vdp rtol 1e-12: y = {:?} {sref:?}", yref.as_slice());
    // Published reference (Hairer & Wanner's test set, vdpol at x = 2).
    assert!(
        (yref[0] - 1.706_167_732_170_483).abs() < 1e-8 * 1.71,
        "{}",
        yref[0]
    );
    assert!(
        (yref[1] + 0.892_809_701_024_797_5).abs() < 1e-8,
        "{}",
        yref[1]
    );
    let (y, st) = van_der_pol(1e-7, 1e-7);
    eprintln!("vdp rtol 1e-7: y = {:?} {st:?}", y.as_slice());
    for i in 0..2 {
        let rel = (y[i] - yref[i]).abs() / yref[i].abs();
        assert!(rel < 1e-4, "component {i}: rel err {rel}");
    }
    assert_eq!(st.steps, st.accepted + st.rejected);
    // The same with the initial-step heuristic instead of h0 = 1e-6.
    let eps = 1e-6;
    let system = sys(2, move |_, y: &DVector<f64>, d: &mut DVector<f64>| {
        d[0] = y[1];
        d[1] = ((1.0 - y[0] * y[0]) * y[1] - y[0]) / eps;
        Ok(())
    });
    let mut s = Radau5::new(
        system,
        0.0,
        DVector::from_vec(vec![2.0, 0.0]),
        opts(1e-7, 1e-7),
    )
    .unwrap();
    run_to(&mut s, 2.0).unwrap();
    eprintln!("vdp rtol 1e-7, heuristic h0: {:?}", s.stats());
    for i in 0..2 {
        let rel = (s.state()[i] - yref[i]).abs() / yref[i].abs();
        assert!(rel < 1e-4, "heuristic h0, component {i}: rel err {rel}");
    }
    // RADAU5's own driver setting (rtol = atol = 1e-4, h0 = 1e-6), for comparison.
    let (y, st) = van_der_pol(1e-4, 1e-4);
    eprintln!("vdp rtol 1e-4: y = {:?} {st:?}", y.as_slice());
    assert!(st.accepted < 1000, "{st:?}");
}

/// Robertson's chemical kinetics.
struct Robertson;
impl OdeSystem for Robertson {
    fn dimension(&self) -> usize {
        3
    }
    fn rhs(&mut self, _: f64, y: &DVector<f64>, d: &mut DVector<f64>) -> Result<(), String> {
        d[0] = -0.04 * y[0] + 1e4 * y[1] * y[2];
        d[2] = 3e7 * y[1] * y[1];
        d[1] = -d[0] - d[2];
        Ok(())
    }
}

#[test]
fn robertson_kinetics() {
    // y2 peaks at 3.6e-5 and is 9.2e-6 at t = 40: its natural scale is 1e-6, so that
    // atol_2 = 1e-14 resolves it to ~1e-6 relative at rtol = atol = 1e-8.
    let o = RadauOptions {
        scale: Some(DVector::from_vec(vec![1.0, 1e-6, 1.0])),
        ..opts(1e-8, 1e-8)
    };
    let mut s = Radau5::new(Robertson, 0.0, DVector::from_vec(vec![1.0, 0.0, 0.0]), o).unwrap();
    let mut max_mass_err: f64 = 0.0;
    while s.t() < 40.0 {
        s.step(40.0).unwrap();
        max_mass_err = max_mass_err.max((s.state().sum() - 1.0).abs());
    }
    assert_eq!(s.t(), 40.0);
    let y = s.state().clone();
    eprintln!("robertson t = 40: {:?} {:?}", y.as_slice(), s.stats());
    let reference = [0.715_827_068_7, 9.185_534_764e-6, 0.284_163_745_7];
    for i in 0..3 {
        let rel = (y[i] - reference[i]).abs() / reference[i];
        assert!(
            rel < 1e-5,
            "component {i}: {} vs {}, rel {rel}",
            y[i],
            reference[i]
        );
    }
    while s.t() < 1e5 {
        s.step(1e5).unwrap();
        max_mass_err = max_mass_err.max((s.state().sum() - 1.0).abs());
        assert!(s.state()[1] > -1e-12, "y2 went negative: {}", s.state()[1]);
    }
    eprintln!(
        "robertson t = 1e5: {:?} {:?} mass err {max_mass_err:e}",
        s.state().as_slice(),
        s.stats()
    );
    // The sum is a linear invariant; Radau IIA with a (finite-difference) Jacobian whose
    // column sums vanish preserves it up to rounding accumulated over the steps.
    // Measured ~1e-15; 1e-12 leaves room for other platforms' rounding.
    assert!(max_mass_err < 1e-12, "{max_mass_err}");
    // Reference at t = 1e5 (Radau5 at rtol 1e-10 in other implementations agrees to
    // ~1e-13): y1 = 1.786592114210887e-2, y2 = 7.274751468440222e-8, y3 = 0.9821340061103758.
    let reference = [
        1.786_592_114_210_887e-2,
        7.274_751_468_440_222e-8,
        0.982_134_006_110_375_8,
    ];
    for i in 0..3 {
        let rel = (s.state()[i] - reference[i]).abs() / reference[i];
        eprintln!("robertson t = 1e5 component {i}: rel err {rel:.2e}");
        assert!(
            rel < 1e-4,
            "component {i}: {} vs {}",
            s.state()[i],
            reference[i]
        );
    }
}

/// The numerical damping of an undamped oscillation over N steps of size h is
/// `|R(i h ω)|^N` (what `structural::ModeMonitor` accumulates): y = h ω = 2, N = 40.
#[test]
fn numerical_damping_of_an_oscillation_is_the_stability_function() {
    let omega = 50.0;
    let h = 2.0 / omega;
    let o = RadauOptions {
        rtol: 0.5,
        atol: 1e3,
        initial_step: Some(h),
        max_step: h,
        ..RadauOptions::default()
    };
    let f = move |_t: f64, x: &DVector<f64>, d: &mut DVector<f64>| {
        d[0] = x[1];
        d[1] = -omega * omega * x[0];
        Ok(())
    };
    let mut s = Radau5::new(sys(2, f), 0.0, DVector::from_vec(vec![1.0, 0.0]), o).unwrap();
    let end = 40.0 * h;
    let mut predicted = 1.0;
    while s.t() < end {
        let t = s.step(end).unwrap();
        predicted *= linkdyn_ode::oscillation_amplification((t - s.t_previous()) * omega);
    }
    assert_eq!(s.stats().rejected, 0, "{:?}", s.stats());
    let x = s.state();
    let amplitude = (x[0] * x[0] + (x[1] / omega).powi(2)).sqrt();
    assert!(predicted < 0.9, "not a damping test: {predicted}");
    assert!(
        (amplitude - predicted).abs() < 1e-10,
        "{amplitude} vs {predicted}"
    );
}

#[test]
fn fixed_step_convergence_order_five() {
    // h = 2^-k lands exactly on the grid; loose tolerances (error estimates ~h^4 << tol')
    // and max_step = h keep the step fixed. Radau IIA is superconvergent of order 2s-1 = 5
    // at the grid points.
    let exact = |t: f64| 0.5 * (t.sin() - t.cos() + (-t).exp());
    let mut errs = vec![];
    for k in 1..=4 {
        let h = 0.5f64.powi(k);
        let o = RadauOptions {
            initial_step: Some(h),
            max_step: h,
            ..opts(0.1, 0.1)
        };
        let mut s = Radau5::new(Forced::default(), 0.0, DVector::zeros(1), o).unwrap();
        run_to(&mut s, 2.0).unwrap();
        let st = s.stats();
        assert_eq!(st.rejected, 0);
        assert_eq!(st.accepted, (2.0 / h) as usize);
        errs.push((s.state()[0] - exact(2.0)).abs());
    }
    eprintln!("fixed-step errors {errs:?}");
    for w in errs.windows(2) {
        let ratio = w[0] / w[1];
        // 2^5 = 32 (measured 31.3 .. 31.9); the asymptotic regime is reached from
        // h = 1/2 on.
        assert!(
            (28.0..36.0).contains(&ratio),
            "ratio {ratio}, errors {errs:?}"
        );
    }
}

#[test]
fn natural_scales_make_the_solver_unit_invariant() {
    // Van der Pol (mu = 10) in O(1) units, and the same with the second component
    // expressed in a unit 1e10 times larger (values ~1e-10) and scale = 1e-10.
    let mu = 10.0;
    let f = move |y0: f64, y1: f64| (y1, mu * ((1.0 - y0 * y0) * y1 - y0));
    let a = sys(2, move |_, y, d| {
        let (p, q) = f(y[0], y[1]);
        d[0] = p;
        d[1] = q;
        Ok(())
    });
    let k = 1e-10;
    let b = sys(2, move |_, y, d| {
        let (p, q) = f(y[0], y[1] / k);
        d[0] = p;
        d[1] = q * k;
        Ok(())
    });
    let mut sa = Radau5::new(a, 0.0, DVector::from_vec(vec![2.0, 0.0]), opts(1e-7, 1e-7)).unwrap();
    let ob = RadauOptions {
        scale: Some(DVector::from_vec(vec![1.0, k])),
        ..opts(1e-7, 1e-7)
    };
    let mut sb = Radau5::new(b, 0.0, DVector::from_vec(vec![2.0, 0.0]), ob).unwrap();
    run_to(&mut sa, 20.0).unwrap();
    run_to(&mut sb, 20.0).unwrap();
    let (ya, yb) = (sa.state(), sb.state());
    eprintln!("unit invariance: {:?} {:?}", sa.stats(), sb.stats());
    // Identical algorithm up to rounding: same step counts (+-2 for rounding-driven
    // decisions) and the same solution far below the tolerance.
    assert!(sa.stats().accepted.abs_diff(sb.stats().accepted) <= 2);
    assert!((ya[0] - yb[0]).abs() < 1e-6);
    assert!((ya[1] - yb[1] / k).abs() < 1e-6 * ya[1].abs().max(1.0));
}

#[test]
fn chain_of_oscillators_energy() {
    // 20-dim undamped linear system: the energy is conserved by the exact flow and
    // Radau IIA dissipates only the unresolved modes (L-stability); with all modes
    // resolved by the tolerance the energy drift stays small.
    let x0 = DVector::from_fn(
        20,
        |i, _| if i < 10 { 0.01 * (i as f64 + 1.0) } else { 0.0 },
    );
    let energy = |c: &Chain, x: &DVector<f64>| {
        let mut e = 0.0;
        for i in 0..10 {
            e += 0.5 * x[10 + i] * x[10 + i];
        }
        for j in 0..11 {
            let l = if j == 0 { 0.0 } else { x[j - 1] };
            let r = if j == 10 { 0.0 } else { x[j] };
            e += 0.5 * c.k[j] * (r - l) * (r - l);
        }
        e
    };
    let mut s = Radau5::new(Chain::new(), 0.0, x0.clone(), opts(1e-8, 1e-8)).unwrap();
    let e0 = energy(s.system(), &x0);
    run_to(&mut s, 1.0).unwrap();
    let e1 = energy(s.system(), s.state());
    eprintln!("chain: energy {e0} -> {e1}, {:?}", s.stats());
    assert!(((e1 - e0) / e0).abs() < 1e-4);
}
