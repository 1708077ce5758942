//! Timings of the Radau IIA solver and of its dense LU (they were `#[ignore]`d tests in
//! `radau.rs`): a run of Radau5 on an undamped chain of oscillators (n = 20) and on Van der
//! Pol's oscillator (μ = 1000), and the factor / solve times of the complex Newton matrix
//! `(α + iβ)/h I − J` (n = 20) in the solver's split storage against interleaved
//! `Complex<f64>`, the equivalent real 2n × 2n system, the real γ system and nalgebra's
//! allocating LU. `cargo bench -p linkdyn-ode --bench radau` (`-- lu` for the LU alone).
//!
//! The LU routines are private to the crate: this benchmark compiles `src/linalg.rs`,
//! which uses nothing else of the crate, as a module of its own, and shares the test
//! systems of `tests/common`.

// Index loops mirror the matrices' layout; the method constants keep radau5.f's digits.
#![allow(clippy::needless_range_loop, clippy::excessive_precision)]

// The LU routines are benchmarked, not the rest of the layer; its unit tests are not
// compiled here (a check of this target with cfg(test) leaves their imports unused).
#[allow(dead_code, unused_imports)]
#[path = "../src/linalg.rs"]
mod linalg;

#[path = "../tests/common/mod.rs"]
mod common;

use common::{opts, run_to, van_der_pol, Chain};
use criterion::{criterion_group, criterion_main, Criterion};
use linalg::{lu_factor, lu_factor_split, lu_solve, lu_solve_split};
use linkdyn_ode::Radau5;
use nalgebra::{Complex, DMatrix, DVector};

/// RADAU5's γ, α, β (the eigenvalues of A⁻¹, as `radau5.rs`).
const GAMMA: f64 = 3.637_834_252_744_495_732_208_418_513_577_775_797_946;
const ALPHA: f64 = 2.681_082_873_627_752_133_895_790_743_211_112_101_027;
const BETA: f64 = 3.050_430_199_247_410_569_426_377_624_787_567_904_441;

fn solver(c: &mut Criterion) {
    let x0 = DVector::from_fn(
        20,
        |i, _| if i < 10 { 0.01 * (i as f64 + 1.0) } else { 0.0 },
    );
    let mut group = c.benchmark_group("radau5");
    group.sample_size(20);
    for (rtol, t_end) in [(1e-6, 1.0), (1e-8, 0.5)] {
        let run = || {
            let mut s = Radau5::new(Chain::new(), 0.0, x0.clone(), opts(rtol, rtol)).unwrap();
            run_to(&mut s, t_end).unwrap();
            s.stats()
        };
        // The counts, to read a run's time per step.
        eprintln!("chain n=20 rtol {rtol:e} on [0, {t_end}]: {:?}", run());
        group.bench_function(format!("chain n=20 rtol {rtol:e} on [0, {t_end}]"), |b| {
            b.iter(run)
        });
    }
    for rtol in [1e-4, 1e-7] {
        eprintln!("vdp rtol {rtol:e}: {:?}", van_der_pol(rtol, rtol).1);
        group.bench_function(format!("vdp mu=1000 rtol {rtol:e} on [0, 2]"), |b| {
            b.iter(|| van_der_pol(rtol, rtol))
        });
    }
    group.finish();
}

fn lu(c: &mut Criterion) {
    let n = 20;
    let mut seed = 987654321u64;
    let mut rnd = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
    };
    let jac = DMatrix::from_fn(n, n, |_, _| 100.0 * rnd());
    let h = 1e-3;
    let (al, be) = (ALPHA / h, BETA / h);
    let rhs_re = DVector::from_fn(n, |_, _| rnd());
    let rhs_im = DVector::from_fn(n, |_, _| rnd());
    let mut group = c.benchmark_group(format!("lu n={n}"));

    // Complex n x n, split storage (the solver's choice).
    let mut er = vec![0.0; n * n];
    let mut ei = vec![0.0; n * n];
    let mut piv = vec![0; n];
    let (mut br, mut bi) = (vec![0.0; n], vec![0.0; n]);
    group.bench_function("factor complex n x n, split re/im (kept)", |b| {
        b.iter(|| {
            for (k, &j) in jac.as_slice().iter().enumerate() {
                er[k] = -j;
            }
            ei.fill(0.0);
            for i in 0..n {
                er[i * n + i] += al;
                ei[i * n + i] = be;
            }
            assert!(lu_factor_split(n, &mut er, &mut ei, &mut piv));
        })
    });
    group.bench_function("solve complex n x n, split re/im (kept)", |b| {
        b.iter(|| {
            br.copy_from_slice(rhs_re.as_slice());
            bi.copy_from_slice(rhs_im.as_slice());
            lu_solve_split(n, &er, &ei, &piv, &mut br, &mut bi);
        })
    });

    // Complex n x n, interleaved Complex<f64>.
    let mut e2 = vec![Complex::new(0.0, 0.0); n * n];
    let mut pivc = vec![0; n];
    let mut bc = vec![Complex::new(0.0, 0.0); n];
    group.bench_function("factor complex n x n, Complex<f64>", |b| {
        b.iter(|| {
            for (k, &j) in jac.as_slice().iter().enumerate() {
                e2[k] = Complex::new(-j, 0.0);
            }
            for i in 0..n {
                e2[i * n + i] = Complex::new(al - jac[(i, i)], be);
            }
            assert!(lu_factor(n, &mut e2, &mut pivc));
        })
    });
    group.bench_function("solve complex n x n, Complex<f64>", |b| {
        b.iter(|| {
            for i in 0..n {
                bc[i] = Complex::new(rhs_re[i], rhs_im[i]);
            }
            lu_solve(n, &e2, &pivc, &mut bc);
        })
    });

    // Real n x n (the gamma/h I - J system), for scale.
    let mut e1 = vec![0.0; n * n];
    let mut piv1 = vec![0; n];
    let mut b1 = vec![0.0; n];
    group.bench_function("factor real n x n (gamma system)", |b| {
        b.iter(|| {
            for (k, &j) in jac.as_slice().iter().enumerate() {
                e1[k] = -j;
            }
            for i in 0..n {
                e1[i * n + i] += GAMMA / h;
            }
            assert!(lu_factor(n, &mut e1, &mut piv1));
        })
    });
    group.bench_function("solve real n x n (gamma system)", |b| {
        b.iter(|| {
            b1.copy_from_slice(rhs_re.as_slice());
            lu_solve(n, &e1, &piv1, &mut b1);
        })
    });

    // Real 2n x 2n: [[al I - J, -be I], [be I, al I - J]].
    let m = 2 * n;
    let mut e = vec![0.0; m * m];
    let mut piv2 = vec![0; m];
    let mut b2 = vec![0.0; m];
    group.bench_function("factor real 2n x 2n", |b| {
        b.iter(|| {
            e.fill(0.0);
            for c in 0..n {
                for r in 0..n {
                    let v = -jac[(r, c)];
                    e[c * m + r] = v;
                    e[(c + n) * m + r + n] = v;
                }
                e[c * m + c] += al;
                e[(c + n) * m + c + n] += al;
                e[(c + n) * m + c] = -be;
                e[c * m + c + n] = be;
            }
            assert!(lu_factor(m, &mut e, &mut piv2));
        })
    });
    group.bench_function("solve real 2n x 2n", |b| {
        b.iter(|| {
            b2[..n].copy_from_slice(rhs_re.as_slice());
            b2[n..].copy_from_slice(rhs_im.as_slice());
            lu_solve(m, &e, &piv2, &mut b2);
        })
    });
    // The four forms solve the same system.
    for i in 0..n {
        assert!((bc[i].re - b2[i]).abs() < 1e-12 && (bc[i].im - b2[i + n]).abs() < 1e-12);
        assert!((br[i] - b2[i]).abs() < 1e-12 && (bi[i] - b2[i + n]).abs() < 1e-12);
    }

    // nalgebra's complex LU (allocating), for reference.
    group.bench_function("factor + solve, nalgebra complex lu() (allocating)", |b| {
        b.iter(|| {
            let mut mc = jac.map(|j| Complex::new(-j, 0.0));
            for i in 0..n {
                mc[(i, i)] += Complex::new(al, be);
            }
            let rhs = DVector::from_fn(n, |i, _| Complex::new(rhs_re[i], rhs_im[i]));
            mc.lu().solve(&rhs).unwrap()[0].re
        })
    });
    group.finish();
}

criterion_group!(benches, solver, lu);
criterion_main!(benches);
