//! Exponential integration of oscillator systems: the fourth-order exponential time
//! differencing Runge–Kutta method ETDRK4 of S. M. Cox and P. C. Matthews (*J. Comput.
//! Phys.* 176, 2002), for second-order systems whose stiff part is a set of independent
//! linear oscillators.
//!
//! # The problem
//!
//! `X = (q, q̇)` with `m` coordinates, `q̈_i = a_i(t, q, q̇)`, where the system states
//! ([`OscillatorSystem::oscillators`]) that each coordinate's exact linear part at time `t`
//! is an oscillator, `q̈_i = −w_i q_i − c_i q̇_i + g_i`, and the remainder
//! `g_i = a_i + w_i q_i + c_i q̇_i` is smooth and non-stiff. The flexible links at a
//! prescribed crank with an ideal joint are such a system: every free coordinate is a
//! modal coordinate, the modal mass is constant and diagonal, and
//! `w_i = ω_i² − θ̇_j(t)²`, `c_i = 2 ζ ω_i` (see `simulation`).
//!
//! # The method
//!
//! Over a step `t → t + h` the linear part `L` (the 2 × 2 blocks `[[0, 1], [−w_i, −c_i]]`,
//! frozen at the step's midpoint) is integrated exactly and the rest,
//! `N(t, X) = f(t, X) − L X`, by the ETDRK4 stages:
//!
//! ```text
//!     A = e^{Lh/2} X + (h/2) φ1(Lh/2) N(t, X)
//!     B = e^{Lh/2} X + (h/2) φ1(Lh/2) N(t + h/2, A)
//!     C = e^{Lh/2} A + (h/2) φ1(Lh/2) (2 N(t + h/2, B) − N(t, X))
//!     X' = e^{Lh} X + h [f1 N(t, X) + 2 f2 (N(t + h/2, A) + N(t + h/2, B)) + f3 N(t + h, C)]
//! ```
//!
//! with `f1 = φ1 − 3φ2 + 4φ3`, `f2 = φ2 − 2φ3`, `f3 = 4φ3 − φ2` at `Lh`, and
//! `φ0(z) = e^z`, `φ_{k+1}(z) = (φ_k(z) − 1/k!)/z`. Each function of a 2 × 2 block comes
//! from its eigenvalues `λ±` (Sylvester's formula, `f(A) = [f(λ1)(A − λ2) − f(λ2)(A − λ1)]
//! /(λ1 − λ2)`); the scalar `φ_k` use their Taylor series for `|z| < 1` and the recurrence
//! beyond.
//!
//! A free vibration of the linear part is propagated exactly: no numerical damping and no
//! phase error whatever `h ω` (where a Radau IIA step keeps `|R(i h ω)| < 1` of it). The
//! step is set by the remainder, here the crank-driven loads, and the method is of order
//! four in it. Four evaluations of `f` per step; fixed steps (the caller chooses `h`).

use nalgebra::{Complex, DVector};

use super::{OdeSystem, SolverError, SolverStats};

/// A second-order system (see the module docs) that states the linear oscillator part of
/// its equations.
pub trait OscillatorSystem: OdeSystem {
    /// The squared frequency `w_i` (rad²/s²) and the damping rate `c_i` (1/s) of the exact
    /// linear part of coordinate `i` at time `t`, each of length
    /// [`OdeSystem::second_order`], which must be half the dimension. `w_i > c_i²/4`
    /// (underdamped).
    fn oscillators(&mut self, t: f64, w: &mut [f64], c: &mut [f64]) -> Result<(), String>;
}

/// A real 2 × 2 matrix, row-major.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Block([[f64; 2]; 2]);

impl Block {
    fn apply(&self, x: f64, v: f64) -> (f64, f64) {
        let m = &self.0;
        (m[0][0] * x + m[0][1] * v, m[1][0] * x + m[1][1] * v)
    }
}

/// `φ0..φ3` at a complex argument.
fn phi(z: Complex<f64>) -> [Complex<f64>; 4] {
    if z.norm() < 1.0 {
        // φ3(z) = Σ_m z^m / (m + 3)! (18 terms reach round-off for |z| < 1), then the
        // recurrence backwards, φ_k = z φ_{k+1} + 1/k!, which is stable there.
        let mut term = Complex::new(1.0 / 6.0, 0.0);
        let mut p3 = term;
        for m in 1..18 {
            term = term * z / (m + 3) as f64;
            p3 += term;
        }
        let p2 = z * p3 + 0.5;
        let p1 = z * p2 + 1.0;
        let p0 = z * p1 + 1.0;
        [p0, p1, p2, p3]
    } else {
        let p0 = z.exp();
        let p1 = (p0 - 1.0) / z;
        let p2 = (p1 - 1.0) / z;
        let p3 = (p2 - 0.5) / z;
        [p0, p1, p2, p3]
    }
}

/// The functions `φ0..φ3` of the block `h [[0, 1], [−w, −c]]`.
fn block_phi(h: f64, w: f64, c: f64) -> [Block; 4] {
    // Eigenvalues of the block, times h: (−c ± i sqrt(4w − c²)) h / 2.
    let disc = 4.0 * w - c * c;
    let (re, im) = (-0.5 * c * h, 0.5 * disc.max(0.0).sqrt() * h);
    let z1 = Complex::new(re, im);
    let z2 = Complex::new(re, -im);
    let a = [[0.0, h], [-w * h, -c * h]];
    let f1 = phi(z1);
    // z2 = conj(z1) and φ has real coefficients: φ(z2) = conj(φ(z1)), bit for bit (the
    // series, exp and the divisions treat conjugates symmetrically).
    let f2 = f1.map(|v| v.conj());
    let mut out = [Block::default(); 4];
    for k in 0..4 {
        // f(A) = [f(z1)(A − z2 I) − f(z2)(A − z1 I)]/(z1 − z2); the result is real.
        let d = z1 - z2;
        for r in 0..2 {
            for s in 0..2 {
                let id = if r == s { 1.0 } else { 0.0 };
                let v = (f1[k] * (a[r][s] - z2 * id) - f2[k] * (a[r][s] - z1 * id)) / d;
                out[k].0[r][s] = v.re;
            }
        }
    }
    out
}

/// The ETDRK4 coefficient blocks of one coordinate for a step `h`.
#[derive(Clone, Copy, Debug, Default)]
struct Coefficients {
    /// e^{Lh}, e^{Lh/2}.
    full: Block,
    half: Block,
    /// (h/2) φ1(Lh/2).
    half_phi1: Block,
    /// h f1, h f2, h f3 at Lh.
    f: [Block; 3],
}

impl Coefficients {
    fn new(h: f64, w: f64, c: f64) -> Self {
        let [e, p1, p2, p3] = block_phi(h, w, c);
        let [eh, ph1, _, _] = block_phi(0.5 * h, w, c);
        let comb = |a: f64, b: f64, c3: f64| {
            let mut m = Block::default();
            for r in 0..2 {
                for s in 0..2 {
                    m.0[r][s] = h * (a * p1.0[r][s] + b * p2.0[r][s] + c3 * p3.0[r][s]);
                }
            }
            m
        };
        let mut half_phi1 = ph1;
        for row in half_phi1.0.iter_mut() {
            for v in row.iter_mut() {
                *v *= 0.5 * h;
            }
        }
        Coefficients {
            full: e,
            half: eh,
            half_phi1,
            f: [
                comb(1.0, -3.0, 4.0),
                comb(0.0, 1.0, -2.0),
                comb(0.0, -1.0, 4.0),
            ],
        }
    }
}

/// The ETDRK4 integrator (see the module docs).
pub struct Etdrk4<S: OscillatorSystem> {
    system: S,
    m: usize,
    t: f64,
    x: DVector<f64>,
    stats: SolverStats,
    w: Vec<f64>,
    c: Vec<f64>,
    coefficients: Vec<Coefficients>,
    /// N at the four stages.
    n: [DVector<f64>; 4],
    stage: [DVector<f64>; 3],
    f: DVector<f64>,
}

impl<S: OscillatorSystem> Etdrk4<S> {
    /// The integrator at `(t0, x0)`. The system must be second order over its whole state.
    pub fn new(system: S, t0: f64, x0: DVector<f64>) -> Result<Self, SolverError> {
        let n = system.dimension();
        let m = system.second_order();
        if n == 0 || 2 * m != n || x0.len() != n {
            return Err(SolverError::InvalidOptions(format!(
                "ETDRK4 needs a second-order state: dimension {n}, second_order() = {m}, x0 of length {}",
                x0.len()
            )));
        }
        if !x0.iter().all(|v| v.is_finite()) {
            return Err(SolverError::NonFiniteState { t: t0 });
        }
        let zeros = DVector::zeros(n);
        Ok(Etdrk4 {
            system,
            m,
            t: t0,
            x: x0,
            stats: SolverStats::default(),
            w: vec![0.0; m],
            c: vec![0.0; m],
            coefficients: vec![Coefficients::default(); m],
            n: [zeros.clone(), zeros.clone(), zeros.clone(), zeros.clone()],
            stage: [zeros.clone(), zeros.clone(), zeros.clone()],
            f: zeros,
        })
    }

    /// Current time.
    pub fn t(&self) -> f64 {
        self.t
    }

    /// Current state.
    pub fn state(&self) -> &DVector<f64> {
        &self.x
    }

    /// Work counters (every step is accepted).
    pub fn stats(&self) -> SolverStats {
        self.stats
    }

    /// The system.
    pub fn system_mut(&mut self) -> &mut S {
        &mut self.system
    }

    /// `N = f − L X` at `(t, stage k or the state)` into `self.n[slot]`.
    fn remainder(&mut self, t: f64, source: Option<usize>, slot: usize) -> Result<(), SolverError> {
        let x = match source {
            Some(k) => &self.stage[k],
            None => &self.x,
        };
        self.stats.rhs_evaluations += 1;
        self.system
            .rhs(t, x, &mut self.f)
            .map_err(|message| SolverError::RhsFailure { t, message })?;
        let m = self.m;
        let out = &mut self.n[slot];
        for i in 0..m {
            out[i] = 0.0;
            out[m + i] = self.f[m + i] + self.w[i] * x[i] + self.c[i] * x[m + i];
        }
        if !out.iter().all(|v| v.is_finite()) {
            return Err(SolverError::NonFiniteState { t });
        }
        Ok(())
    }

    /// One step of size `h` (> 0).
    pub fn step(&mut self, h: f64) -> Result<f64, SolverError> {
        let (t, m) = (self.t, self.m);
        self.system
            .oscillators(t + 0.5 * h, &mut self.w, &mut self.c)
            .map_err(|message| SolverError::RhsFailure {
                t: t + 0.5 * h,
                message,
            })?;
        for i in 0..m {
            self.coefficients[i] = Coefficients::new(h, self.w[i], self.c[i]);
        }
        self.remainder(t, None, 0)?;
        self.half_stage(0, 0); // A
        self.remainder(t + 0.5 * h, Some(0), 1)?;
        self.half_stage(1, 1); // B
        self.remainder(t + 0.5 * h, Some(1), 2)?;
        self.stage_c(); // C
        self.remainder(t + h, Some(2), 3)?;
        for i in 0..m {
            let co = &self.coefficients[i];
            let (mut q, mut v) = co.full.apply(self.x[i], self.x[m + i]);
            let terms = [
                (0, 1.0, &self.n[0]),
                (1, 2.0, &self.n[1]),
                (1, 2.0, &self.n[2]),
                (2, 1.0, &self.n[3]),
            ];
            for (k, weight, n) in terms {
                let (dq, dv) = co.f[k].apply(n[i], n[m + i]);
                q += weight * dq;
                v += weight * dv;
            }
            self.x[i] = q;
            self.x[m + i] = v;
        }
        self.t = t + h;
        self.stats.steps += 1;
        self.stats.accepted += 1;
        if !self.x.iter().all(|v| v.is_finite()) {
            return Err(SolverError::NonFiniteState { t: self.t });
        }
        Ok(self.t)
    }

    /// `stage[k] = e^{Lh/2} X + (h/2) φ1(Lh/2) N[slot]`.
    fn half_stage(&mut self, k: usize, slot: usize) {
        let m = self.m;
        for i in 0..m {
            let co = &self.coefficients[i];
            let (q, v) = co.half.apply(self.x[i], self.x[m + i]);
            let (dq, dv) = co.half_phi1.apply(self.n[slot][i], self.n[slot][m + i]);
            self.stage[k][i] = q + dq;
            self.stage[k][m + i] = v + dv;
        }
    }

    /// `stage[2] = e^{Lh/2} A + (h/2) φ1(Lh/2) (2 N_B − N_0)`.
    fn stage_c(&mut self) {
        let m = self.m;
        for i in 0..m {
            let co = &self.coefficients[i];
            let (q, v) = co.half.apply(self.stage[0][i], self.stage[0][m + i]);
            let nq = 2.0 * self.n[2][i] - self.n[0][i];
            let nv = 2.0 * self.n[2][m + i] - self.n[0][m + i];
            let (dq, dv) = co.half_phi1.apply(nq, nv);
            self.stage[2][i] = q + dq;
            self.stage[2][m + i] = v + dv;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// q̈ = −w q − c q̇ + F cos(Ω t), one or several coordinates.
    struct Forced {
        w: Vec<f64>,
        c: Vec<f64>,
        force: f64,
        forcing: f64,
    }

    impl OdeSystem for Forced {
        fn dimension(&self) -> usize {
            2 * self.w.len()
        }
        fn second_order(&self) -> usize {
            self.w.len()
        }
        fn rhs(&mut self, t: f64, x: &DVector<f64>, dxdt: &mut DVector<f64>) -> Result<(), String> {
            let m = self.w.len();
            for i in 0..m {
                dxdt[i] = x[m + i];
                dxdt[m + i] = -self.w[i] * x[i] - self.c[i] * x[m + i]
                    + self.force * (self.forcing * t).cos();
            }
            Ok(())
        }
    }

    impl OscillatorSystem for Forced {
        fn oscillators(&mut self, _t: f64, w: &mut [f64], c: &mut [f64]) -> Result<(), String> {
            w.copy_from_slice(&self.w);
            c.copy_from_slice(&self.c);
            Ok(())
        }
    }

    /// Exact solution of q̈ + ω² q = F cos Ω t from q(0) = q0, q̇(0) = 0.
    fn exact(omega: f64, f: f64, big: f64, q0: f64, t: f64) -> f64 {
        let a = f / (omega * omega - big * big);
        (q0 - a) * (omega * t).cos() + a * (big * t).cos()
    }

    #[test]
    fn phi_functions_match_their_definition_on_both_branches() {
        for z in [
            Complex::new(0.3, 0.4),
            Complex::new(-0.2, 0.9),
            Complex::new(1.5, -2.0),
            Complex::new(-3.0, 40.0),
        ] {
            let p = phi(z);
            let e = z.exp();
            assert!((p[0] - e).norm() < 1e-14 * e.norm());
            assert!((p[1] * z - (e - 1.0)).norm() < 1e-13);
            assert!((p[2] * z * z - (e - 1.0 - z)).norm() < 1e-13 * (1.0 + e.norm()));
            assert!(
                (p[3] * z * z * z - (e - 1.0 - z - z * z / 2.0)).norm() < 1e-12 * (1.0 + e.norm())
            );
        }
        // The two branches agree at |z| = 1.
        let a = phi(Complex::new(0.0, 0.999_999_9));
        let b = phi(Complex::new(0.0, 1.000_000_1));
        for k in 0..4 {
            assert!((a[k] - b[k]).norm() < 1e-6, "phi_{k}");
        }
    }

    /// The free vibration is exact at any h ω (here 50: a Radau IIA step would keep
    /// |R(50 i)| ≈ 6 % of it), and the forced response converges at order four.
    #[test]
    fn free_vibration_is_exact_and_forced_response_is_fourth_order() {
        let omega: f64 = 5000.0;
        let run = |h: f64, force: f64, q0: f64, span: f64| {
            let sys = Forced {
                w: vec![omega * omega],
                c: vec![0.0],
                force,
                forcing: 6.0,
            };
            let mut s = Etdrk4::new(sys, 0.0, DVector::from_vec(vec![q0, 0.0])).unwrap();
            let n = (span / h).round() as usize;
            for _ in 0..n {
                s.step(h).unwrap();
            }
            (s.state()[0], s.t())
        };
        let h = 0.01;
        let (q, t) = run(h, 0.0, 1.0, 1.0);
        assert!((q - (omega * t).cos()).abs() < 1e-9, "{q}");
        let errors: Vec<f64> = [0.02, 0.01, 0.005]
            .iter()
            .map(|&h| {
                let (q, t) = run(h, 1.0, 0.0, 1.0);
                (q - exact(omega, 1.0, 6.0, 0.0, t)).abs()
            })
            .collect();
        let order = (errors[0] / errors[1]).log2();
        assert!(
            order > 3.5 && errors[2] < 1e-12,
            "errors {errors:?}, order {order}"
        );
    }

    /// A damped oscillator's free decay is exact too: q = e^{−ζωt} (cos ω_d t + ...).
    #[test]
    fn damped_free_vibration_is_exact() {
        let (omega, zeta): (f64, f64) = (300.0, 0.05);
        let sys = Forced {
            w: vec![omega * omega],
            c: vec![2.0 * zeta * omega],
            force: 0.0,
            forcing: 0.0,
        };
        let mut s = Etdrk4::new(sys, 0.0, DVector::from_vec(vec![1.0, 0.0])).unwrap();
        for _ in 0..10 {
            s.step(0.01).unwrap();
        }
        let t = s.t();
        let wd = omega * (1.0 - zeta * zeta).sqrt();
        let exact =
            (-zeta * omega * t).exp() * ((wd * t).cos() + zeta * omega / wd * (wd * t).sin());
        assert!(
            (s.state()[0] - exact).abs() < 1e-12,
            "{} vs {exact}",
            s.state()[0]
        );
    }
}
