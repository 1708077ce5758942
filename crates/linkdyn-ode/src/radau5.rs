//! The three-stage Radau IIA method (order 5), Hairer and Wanner's RADAU5: its
//! coefficients, and the arithmetic of its steps as a [`Kernel`] of [`crate::RadauIIA`]
//! ([`crate::Radau5`]).
//!
//! One step attempt: starting values from the last step's collocation polynomial, the
//! simplified Newton iteration on the stages transformed by the eigenvectors of `A⁻¹`
//! (one real system with γ and one complex with α + iβ, SLVRAD), and the embedded error
//! estimate `(γ/h − J)⁻¹ (f(x₀) + Σ e_i z_i/h)` of order 3 (ESTRAD).

// The method constants are written with all the digits of radau5.f (or of a 40-digit
// evaluation), so that they can be checked against the source; f64 rounds them.
#![allow(clippy::excessive_precision)]

use nalgebra::{DMatrix, DVector};

use super::kernel::{Attempt, Core, Kernel};
use super::linalg::Factors;
use super::OdeSystem;

#[cfg(test)]
pub(crate) const SQ6: f64 = 2.449_489_742_783_178_098_197_284_074_705_891_391_965_947_480_656_67;

/// Radau IIA nodes c_1 = (4 - sqrt 6)/10, c_2 = (4 + sqrt 6)/10, c_3 = 1.
pub const RADAU_C: [f64; 3] = [
    0.155_051_025_721_682_190_180_271_592_529_410_860_803_4,
    0.644_948_974_278_317_809_819_728_407_470_589_139_196_6,
    1.0,
];

/// Radau IIA weights b_1 = (16 - sqrt 6)/36, b_2 = (16 + sqrt 6)/36, b_3 = 1/9 (the last row
/// of A). A quadrature of g over an accepted step is h * sum_i b_i g(t_n + c_i h, Y_i).
pub const RADAU_B: [f64; 3] = [
    0.376_403_062_700_467_275_050_075_442_369_280_794_667_6,
    0.512_485_826_188_421_613_838_813_446_519_608_094_221_3,
    0.111_111_111_111_111_111_111_111_111_111_111_111_111_1,
];

/// The Radau IIA weights [`RADAU_B`].
pub fn radau_b() -> [f64; 3] {
    RADAU_B
}

pub(crate) const C1: f64 = RADAU_C[0];
pub(crate) const C2: f64 = RADAU_C[1];
pub(crate) const C1M1: f64 = C1 - 1.0;
pub(crate) const C2M1: f64 = C2 - 1.0;
pub(crate) const C1MC2: f64 = C1 - C2;

/// Real eigenvalue of A^-1 (Hairer's U1 after inversion).
pub(crate) const GAMMA: f64 = 3.637_834_252_744_495_732_208_418_513_577_775_797_946;
/// Complex pair alpha +- i beta of eigenvalues of A^-1.
pub(crate) const ALPHA: f64 = 2.681_082_873_627_752_133_895_790_743_211_112_101_027;
pub(crate) const BETA: f64 = 3.050_430_199_247_410_569_426_377_624_787_567_904_441;

/// Error-estimate coefficients d_i (ESTRAD's DD1..DD3).
pub(crate) const DD1: f64 = -10.048_809_399_827_415_562_460_329_507_647_079_914_59;
pub(crate) const DD2: f64 = 1.382_142_733_160_748_895_793_662_840_980_413_247_921;
pub(crate) const DD3: f64 = -1.0 / 3.0;

// Hairer's transformation T and its inverse: T^-1 A^-1 T = [[g,0,0],[0,a,-b],[0,b,a]].
pub(crate) const T11: f64 = 9.123_239_487_089_294_279_2e-2;
pub(crate) const T12: f64 = -0.141_255_295_020_954_208_43;
pub(crate) const T13: f64 = -3.002_919_410_514_742_449_2e-2;
pub(crate) const T21: f64 = 0.241_717_932_707_107_018_96;
pub(crate) const T22: f64 = 0.204_129_352_293_799_931_99;
pub(crate) const T23: f64 = 0.382_942_112_757_261_937_79;
pub(crate) const T31: f64 = 0.966_048_182_615_092_936_19;
pub(crate) const T32: f64 = 1.0;
pub(crate) const T33: f64 = 0.0;
pub(crate) const TI11: f64 = 4.325_579_890_063_155_351_0;
pub(crate) const TI12: f64 = 0.339_199_251_815_809_869_54;
pub(crate) const TI13: f64 = 0.541_770_539_935_874_871_19;
pub(crate) const TI21: f64 = -4.178_718_591_551_904_727_3;
pub(crate) const TI22: f64 = -0.327_682_820_761_062_387_08;
pub(crate) const TI23: f64 = 0.476_623_554_500_550_451_96;
pub(crate) const TI31: f64 = -0.502_872_634_945_786_875_95;
pub(crate) const TI32: f64 = 2.571_926_949_855_605_429_2;
pub(crate) const TI33: f64 = -0.596_039_204_828_224_924_97;

/// The three-stage method's storage: the iteration matrices' factors, the stage
/// increments `z_i` and their transforms `w_i`, the collocation polynomial's coefficients
/// and the inner stage states of the last step.
#[derive(Clone, Debug)]
pub struct ThreeStages {
    factors: Factors,
    z1: DVector<f64>,
    z2: DVector<f64>,
    z3: DVector<f64>,
    w1: DVector<f64>,
    w2: DVector<f64>,
    w3: DVector<f64>,
    cont1: DVector<f64>,
    cont2: DVector<f64>,
    cont3: DVector<f64>,
    y1: DVector<f64>,
    y2: DVector<f64>,
}

impl ThreeStages {
    /// Starting values: the last step's collocation polynomial, extrapolated to the stages
    /// of a step `h` (zero on the first step, without a polynomial, or beyond 8 times the
    /// last step: more than the controller proposes, only after a step shortened to land
    /// on t_stop).
    fn starting_values(&mut self, ctl: &super::control::Control, h: f64) {
        let n = self.z1.len();
        if ctl.first || !ctl.has_poly || h > 8.0 * ctl.h_old {
            for v in [
                &mut self.z1,
                &mut self.z2,
                &mut self.z3,
                &mut self.w1,
                &mut self.w2,
                &mut self.w3,
            ] {
                v.fill(0.0);
            }
            return;
        }
        let c3q = h / ctl.h_old;
        let c1q = C1 * c3q;
        let c2q = C2 * c3q;
        let [k1, k2, k3] = first(n, [&self.cont1, &self.cont2, &self.cont3]);
        let [z1s, z2s, z3s] = first_mut(n, [&mut self.z1, &mut self.z2, &mut self.z3]);
        let [w1s, w2s, w3s] = first_mut(n, [&mut self.w1, &mut self.w2, &mut self.w3]);
        for i in 0..n {
            let (ak1, ak2, ak3) = (k1[i], k2[i], k3[i]);
            let z1 = c1q * (ak1 + (c1q - C2M1) * (ak2 + (c1q - C1M1) * ak3));
            let z2 = c2q * (ak1 + (c2q - C2M1) * (ak2 + (c2q - C1M1) * ak3));
            let z3 = c3q * (ak1 + (c3q - C2M1) * (ak2 + (c3q - C1M1) * ak3));
            z1s[i] = z1;
            z2s[i] = z2;
            z3s[i] = z3;
            [w1s[i], w2s[i], w3s[i]] = apply(&TI, [z1, z2, z3]);
        }
    }

    /// The right-hand sides of the transformed linear systems (SLVRAD) from the stage
    /// derivatives `F_i` (in `z_i`), solved in place: the Newton increments of `w_i`.
    fn newton_increments(&mut self, h: f64) {
        let n = self.z1.len();
        let (fac1, alphn, betan) = (GAMMA / h, ALPHA / h, BETA / h);
        let [z1s, z2s, z3s] = first_mut(n, [&mut self.z1, &mut self.z2, &mut self.z3]);
        let [w1s, w2s, w3s] = first(n, [&self.w1, &self.w2, &self.w3]);
        for i in 0..n {
            let [g1, g2, g3] = apply(&TI, [z1s[i], z2s[i], z3s[i]]);
            let (w2, w3) = (w2s[i], w3s[i]);
            z1s[i] = g1 - fac1 * w1s[i];
            z2s[i] = g2 - alphn * w2 + betan * w3;
            z3s[i] = g3 - alphn * w3 - betan * w2;
        }
        self.factors.solve_real(self.z1.as_mut_slice());
        self.factors
            .solve_complex(self.z2.as_mut_slice(), self.z3.as_mut_slice());
    }

    /// The RMS norm of the Newton increments (in `z_i`) in the error scales.
    fn increment_norm(&self, scal: &DVector<f64>) -> f64 {
        let n = self.z1.len();
        let [z1s, z2s, z3s] = first(n, [&self.z1, &self.z2, &self.z3]);
        let scal = &scal.as_slice()[..n];
        let mut sum = 0.0;
        for i in 0..n {
            let r = 1.0 / scal[i];
            let (a, b, c) = (z1s[i] * r, z2s[i] * r, z3s[i] * r);
            sum += a * a + b * b + c * c;
        }
        (sum / (3 * n) as f64).sqrt()
    }

    /// `w_i += Δw_i` (the increments in `z_i`), then `z = T w`.
    fn apply_increments(&mut self) {
        let n = self.z1.len();
        let [z1s, z2s, z3s] = first_mut(n, [&mut self.z1, &mut self.z2, &mut self.z3]);
        let [w1s, w2s, w3s] = first_mut(n, [&mut self.w1, &mut self.w2, &mut self.w3]);
        for i in 0..n {
            let f1 = w1s[i] + z1s[i];
            let f2 = w2s[i] + z2s[i];
            let f3 = w3s[i] + z3s[i];
            w1s[i] = f1;
            w2s[i] = f2;
            w3s[i] = f3;
            [z1s[i], z2s[i], z3s[i]] = apply(&T, [f1, f2, f3]);
        }
    }

    /// The simplified Newton iteration from the starting values; `Err` with the
    /// attempt's outcome where it does not converge.
    fn newton<S: OdeSystem>(&mut self, core: &mut Core<S>, h: f64) -> Result<usize, Attempt> {
        let mut newton = core.start_newton();
        loop {
            core.may_iterate(&newton)?;
            // F_i = f(t + c_i h, x + Z_i), written into Z_i.
            for (stage, c) in RADAU_C.iter().enumerate() {
                let z = match stage {
                    0 => &mut self.z1,
                    1 => &mut self.z2,
                    _ => &mut self.z3,
                };
                core.stage_point(z);
                core.stage_rhs(*c, h, z).map_err(Attempt::Failed)?;
            }
            self.newton_increments(h);
            let converged = core.judge(&mut newton, self.increment_norm(&core.scal))?;
            self.apply_increments();
            if converged {
                return Ok(newton.iterations);
            }
        }
    }
}

/// The transformation T (`z = T w`) and its inverse, row by row.
const T: [[f64; 3]; 3] = [[T11, T12, T13], [T21, T22, T23], [T31, T32, T33]];
const TI: [[f64; 3]; 3] = [[TI11, TI12, TI13], [TI21, TI22, TI23], [TI31, TI32, TI33]];

/// `m v`, each row summed left to right.
fn apply(m: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    m.map(|row| row[0] * v[0] + row[1] * v[1] + row[2] * v[2])
}

/// The first `n` entries of three vectors.
fn first(n: usize, v: [&DVector<f64>; 3]) -> [&[f64]; 3] {
    v.map(|v| &v.as_slice()[..n])
}

/// The first `n` entries of three vectors, mutably.
fn first_mut(n: usize, v: [&mut DVector<f64>; 3]) -> [&mut [f64]; 3] {
    v.map(|v| &mut v.as_mut_slice()[..n])
}

impl Kernel for ThreeStages {
    const NODES: &'static [f64] = &RADAU_C;
    const TOLERANCE_EXPONENT: f64 = 2.0 / 3.0;
    const ERROR_EXPONENT: f64 = 0.25;

    fn amplification_squared(y: f64) -> f64 {
        super::oscillation_amplification_squared(y)
    }

    fn error_root(err: f64) -> f64 {
        err.sqrt().sqrt()
    }

    fn new(n: usize, m1: usize, x0: &DVector<f64>) -> Self {
        let zeros = DVector::zeros(n);
        ThreeStages {
            factors: Factors::new(n, m1),
            z1: zeros.clone(),
            z2: zeros.clone(),
            z3: zeros.clone(),
            w1: zeros.clone(),
            w2: zeros.clone(),
            w3: zeros.clone(),
            cont1: zeros.clone(),
            cont2: zeros.clone(),
            cont3: zeros,
            y1: x0.clone(),
            y2: x0.clone(),
        }
    }

    /// E1 = γ/h I − J and E2 = (α + iβ)/h I − J (reduced to the lower block for a
    /// second-order system, see [`Factors`]).
    fn factorize(&mut self, jac: &DMatrix<f64>, h: f64) -> bool {
        self.factors.factorize(jac, GAMMA / h, ALPHA / h, BETA / h)
    }

    fn attempt<S: OdeSystem>(&mut self, core: &mut Core<S>, h: f64) -> Attempt {
        self.starting_values(&core.ctl, h);
        let newt = match self.newton(core, h) {
            Ok(newt) => newt,
            Err(outcome) => return outcome,
        };
        // Error estimate (ESTRAD, identity mass matrix).
        let n = core.n;
        let (hee1, hee2, hee3) = (DD1 / h, DD2 / h, DD3 / h);
        {
            let [z1s, z2s, z3s] = first(n, [&self.z1, &self.z2, &self.z3]);
            let (fs, es, f0) = (
                &mut core.ftmp.as_mut_slice()[..n],
                &mut core.etmp.as_mut_slice()[..n],
                &core.f0.as_slice()[..n],
            );
            for i in 0..n {
                let f2 = hee1 * z1s[i] + hee2 * z2s[i] + hee3 * z3s[i];
                fs[i] = f2;
                es[i] = f2 + f0[i];
            }
        }
        match core.error_estimate(&self.factors) {
            Ok(err) => Attempt::Converged { newt, err },
            Err(failure) => Attempt::Failed(failure),
        }
    }

    fn last_increment(&self) -> &DVector<f64> {
        &self.z3
    }

    fn commit(&mut self, x: &DVector<f64>) {
        let n = x.len();
        let [z1s, z2s, z3s] = first(n, [&self.z1, &self.z2, &self.z3]);
        let [k1, k2, k3] = first_mut(n, [&mut self.cont1, &mut self.cont2, &mut self.cont3]);
        let (y1, y2, x) = (
            &mut self.y1.as_mut_slice()[..n],
            &mut self.y2.as_mut_slice()[..n],
            &x.as_slice()[..n],
        );
        for i in 0..n {
            let (z1, z2, z3) = (z1s[i], z2s[i], z3s[i]);
            y1[i] = x[i] + z1;
            y2[i] = x[i] + z2;
            let c1 = (z2 - z3) / C2M1;
            let ak = (z1 - z2) / C1MC2;
            let acont3 = (ak - z1 / C1) / C2;
            let c2 = (ak - c1) / C1M1;
            k1[i] = c1;
            k2[i] = c2;
            k3[i] = c2 - acont3;
        }
    }

    fn reset_stages(&mut self, x: &DVector<f64>) {
        self.y1.copy_from(x);
        self.y2.copy_from(x);
    }

    fn stage_state(&self, i: usize) -> &DVector<f64> {
        [&self.y1, &self.y2][i]
    }

    /// `p_i = x_i + s (k1 + (s − c2 + 1)(k2 + (s − c1 + 1) k3))`.
    fn interpolate_component(&self, x: &DVector<f64>, s: f64, i: usize) -> f64 {
        x[i] + s * (self.cont1[i] + (s - C2M1) * (self.cont2[i] + (s - C1M1) * self.cont3[i]))
    }

    /// With `s ∈ [−1, 0]`: `|s| ≤ 1`, `|s − c2 + 1| ≤ c2`, `|s − c1 + 1| ≤ 1 − c1`.
    fn combination_reach(&self, weights: &[(usize, f64)]) -> f64 {
        let combine = |c: &DVector<f64>| weights.iter().map(|&(i, w)| w * c[i]).sum::<f64>();
        let (k1, k2, k3) = (
            combine(&self.cont1).abs(),
            combine(&self.cont2).abs(),
            combine(&self.cont3).abs(),
        );
        k1 + (1.0 + C2M1) * (k2 + (-C1M1) * k3)
    }
}

impl ThreeStages {
    /// Time derivative of the collocation polynomial at `s = (t − t_new)/h`, component by
    /// component into `out`.
    pub(crate) fn interpolate_derivative(&self, s: f64, inv_h: f64, out: &mut DVector<f64>) {
        for i in 0..out.len() {
            // p(s) = s r(s), r = k1 + (s - c2m1) q, q = k2 + (s - c1m1) k3.
            let k3 = self.cont3[i];
            let q = self.cont2[i] + (s - C1M1) * k3;
            let r = self.cont1[i] + (s - C2M1) * q;
            let dr = q + (s - C2M1) * k3;
            out[i] = (r + s * dr) * inv_h;
        }
    }
}

#[cfg(test)]
// Tests index several parallel arrays (tableau, nodes, weights) by component.
#[allow(clippy::needless_range_loop)]
mod tests {
    use super::*;
    use nalgebra::{Matrix3, Vector3};

    /// Butcher matrix of Radau IIA (s = 3) from its closed form.
    fn butcher_a() -> Matrix3<f64> {
        let s6 = 6f64.sqrt();
        Matrix3::new(
            (88.0 - 7.0 * s6) / 360.0,
            (296.0 - 169.0 * s6) / 1800.0,
            (-2.0 + 3.0 * s6) / 225.0,
            (296.0 + 169.0 * s6) / 1800.0,
            (88.0 + 7.0 * s6) / 360.0,
            (-2.0 - 3.0 * s6) / 225.0,
            (16.0 - s6) / 36.0,
            (16.0 + s6) / 36.0,
            1.0 / 9.0,
        )
    }

    #[test]
    fn transformation_and_tableau_constants() {
        let t = Matrix3::new(T11, T12, T13, T21, T22, T23, T31, T32, T33);
        let ti = Matrix3::new(TI11, TI12, TI13, TI21, TI22, TI23, TI31, TI32, TI33);
        // Hairer's constants have 20 digits: T T^-1 = I up to rounding of 3-term sums of
        // O(5) products, i.e. a few 1e-15.
        let id = t * ti;
        assert!((id - Matrix3::identity()).abs().max() < 1e-14, "{id}");
        let a = butcher_a();
        let ainv = a.try_inverse().unwrap();
        let lambda = ti * ainv * t;
        let expected = Matrix3::new(GAMMA, 0.0, 0.0, 0.0, ALPHA, -BETA, 0.0, BETA, ALPHA);
        // A^-1 has entries O(10) and is computed in f64: 1e-12 leaves a wide margin.
        assert!((lambda - expected).abs().max() < 1e-12, "{lambda}");
        // gamma, alpha, beta from Hairer's closed form.
        let u1 = (6.0 + 81f64.cbrt() - 9f64.cbrt()) / 30.0;
        let al = (12.0 - 81f64.cbrt() + 9f64.cbrt()) / 60.0;
        let be = (81f64.cbrt() + 9f64.cbrt()) * 3f64.sqrt() / 60.0;
        let cno = al * al + be * be;
        assert!((GAMMA - 1.0 / u1).abs() < 1e-14);
        assert!((ALPHA - al / cno).abs() < 1e-14);
        assert!((BETA - be / cno).abs() < 1e-14);
        // Nodes, weights (= last row of A), d_i.
        let s6 = 6f64.sqrt();
        assert!((SQ6 - s6).abs() < 1e-15);
        assert!((RADAU_C[0] - (4.0 - s6) / 10.0).abs() < 1e-16);
        assert!((RADAU_C[1] - (4.0 + s6) / 10.0).abs() < 1e-16);
        let b = radau_b();
        for j in 0..3 {
            assert!((b[j] - a[(2, j)]).abs() < 1e-15);
        }
        assert!((DD1 + (13.0 + 7.0 * s6) / 3.0).abs() < 1e-14);
        assert!((DD2 - (-13.0 + 7.0 * s6) / 3.0).abs() < 1e-14);
        // Order conditions: the quadrature (b, c) is exact for polynomials of degree 4
        // (sum b_i c_i^(k-1) = 1/k, k = 1..5) and the stage order is 3
        // (sum_j a_ij c_j^(k-1) = c_i^k / k, k = 1..3).
        for k in 1..=5 {
            let q: f64 = (0..3).map(|i| b[i] * RADAU_C[i].powi(k - 1)).sum();
            assert!((q - 1.0 / k as f64).abs() < 1e-15, "k = {k}");
        }
        for k in 1..=3 {
            let ck = Vector3::from_fn(|i, _| RADAU_C[i].powi(k - 1));
            let lhs = a * ck;
            for i in 0..3 {
                assert!((lhs[i] - RADAU_C[i].powi(k) / k as f64).abs() < 1e-15);
            }
        }
        // The error-estimate polynomial: (d1, d2, d3) annihilates the stage values of
        // polynomials of degree <= 2 up to the f(x_n) term (d . c^k = 0 for k = 1, 2 and
        // d . c^0 ... ): check d . (c_i) = -1/gamma... left to the convergence tests.
    }
}
