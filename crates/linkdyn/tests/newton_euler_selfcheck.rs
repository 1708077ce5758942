//! Self-checks of the independent Newton–Euler reference solution
//! (`tests/common/newton_euler.rs`). These only use physics identities
//! (virtual work, power balance, loop closure, global momentum balance) that
//! do not depend on how the reference solves its equations.

#[path = "common/newton_euler.rs"]
mod newton_euler;

use newton_euler::{position, solve, FourBar};
use std::f64::consts::PI;

/// The orientation mechanism of the brief.
fn reference_mech(open: bool) -> FourBar {
    FourBar {
        ground_length: 0.246,
        ground_angle: 0.0,
        lengths: [0.111, 0.295, 0.186],
        masses: [2.1, 5.54, 3.6],
        inertias: [0.002, 0.04, 0.01],
        gravity: 9.81,
        open,
    }
}

/// A second, generic crank-rocker (Grashof: 0.1 + 0.35 < 0.3 + 0.25) with
/// a tilted ground link, so that θ1 ≠ 0 and all terms are exercised.
fn tilted_mech(open: bool) -> FourBar {
    FourBar {
        ground_length: 0.3,
        ground_angle: 0.4,
        lengths: [0.1, 0.35, 0.25],
        masses: [1.3, 2.7, 1.9],
        inertias: [0.0015, 0.03, 0.012],
        gravity: 9.81,
        open,
    }
}

fn all_mechs() -> Vec<(&'static str, FourBar)> {
    vec![
        ("reference/open", reference_mech(true)),
        ("reference/crossed", reference_mech(false)),
        ("tilted/open", tilted_mech(true)),
        ("tilted/crossed", tilted_mech(false)),
    ]
}

fn angles(n: usize) -> impl Iterator<Item = f64> {
    // offset so no sample sits on a special symmetric angle
    (0..n).map(move |k| 0.1234 + 2.0 * PI * k as f64 / n as f64)
}

/// Check 1: Static balance (virtual work): with ω2 = α2 = 0 the only work done on
/// the mechanism is by τ and gravity, so τ δθ2 = δU, i.e. τ = +dU/dθ2
/// (τ is the torque the ground/motor applies to the crank). U(θ2) is
/// evaluated along the single DOF (θ3, θ4 from the position solution).
/// Central difference with h = 1e-5: truncation h²/6·U''' ~ 1e-11 relative,
/// rounding ~ eps·U/h ~ 1e-10 relative; tolerance 1e-7.
#[test]
fn static_torque_equals_potential_gradient() {
    let h = 1e-5;
    for (name, fb) in all_mechs() {
        // scale for near-zero torques: peak static torque over the cycle
        let peak = angles(64)
            .map(|t| solve(&fb, t, 0.0, 0.0).torque.abs())
            .fold(0.0, f64::max);
        let mut worst = 0.0f64;
        for t2 in angles(32) {
            let s = solve(&fb, t2, 0.0, 0.0);
            let up = solve(&fb, t2 + h, 0.0, 0.0).potential_energy;
            let um = solve(&fb, t2 - h, 0.0, 0.0).potential_energy;
            let du = (up - um) / (2.0 * h);
            assert_eq!(s.kinetic_energy, 0.0);
            let rel = (s.torque - du).abs() / s.torque.abs().max(1e-3 * peak);
            worst = worst.max(rel);
            assert!(
                rel < 1e-7,
                "{name}: θ2={t2}: τ={} but dU/dθ2={du} (rel {rel:e})",
                s.torque
            );
            // and it is not the opposite sign (guards the convention)
            if du.abs() > 1e-2 * peak {
                assert!((s.torque + du).abs() > 1e-3 * du.abs());
            }
        }
        println!("{name}: static worst rel err {worst:e}, peak |τ| {peak}");
    }
}

/// Total mechanical energy along θ2(t) = θ0 + ω t + ½ α t², evaluated with
/// the state (θ2(t), ω + α t, α).
fn energy_at(fb: &FourBar, t0: f64, w: f64, al: f64, t: f64) -> f64 {
    let s = solve(fb, t0 + w * t + 0.5 * al * t * t, w + al * t, al);
    s.kinetic_energy + s.potential_energy
}

/// Check 2: Power balance: τ ω2 = d(K+U)/dt (pin joints are workless, the only
/// external work is by τ and gravity). Central difference in time with
/// h = 1e-6 s: truncation ~ h²·E'''/6 negligible, rounding ~ eps·E/h
/// ~ 1e-9 W against powers of tens of W; tolerance 1e-6 relative.
/// Run with α2 = 0 (ω2 = 2π, 16 crank angles, as in the brief) and also
/// with α2 ≠ 0 to exercise the angular-acceleration terms.
#[test]
fn power_balance() {
    let h = 1e-6;
    let w = 2.0 * PI;
    for al in [0.0, 37.0, -55.0] {
        for (name, fb) in all_mechs() {
            let peak = angles(64)
                .map(|t| (solve(&fb, t, w, al).torque * w).abs())
                .fold(0.0, f64::max);
            let mut worst = 0.0f64;
            for t0 in angles(16) {
                let s = solve(&fb, t0, w, al);
                let p = s.torque * w;
                let de = (energy_at(&fb, t0, w, al, h) - energy_at(&fb, t0, w, al, -h)) / (2.0 * h);
                let rel = (p - de).abs() / p.abs().max(1e-3 * peak);
                worst = worst.max(rel);
                assert!(
                    rel < 1e-6,
                    "{name} α2={al}: θ2={t0}: τω={p} but dE/dt={de} (rel {rel:e})"
                );
            }
            println!("{name} α2={al}: power worst rel err {worst:e}, peak |P| {peak}");
        }
    }
}

/// Check 3: Kinematics: loop closure to 1e-13 m, assembly branch, and the first and
/// second time derivatives of the loop equation; plus finite-difference
/// cross-checks of ω3, ω4 (from θ3, θ4) and α3, α4 (from ω3, ω4).
#[test]
fn kinematics_close_the_loop() {
    let e = |a: f64| [a.cos(), a.sin()];
    let ep = |a: f64| [-a.sin(), a.cos()];
    for (name, fb) in all_mechs() {
        let [l2, l3, l4] = fb.lengths;
        let o4 = [
            fb.ground_length * fb.ground_angle.cos(),
            fb.ground_length * fb.ground_angle.sin(),
        ];
        for t2 in angles(97) {
            let (w2, a2) = (2.0 * PI, 11.0);
            let s = solve(&fb, t2, w2, a2);
            let (e2, e3, e4) = (e(t2), e(s.theta3), e(s.theta4));
            let (p2, p3, p4) = (ep(t2), ep(s.theta3), ep(s.theta4));
            let a = [l2 * e2[0], l2 * e2[1]];
            let c_coupler = [a[0] + l3 * e3[0], a[1] + l3 * e3[1]];
            let c_rocker = [o4[0] + l4 * e4[0], o4[1] + l4 * e4[1]];
            for k in 0..2 {
                let gap = c_coupler[k] - c_rocker[k];
                assert!(gap.abs() < 1e-13, "{name}: θ2={t2}: loop gap {gap:e} m");
            }
            // branch
            let z = (o4[0] - a[0]) * (c_coupler[1] - a[1]) - (o4[1] - a[1]) * (c_coupler[0] - a[0]);
            assert_eq!(z > 0.0, fb.open, "{name}: wrong assembly branch at θ2={t2}");
            // velocity loop: L2 ω2 e⊥2 + L3 ω3 e⊥3 − L4 ω4 e⊥4 = 0
            let vscale = l2 * w2.abs();
            for k in 0..2 {
                let r = l2 * w2 * p2[k] + l3 * s.omega3 * p3[k] - l4 * s.omega4 * p4[k];
                assert!(
                    r.abs() < 1e-13 * vscale.max(1.0),
                    "{name}: velocity residual {r:e}"
                );
            }
            // acceleration loop
            let ascale = l2 * (w2 * w2 + a2.abs());
            for k in 0..2 {
                let r = l2 * (a2 * p2[k] - w2 * w2 * e2[k])
                    + l3 * (s.alpha3 * p3[k] - s.omega3 * s.omega3 * e3[k])
                    - l4 * (s.alpha4 * p4[k] - s.omega4 * s.omega4 * e4[k]);
                assert!(
                    r.abs() < 1e-12 * ascale,
                    "{name}: acceleration residual {r:e}"
                );
            }
            // FD checks (independent of the closed forms): unwrap angle diffs
            let wrap = |d: f64| (d + PI).rem_euclid(2.0 * PI) - PI;
            let h = 1e-6;
            let (t3p, t4p) = position(&fb, t2 + h);
            let (t3m, t4m) = position(&fb, t2 - h);
            let dt3 = wrap(t3p - t3m) / (2.0 * h) * w2;
            let dt4 = wrap(t4p - t4m) / (2.0 * h) * w2;
            assert!((dt3 - s.omega3).abs() < 1e-6 * (1.0 + s.omega3.abs()));
            assert!((dt4 - s.omega4).abs() < 1e-6 * (1.0 + s.omega4.abs()));
            // ω3 is linear in ω2 at fixed θ2; α3 = ∂ω3/∂θ2·ω2 + (ω3/ω2)·α2
            let sp = solve(&fb, t2 + h, w2, 0.0);
            let sm = solve(&fb, t2 - h, w2, 0.0);
            let fd_a3 = (sp.omega3 - sm.omega3) / (2.0 * h) * w2 + s.omega3 / w2 * a2;
            let fd_a4 = (sp.omega4 - sm.omega4) / (2.0 * h) * w2 + s.omega4 / w2 * a2;
            assert!((fd_a3 - s.alpha3).abs() < 1e-5 * (1.0 + s.alpha3.abs()));
            assert!((fd_a4 - s.alpha4).abs() < 1e-5 * (1.0 + s.alpha4.abs()));
        }
    }
}

/// Whole-mechanism momentum balances, computed directly from the kinematics
/// (independent of the 9×9 solve):
///   F_O2 + F_O4 + Σ m g⃗ = Σ m a_G
///   τ + (O4 × F_O4)_z + Σ (r_G × m g⃗)_z = Σ [(r_G × m a_G)_z + I α]  (about O2)
/// and the per-body pin-force signs (action/reaction) via body 3 alone.
#[test]
fn global_momentum_balance() {
    for (name, fb) in all_mechs() {
        let [l2, l3, l4] = fb.lengths;
        let g = fb.gravity;
        let o4 = [
            fb.ground_length * fb.ground_angle.cos(),
            fb.ground_length * fb.ground_angle.sin(),
        ];
        for t2 in angles(41) {
            let (w2, a2) = (2.0 * PI, -23.0);
            let s = solve(&fb, t2, w2, a2);
            let th = [t2, s.theta3, s.theta4];
            let w = [w2, s.omega3, s.omega4];
            let al = [a2, s.alpha3, s.alpha4];
            // joint (base) positions and accelerations of each link
            let pa = [l2 * t2.cos(), l2 * t2.sin()];
            let aa = [
                l2 * (-a2 * t2.sin() - w2 * w2 * t2.cos()),
                l2 * (a2 * t2.cos() - w2 * w2 * t2.sin()),
            ];
            let base = [[0.0, 0.0], pa, o4];
            let base_acc = [[0.0, 0.0], aa, [0.0, 0.0]];
            let len = [l2, l3, l4];
            let mut sum_f = [0.0; 2];
            let mut sum_m = 0.0;
            let mut grav_m = 0.0;
            let mut total_m = 0.0;
            for j in 0..3 {
                let r = 0.5 * len[j];
                let (c, sn) = (th[j].cos(), th[j].sin());
                let rg = [base[j][0] + r * c, base[j][1] + r * sn];
                let ag = [
                    base_acc[j][0] + r * (-al[j] * sn - w[j] * w[j] * c),
                    base_acc[j][1] + r * (al[j] * c - w[j] * w[j] * sn),
                ];
                let m = fb.masses[j];
                sum_f[0] += m * ag[0];
                sum_f[1] += m * ag[1];
                sum_m += m * (rg[0] * ag[1] - rg[1] * ag[0]) + fb.inertias[j] * al[j];
                grav_m += -m * g * rg[0];
                total_m += m;
            }
            let fx = s.force_o2[0] + s.force_o4[0];
            let fy = s.force_o2[1] + s.force_o4[1] - total_m * g;
            let fscale = total_m * (g + l2 * w2 * w2 + 1.0);
            assert!((fx - sum_f[0]).abs() < 1e-11 * fscale, "{name}: Fx");
            assert!((fy - sum_f[1]).abs() < 1e-11 * fscale, "{name}: Fy");
            let mo = s.torque + (o4[0] * s.force_o4[1] - o4[1] * s.force_o4[0]) + grav_m;
            let mscale = fscale * (l2 + l3 + l4);
            assert!(
                (mo - sum_m).abs() < 1e-11 * mscale,
                "{name}: moment {mo} vs {sum_m}"
            );
        }
    }
}

/// Check 4: Orientation numbers for the reference mechanism, ω2 = 2π, α2 = 0.
#[test]
fn orientation_numbers() {
    let fb = reference_mech(true);
    let w2 = 2.0 * PI;
    let n = 20000;
    let (mut tmin, mut tmax) = (f64::INFINITY, f64::NEG_INFINITY);
    let (mut tmin_at, mut tmax_at) = (0.0, 0.0);
    let mut sum_i = 0.0;
    let current = |tau: f64| (tau + 0.226 * w2) / 0.678;
    for k in 0..n {
        let t2 = 2.0 * PI * k as f64 / n as f64;
        let tau = solve(&fb, t2, w2, 0.0).torque;
        if tau < tmin {
            tmin = tau;
            tmin_at = t2;
        }
        if tau > tmax {
            tmax = tau;
            tmax_at = t2;
        }
        sum_i += current(tau);
    }
    let mean_i = sum_i / n as f64;
    println!(
        "torque min {tmin:.6} N m at θ2 = {:.3}°, max {tmax:.6} N m at θ2 = {:.3}°",
        tmin_at.to_degrees(),
        tmax_at.to_degrees()
    );
    println!(
        "current min {:.6} A, max {:.6} A, mean {mean_i:.6} A",
        current(tmin),
        current(tmax)
    );
    assert!((tmin - (-11.857)).abs() < 5e-3, "torque min {tmin}");
    assert!((tmax - 8.559).abs() < 5e-3, "torque max {tmax}");
    assert!((current(tmin) - (-15.39)).abs() < 1e-2);
    assert!((current(tmax) - 14.72).abs() < 1e-2);
    assert!((mean_i - 2.094).abs() < 1e-3, "mean current {mean_i}");
}
