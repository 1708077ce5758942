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
//! /(λ1 − λ2)`), complex for an under-damped block and real for an over-damped one, and
//! near critical damping, where `λ1 ≈ λ2`, from the Taylor series of `f` at their mean
//! (`block_phi`); the scalar `φ_k` use their Taylor series for `|z| < 1` and the recurrence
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
    /// [`OdeSystem::second_order`], which must be half the dimension. Any real values:
    /// under-damped (`w_i > c_i²/4`), critically damped and over-damped blocks alike.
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

/// Where [`block_phi`] takes the confluent form: half the eigenvalue gap `|z1 − z2|/2`
/// at most this fraction of the block's scale (see there).
const CONFLUENT: f64 = 0.01;

/// Terms `j = 0..=CONFLUENT_TERMS` of the confluent series in `δ` (see [`block_phi`]).
const CONFLUENT_TERMS: usize = 4;

/// `φ_k^{(n)}(x)`, the `n`-th derivatives of `φ0..φ3` at a real `|x| < 1`, for `n` up to
/// `2 CONFLUENT_TERMS + 1`: the series `φ_k^{(n)}(x) = Σ_i x^i (i + 1)⋯(i + n) / (i + n + k)!`,
/// whose terms relative to the first are at most `|x|^i / i!` (22 of them reach round-off).
fn phi_derivatives(x: f64) -> [[f64; 2 * CONFLUENT_TERMS + 2]; 4] {
    let mut d = [[0.0; 2 * CONFLUENT_TERMS + 2]; 4];
    for (k, row) in d.iter_mut().enumerate() {
        for (n, out) in row.iter_mut().enumerate() {
            // First term n!/(n + k)!.
            let mut term = 1.0;
            for j in n + 1..=n + k {
                term /= j as f64;
            }
            let mut sum = term;
            for i in 0..22 {
                term *= x * (i + n + 1) as f64 / ((i + 1) * (i + n + k + 1)) as f64;
                sum += term;
            }
            *out = sum;
        }
    }
    d
}

/// The functions `φ0..φ3` of the block `A = h [[0, 1], [−w, −c]]`, for any real `w`,
/// `c` (under-, critically and over-damped).
///
/// The eigenvalues are `z = m ± d` with `m = −c h / 2` and `d² = δ = (c²/4 − w) h²`.
///
/// * Under-damped (`δ < 0`): Sylvester's formula on the complex pair,
///   `f(A) = [f(z1)(A − z2 I) − f(z2)(A − z1 I)]/(z1 − z2)`. With `z2 = conj(z1)` the
///   difference `f(z1) − f(z2)` is `2i Im f(z1)`, which the complex arithmetic computes
///   to relative accuracy however close the pair: no cancellation as `d → 0`.
/// * Over-damped (`δ > 0`): the same formula on the two real eigenvalues, the larger
///   `m ± d` first and the other as `det A / z` (no cancellation in `m + d` when
///   `d ≈ |m|`). Here `f(z1) − f(z2)` does cancel: it loses a factor
///   `max(1, |m|)/|d|` of accuracy, which the confluent form caps at `1/CONFLUENT`.
/// * Confluent (`|d| ≤ CONFLUENT |m|`, and for real eigenvalues also `|d| ≤ CONFLUENT`):
///   with `N = A − m I`, `N² = δ I`, so `f(A) = C I + S N` with `C = (f(z1) + f(z2))/2`
///   and `S = (f(z1) − f(z2))/(z1 − z2)`, real on either side of critical damping and
///   finite at `d = 0`, where the block is a Jordan block and `S = f'(m)`. For `|m| < 1`
///   both come from the Taylor series at `m`, `C = Σ_j f^{(2j)}(m) δ^j / (2j)!` and
///   `S = Σ_j f^{(2j+1)}(m) δ^j / (2j + 1)!`: there `|δ| ≤ CONFLUENT² = 1e-4` and the
///   coefficients of the entire `φ_k` fall at least like `2^{−n}`, so
///   `CONFLUENT_TERMS + 1 = 5` terms leave a truncation below `1e-22`. For `|m| ≥ 1`, `C`
///   from the eigenvalues, `S` for `φ0` as `e^m sinh(d)/d` and for the others by the
///   recurrence `S_k = (S_{k−1} − C_k)/m` (see [`confluent_phi`]).
fn block_phi(h: f64, w: f64, c: f64) -> [Block; 4] {
    let disc = 4.0 * w - c * c;
    let m = -0.5 * c * h;
    let half_gap = 0.5 * disc.abs().sqrt() * h;
    let scale = if disc > 0.0 {
        m.abs()
    } else {
        m.abs().max(1.0)
    };
    if half_gap <= CONFLUENT * scale {
        return confluent_phi(h, w, m, -0.25 * disc * h * h);
    }
    if disc < 0.0 {
        real_phi(h, w, m, half_gap)
    } else {
        complex_phi(h, w, c, m, half_gap)
    }
}

/// [`block_phi`] for a complex pair `m ± i d`, `d > 0`.
fn complex_phi(h: f64, w: f64, c: f64, m: f64, d: f64) -> [Block; 4] {
    // Eigenvalues of the block, times h: (−c ± i sqrt(4w − c²)) h / 2.
    let (re, im) = (m, d);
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

/// [`block_phi`] for two real eigenvalues `m ± d`, `d > 0`, away from confluence.
fn real_phi(h: f64, w: f64, m: f64, d: f64) -> [Block; 4] {
    // The eigenvalue of larger magnitude, then the other from the determinant w h².
    let z2 = m + d.copysign(m);
    let z1 = w * h * h / z2;
    let f1 = phi(Complex::new(z1, 0.0)).map(|v| v.re);
    let f2 = phi(Complex::new(z2, 0.0)).map(|v| v.re);
    // A − z2 I and A − z1 I, with the trace −c h = z1 + z2 in the lower right.
    let a2 = [[-z2, h], [-w * h, z1]];
    let a1 = [[-z1, h], [-w * h, z2]];
    let mut out = [Block::default(); 4];
    for k in 0..4 {
        for r in 0..2 {
            for s in 0..2 {
                out[k].0[r][s] = (f1[k] * a2[r][s] - f2[k] * a1[r][s]) / (z1 - z2);
            }
        }
    }
    out
}

/// [`block_phi`] near or at confluence: `f(A) = C I + S (A − m I)`, `(A − m I)² = δ I`.
fn confluent_phi(h: f64, w: f64, m: f64, delta: f64) -> [Block; 4] {
    let mut even = [0.0; 4];
    let mut odd = [0.0; 4];
    if m.abs() < 1.0 {
        // The Taylor series at m, in δ (≤ CONFLUENT² here): Horner for
        // C = Σ_j f^{(2j)} δ^j/(2j)!, S = Σ_j f^{(2j+1)} δ^j/(2j + 1)!.
        for (k, f) in phi_derivatives(m).iter().enumerate() {
            for j in (0..=CONFLUENT_TERMS).rev() {
                let n = 2 * j;
                let factorial: f64 = (1..=n).map(|i| i as f64).product();
                even[k] = even[k] * delta + f[n] / factorial;
                odd[k] = odd[k] * delta + f[n + 1] / (factorial * (n + 1) as f64);
            }
        }
    } else {
        // C_k = (φ_k(z1) + φ_k(z2))/2 from the eigenvalues m ± d (no cancellation: they are
        // close), S_0 = e^m sinh(d)/d, and S_k = (S_{k−1} − C_k)/m, the divided difference of
        // z φ_k = φ_{k−1} − 1/(k − 1)! averaged over the two nodes: the matrix form of the
        // scalar recurrence, stable for |m| ≥ 1 as that is for |z| ≥ 1.
        let d = delta.abs().sqrt();
        if delta < 0.0 {
            for (k, v) in phi(Complex::new(m, d)).iter().enumerate() {
                even[k] = v.re;
            }
        } else {
            let (p, q) = (phi(Complex::new(m + d, 0.0)), phi(Complex::new(m - d, 0.0)));
            for k in 0..4 {
                even[k] = 0.5 * (p[k].re + q[k].re);
            }
        }
        // sinh(d)/d (sin(d)/d for δ < 0) as the series Σ_j δ^j/(2j + 1)! for |δ| < 1.
        let shc = if delta.abs() < 1.0 {
            let (mut term, mut sum) = (1.0, 1.0);
            for j in 1..12 {
                term *= delta / ((2 * j) * (2 * j + 1)) as f64;
                sum += term;
            }
            sum
        } else if delta > 0.0 {
            d.sinh() / d
        } else {
            d.sin() / d
        };
        odd[0] = m.exp() * shc;
        for k in 1..4 {
            odd[k] = (odd[k - 1] - even[k]) / m;
        }
    }
    let mut out = [Block::default(); 4];
    for k in 0..4 {
        out[k].0 = [
            [even[k] - odd[k] * m, odd[k] * h],
            [-odd[k] * w * h, even[k] + odd[k] * m],
        ];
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

    /// Double-double arithmetic (about 32 digits), for an independent reference.
    #[derive(Clone, Copy, Debug, Default)]
    struct Dd(f64, f64);

    impl Dd {
        fn from(a: f64) -> Self {
            Dd(a, 0.0)
        }
        fn renorm(s: f64, e: f64) -> Self {
            let hi = s + e;
            Dd(hi, e - (hi - s))
        }
        fn add(self, o: Dd) -> Dd {
            let s = self.0 + o.0;
            let bb = s - self.0;
            let e = (self.0 - (s - bb)) + (o.0 - bb);
            Dd::renorm(s, e + self.1 + o.1)
        }
        fn mul(self, o: Dd) -> Dd {
            let p = self.0 * o.0;
            let e = self.0.mul_add(o.0, -p) + self.0 * o.1 + self.1 * o.0;
            Dd::renorm(p, e)
        }
        fn div(self, b: f64) -> Dd {
            let q1 = self.0 / b;
            let p = q1 * b;
            let pe = q1.mul_add(b, -p);
            let r = ((self.0 - p) - pe) + self.1;
            Dd::renorm(q1, r / b)
        }
    }

    type Mat8 = [[Dd; 8]; 8];

    fn mat_mul(a: &Mat8, b: &Mat8) -> Mat8 {
        let mut c = [[Dd::default(); 8]; 8];
        for i in 0..8 {
            for j in 0..8 {
                let mut s = Dd::default();
                for k in 0..8 {
                    s = s.add(a[i][k].mul(b[k][j]));
                }
                c[i][j] = s;
            }
        }
        c
    }

    /// φ0..φ3 of the 2 × 2 matrix `a` as the first block row of the exponential of the
    /// augmented matrix [[a, I, 0, 0], [0, 0, I, 0], [0, 0, 0, I], 0], by scaling and
    /// squaring a 40-term Taylor series in double-double arithmetic: independent of
    /// eigenvalues, valid for any `a` and accurate far below f64 round-off.
    fn reference_phi(a: [[f64; 2]; 2]) -> [[[f64; 2]; 2]; 4] {
        let mut m = [[0.0; 8]; 8];
        for r in 0..2 {
            for s in 0..2 {
                m[r][s] = a[r][s];
            }
        }
        for b in 0..3 {
            for r in 0..2 {
                m[2 * b + r][2 * b + 2 + r] = 1.0;
            }
        }
        let norm = m
            .iter()
            .map(|row| row.iter().map(|v| v.abs()).sum::<f64>())
            .fold(0.0, f64::max);
        let squarings = (norm / 0.25).log2().ceil().max(0.0) as i32;
        let scale = 2f64.powi(-squarings);
        let x: Mat8 = m.map(|row| row.map(|v| Dd::from(v * scale)));
        let mut sum = [[Dd::default(); 8]; 8];
        let mut term = [[Dd::default(); 8]; 8];
        for i in 0..8 {
            sum[i][i] = Dd::from(1.0);
            term[i][i] = Dd::from(1.0);
        }
        for n in 1..40 {
            term = mat_mul(&term, &x).map(|row| row.map(|v| v.div(n as f64)));
            for i in 0..8 {
                for j in 0..8 {
                    sum[i][j] = sum[i][j].add(term[i][j]);
                }
            }
        }
        for _ in 0..squarings {
            sum = mat_mul(&sum, &sum);
        }
        let mut out = [[[0.0; 2]; 2]; 4];
        for (k, block) in out.iter_mut().enumerate() {
            for r in 0..2 {
                for s in 0..2 {
                    block[r][s] = sum[r][2 * k + s].0 + sum[r][2 * k + s].1;
                }
            }
        }
        out
    }

    /// Largest entry error of `f` against `reference`, relative to the largest entry of
    /// `reference`, after balancing the block by `D = diag(1, sqrt(w))` (position and
    /// velocity over the frequency: the entries of `A` are then of one size).
    fn block_error(f: &Block, reference: &[[f64; 2]; 2], w: f64) -> f64 {
        let b = w.abs().sqrt().max(f64::MIN_POSITIVE);
        let balance = |m: [[f64; 2]; 2]| [[m[0][0], m[0][1] * b], [m[1][0] / b, m[1][1]]];
        let (f, r) = (balance(f.0), balance(*reference));
        let mut error: f64 = 0.0;
        let mut size: f64 = 0.0;
        for i in 0..2 {
            for j in 0..2 {
                error = error.max((f[i][j] - r[i][j]).abs());
                size = size.max(r[i][j].abs());
            }
        }
        error / size
    }

    /// φ_k of the block at every damping ratio, against the double-double exponential of
    /// the augmented matrix. Each block is a well-conditioned function of the block's
    /// entries (its derivative is bounded by |φ_k'| ≤ 1 on the closed left half-plane, times
    /// the block's non-normality, which balancing makes O(1)), so its floating-point
    /// evaluation can be accurate to a small multiple of round-off; 1e-12 leaves room for the
    /// cancellation the divided difference has just outside the confluent range (a factor
    /// 1/CONFLUENT = 100) and the recurrence's near |z| = 1.
    #[test]
    fn block_phi_is_accurate_at_every_damping_ratio() {
        let mut worst: f64 = 0.0;
        // Where the switch to the confluent form lies: |d|/|m| = sqrt(|1 − ζ²|)/ζ.
        let switch_under = 1.0 / (1.0 + CONFLUENT * CONFLUENT).sqrt();
        let switch_over = 1.0 / (1.0 - CONFLUENT * CONFLUENT).sqrt();
        let zetas = [
            0.0,
            0.02,
            0.5,
            1.0 - 1e-9,
            1.0,
            1.0 + 1e-9,
            2.0,
            50.0,
            switch_under * (1.0 - 1e-6),
            switch_under * (1.0 + 1e-6),
            switch_over * (1.0 - 1e-6),
            switch_over * (1.0 + 1e-6),
        ];
        for (omega, hs) in [
            (1.0, &[1e-3, 0.01, 0.3, 1.0, 2.5, 10.0, 40.0][..]),
            (5000.0, &[2.4e-4, 1.2e-4, 1e-6][..]),
        ] {
            for &zeta in &zetas {
                for &h in hs {
                    let (w, c) = (omega * omega, 2.0 * zeta * omega);
                    let f = block_phi(h, w, c);
                    let reference = reference_phi([[0.0, h], [-w * h, -c * h]]);
                    for k in 0..4 {
                        let e = block_error(&f[k], &reference[k], w);
                        assert!(
                            e < 1e-12,
                            "phi_{k}, omega {omega}, zeta {zeta}, h {h}: error {e:e}, {:?} vs {:?}",
                            f[k].0,
                            reference[k]
                        );
                        worst = worst.max(e);
                    }
                }
            }
        }
        // Blocks whose eigenvalues are not those of an oscillator: a pair at zero (the
        // nilpotent [[0, h], [0, 0]]), a real pair about zero (w < 0) and a zero eigenvalue.
        for (w, c) in [
            (0.0, 0.0),
            (-1e-8, 0.0),
            (-4.0, 0.0),
            (0.0, 3.0),
            (1e-10, 0.0),
        ] {
            let h = 0.7;
            let f = block_phi(h, w, c);
            let reference = reference_phi([[0.0, h], [-w * h, -c * h]]);
            for k in 0..4 {
                let e = block_error(&f[k], &reference[k], 1.0);
                assert!(e < 1e-12, "phi_{k}, w {w}, c {c}: error {e:e}");
            }
        }
        eprintln!("worst relative error {worst:e}");
    }

    /// At the switch to the confluent form the two formulas agree to round-off on the same
    /// block (so φ_k is continuous there, as it is across critical damping, which lies
    /// inside the confluent range), and the blocks either side of critical damping move by
    /// no more than the block itself: |Δφ_k| ≤ |ΔA| sup|φ_k'| with |ΔA| = 2 Δζ ω h in the
    /// balanced block and |φ_k'| ≤ 1 on the closed left half-plane (a factor 4 for the
    /// non-normality of the balanced block).
    #[test]
    fn block_phi_is_continuous_across_critical_damping_and_the_switch() {
        let switch_under = 1.0 / (1.0 + CONFLUENT * CONFLUENT).sqrt();
        let switch_over = 1.0 / (1.0 - CONFLUENT * CONFLUENT).sqrt();
        let mut worst: f64 = 0.0;
        for h in [0.05, 0.5, 3.0, 30.0] {
            for zeta in [switch_under, switch_over] {
                let c = 2.0 * zeta;
                let disc = 4.0 - c * c;
                let m = -0.5 * c * h;
                let d = 0.5 * disc.abs().sqrt() * h;
                let confluent = confluent_phi(h, 1.0, m, -0.25 * disc * h * h);
                let other = if disc > 0.0 {
                    complex_phi(h, 1.0, c, m, d)
                } else {
                    real_phi(h, 1.0, m, d)
                };
                for k in 0..4 {
                    let e = block_error(&confluent[k], &other[k].0, 1.0);
                    assert!(e < 1e-12, "phi_{k}, h {h}, zeta {zeta}: jump {e:e}");
                    worst = worst.max(e);
                }
            }
            let step = 1e-9;
            let at = block_phi(h, 1.0, 2.0);
            for zeta in [1.0 - step, 1.0 + step] {
                let near = block_phi(h, 1.0, 2.0 * zeta);
                for k in 0..4 {
                    let size = at[k].0.iter().flatten().fold(0.0f64, |s, v| s.max(v.abs()));
                    let e = block_error(&near[k], &at[k].0, 1.0) * size;
                    assert!(e <= 4.0 * 2.0 * step * h + 1e-15, "phi_{k}, h {h}: {e:e}");
                }
            }
        }
        eprintln!("largest jump at the switch {worst:e}");
    }

    /// A critically damped and an over-damped oscillator's free decay, stepped at h ω = 2:
    /// q = e^{−ωt}(1 + ωt) and the two-exponential solution from q(0) = 1, q̇(0) = 0.
    #[test]
    fn critically_and_over_damped_free_decay_is_exact() {
        let omega: f64 = 300.0;
        for zeta in [1.0, 3.0] {
            let sys = Forced {
                w: vec![omega * omega],
                c: vec![2.0 * zeta * omega],
                force: 0.0,
                forcing: 0.0,
            };
            let mut s = Etdrk4::new(sys, 0.0, DVector::from_vec(vec![1.0, 0.0])).unwrap();
            for _ in 0..10 {
                s.step(2.0 / omega).unwrap();
            }
            let t = s.t();
            let exact = if zeta == 1.0 {
                (-omega * t).exp() * (1.0 + omega * t)
            } else {
                let r = omega * (zeta * zeta - 1.0).sqrt();
                let (l1, l2) = (-zeta * omega + r, -zeta * omega - r);
                (l1 * (l2 * t).exp() - l2 * (l1 * t).exp()) / (l1 - l2)
            };
            let q = s.state()[0];
            assert!(
                (q - exact).abs() < 1e-12 * exact.abs(),
                "zeta {zeta}: {q} vs {exact}"
            );
        }
    }
}
