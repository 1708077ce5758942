//! Radau IIA with five stages (order 9), for runs that resolve lightly damped modes for
//! long times (linkdyn takes it for every run that resolves a mode).
//!
//! Why: the three-stage method keeps a free vibration by `|R(iy)| ≈ 1 − y⁶/7200` per step
//! (`y = h ω`), so resolving a mode over `N` periods within an amplitude budget `b` needs
//! `y ≤ (7200 b/(2π N))^{1/5}`; the five-stage method's stability function is the (4, 5)
//! Padé approximant of `e^z`, `|R(iy)| ≈ 1 − y¹⁰ 4! 5!/(9! 10!)`, so the same budget allows
//! `y ≤ (b/(2.19e-9 · 2π N))^{1/9}`: for a 9 kHz mode over 2 s within 0.5 %, y = 1.40
//! instead of 0.20.
//!
//! The method is Hairer and Wanner's RADAU with `NS = 5` (identity mass matrix): the
//! simplified Newton iteration on the stages transformed by the eigenvectors of `A⁻¹`
//! (one real eigenvalue γ, two complex pairs α_k ± iβ_k), the embedded error estimate
//! `(γ/h − J)⁻¹ (f(x₀) + Σ e_i z_i/h)` of order 5, the dense output by the collocation
//! polynomial, and the step-size controller with the predictive correction of Gustafsson.
//! The coefficients are those of OrdinaryDiffEq.jl's `RadauIIA9Tableau` (a public
//! reference); the tests check them against the collocation conditions.
//!
//! The step-size and Newton control, the Jacobians (partial ones of the fast components
//! included), restarts and the initial step are [`crate::RadauIIA`]'s, the same as the
//! three-stage method's; left out against it: the derivative of the dense output. The
//! Newton tolerance is RADAU5's `min(0.03, √rtol')` of the internal tolerance
//! `rtol' = 0.1 rtol^{2/3}`, the three-stage method's: one rtol, one internal tolerance,
//! whatever the stages. RADAU's own `(NS + 1)/(2 NS) = 0.6` for `NS = 5` is 3.4 × looser
//! at rtol 1e-8 (1.6e-6 against 4.6e-7); on the default contact scenario it left the
//! current 4 % of its peak off the full model in the 50 ms of impacts that end the first
//! revolution, where 2/3 keeps it within 1.4e-3 for 20 % more steps (docs/model.md,
//! section 7b).
//!
//! A right-hand side with a kink inside a step (a Hertz contact's onset) costs the
//! order-9 method more of its accuracy than the order-5 one: on a bouncing mass integrated
//! across its impacts, rtol 1e-8 ends 3.8e-5 m/s from the rebound speed (1 m/s) where three
//! stages end about 2e-8 from it (`both_stage_counts_share_the_jacobian_policy`). Locate such
//! kinks as events and restart there, as linkdyn's contact runs do.
#![allow(clippy::excessive_precision)]

use nalgebra::{DMatrix, DVector};

use super::control::Control;
use super::kernel::{Attempt, Core, Kernel};
use super::linalg::Factors;
use super::OdeSystem;

/// Number of stages.
pub const STAGES: usize = 5;

/// Nodes c_1 … c_5 (c_5 = 1): the zeros of the Radau right polynomial.
pub const RADAU9_C: [f64; STAGES] = [
    5.710419611451768219312e-2,
    2.768430136381238276800e-1,
    5.835904323689168200567e-1,
    8.602401356562194478479e-1,
    1.0,
];

/// Real eigenvalue γ of `A⁻¹` and its complex pairs α_k ± iβ_k.
const GAMMA: f64 = 6.286704751729276645173e0;
const ALPHA: [f64; 2] = [3.655694325463572258243e0, 5.700953298671789419170e0];
const BETA: [f64; 2] = [6.543736899360077294021e0, 3.210265600308549888425e0];

/// Error-estimate coefficients e_i (multiplying z_i/h).
const E: [f64; STAGES] = [
    -2.778093394406463730479e1,
    3.641478498049213152712e0,
    -1.252547721169118720491e0,
    5.920031671845428725662e-1,
    -2.000000000000000000000e-1,
];

/// Eigenvector matrix T (`z = T w`) and its inverse.
const T: [[f64; STAGES]; STAGES] = [
    [
        -1.251758622050104589014e-2,
        -1.024204781790882707009e-2,
        4.767387729029572386318e-2,
        -1.147851525522951470794e-2,
        -1.401985889287541028108e-2,
    ],
    [
        -1.491670151895382429004e-3,
        5.017286451737105816299e-2,
        -9.433181918161143698066e-2,
        -7.668830749180162885157e-3,
        2.470857842651852681253e-2,
    ],
    [
        -7.298187638808714862266e-2,
        -2.305395340434179467214e-1,
        1.027030453801258997922e-1,
        1.939846399882895091122e-2,
        8.180035370375117083639e-2,
    ],
    [
        -3.800914400035681041264e-1,
        3.778939022488612495439e-1,
        4.667441303324943592896e-1,
        4.076011712801990666217e-1,
        1.996824278868025259365e-1,
    ],
    [-9.219789736812104884883e-1, 1.0, 0.0, 1.0, 0.0],
];
const TI: [[f64; STAGES]; STAGES] = [
    [
        -3.004156772154440162771e1,
        -1.386510785627141316518e1,
        -3.480002774795185561828e0,
        1.032008797825263422771e0,
        -8.043030450739899174753e-1,
    ],
    [
        5.344186437834911598895e0,
        4.593615567759161004454e0,
        -3.036360323459424298646e0,
        1.050660190231458863860e0,
        -2.727786118642962705386e-1,
    ],
    [
        3.748059807439804860051e0,
        -3.984965736343884667252e0,
        -1.044415641608018792942e0,
        1.184098568137948487231e0,
        -4.499177701567803688988e-1,
    ],
    [
        -3.304188021351900000806e1,
        -1.737695347906356701945e1,
        -1.721290632540055611515e-1,
        -9.916977798254264258817e-2,
        5.312281158383066671849e-1,
    ],
    [
        -8.611443979875291977700e0,
        9.699991409528808231336e0,
        1.914728639696874284851e0,
        2.418692006084940026427e0,
        -1.047463487935337418694e0,
    ],
];

/// `|R(iy)|²` of the five-stage method: `R = P(z)/Q(z)`, the (4, 5) Padé approximant of
/// `e^z`, `P = Σ_{k≤4} p_k z^k`, `Q = Σ_{k≤5} q_k (−z)^k` with
/// `p_k = (9−k)! 4!/(9! k! (4−k)!)`, `q_k = (9−k)! 5!/(9! k! (5−k)!)`.
pub fn oscillation_amplification9_squared(y: f64) -> f64 {
    const P: [f64; 5] = [1.0, 4.0 / 9.0, 1.0 / 12.0, 1.0 / 126.0, 1.0 / 3024.0];
    const Q: [f64; 6] = [
        1.0,
        5.0 / 9.0,
        5.0 / 36.0,
        5.0 / 252.0,
        5.0 / 3024.0,
        1.0 / 15120.0,
    ];
    // Beyond y = 1e25 the polynomials overflow; |R(iy)| ≈ (p4/q5)/y = 5/y there.
    if y.abs() > 1e25 {
        return 25.0 / (y * y);
    }
    let y2 = y * y;
    let (p_re, p_im) = (P[0] - P[2] * y2 + P[4] * y2 * y2, y * (P[1] - P[3] * y2));
    let (q_re, q_im) = (
        Q[0] - Q[2] * y2 + Q[4] * y2 * y2,
        y * (-Q[1] + Q[3] * y2 - Q[5] * y2 * y2),
    );
    (p_re * p_re + p_im * p_im) / (q_re * q_re + q_im * q_im)
}

/// The five-stage method's storage: the factors of the three iteration matrices (`E1`
/// and the first pair's in the first, the second pair's in the second), the stage
/// derivatives `f_i` and transformed right-hand sides `g_i` of a Newton iteration, the
/// stage increments `z_i` and their transforms `w_i`, the collocation polynomial's
/// coefficients and the inner stage states of the last step.
#[derive(Clone, Debug)]
pub struct FiveStages {
    factors: [Factors; 2],
    f: [DVector<f64>; STAGES],
    g: [DVector<f64>; STAGES],
    z: [DVector<f64>; STAGES],
    w: [DVector<f64>; STAGES],
    cont: [DVector<f64>; STAGES],
    stage_states: [DVector<f64>; STAGES - 1],
}

impl FiveStages {
    /// `out_i = Σ_j m[i][j] v_j[k]` for every component k (each sum left to right, over
    /// contiguous slices so that the compiler vectorises across components).
    fn transform(
        m: &[[f64; STAGES]; STAGES],
        from: &[DVector<f64>; STAGES],
        to: &mut [DVector<f64>; STAGES],
    ) {
        let n = from[0].len();
        let v: [&[f64]; STAGES] = std::array::from_fn(|j| &from[j].as_slice()[..n]);
        for (row, out) in m.iter().zip(to.iter_mut()) {
            let out = &mut out.as_mut_slice()[..n];
            for (k, o) in out.iter_mut().enumerate() {
                *o = row[0] * v[0][k]
                    + row[1] * v[1][k]
                    + row[2] * v[2][k]
                    + row[3] * v[3][k]
                    + row[4] * v[4][k];
            }
        }
    }

    /// Starting values: the last step's collocation polynomial, extrapolated (zero on the
    /// first step, without a polynomial, or beyond 8 times the last step).
    fn starting_values(&mut self, ctl: &Control, h: f64) {
        let n = self.z[0].len();
        if ctl.first || !ctl.has_poly || h > 8.0 * ctl.h_old {
            for v in self.z.iter_mut().chain(self.w.iter_mut()) {
                v.fill(0.0);
            }
            return;
        }
        let ratio = h / ctl.h_old;
        let c = |j: usize| RADAU9_C[j] - 1.0;
        for i in 0..STAGES {
            let s = RADAU9_C[i] * ratio;
            for k in 0..n {
                let kk = |j: usize| self.cont[j][k];
                self.z[i][k] = s
                    * (kk(0)
                        + (s - c(3))
                            * (kk(1)
                                + (s - c(2))
                                    * (kk(2) + (s - c(1)) * (kk(3) + (s - c(0)) * kk(4)))));
            }
        }
        Self::transform(&TI, &self.z, &mut self.w);
    }

    /// The transformed right-hand sides from the stage derivatives in `f`, solved into
    /// `g`: the Newton increments of `w_i`.
    fn newton_increments(&mut self, h: f64) {
        let n = self.z[0].len();
        Self::transform(&TI, &self.f, &mut self.g);
        let w: [&[f64]; STAGES] = std::array::from_fn(|j| &self.w[j].as_slice()[..n]);
        let [g0, g1, g2, g3, g4] = self.g.each_mut().map(|g| &mut g.as_mut_slice()[..n]);
        let fac = GAMMA / h;
        for (g, &w) in g0.iter_mut().zip(w[0]) {
            *g -= fac * w;
        }
        for (p, (gr, gi)) in [(g1, g2), (g3, g4)].into_iter().enumerate() {
            let (a, b) = (ALPHA[p] / h, BETA[p] / h);
            let (wr, wi) = (w[1 + 2 * p], w[2 + 2 * p]);
            for k in 0..n {
                gr[k] += -a * wr[k] + b * wi[k];
                gi[k] += -a * wi[k] - b * wr[k];
            }
        }
        let g = &mut self.g;
        self.factors[0].solve_real(g[0].as_mut_slice());
        for p in 0..2 {
            let (re, im) = g.split_at_mut(2 + 2 * p);
            self.factors[p].solve_complex(re[1 + 2 * p].as_mut_slice(), im[0].as_mut_slice());
        }
    }

    /// The RMS norm of the Newton increments (in `g`) in the error scales.
    fn increment_norm(&self, scal: &DVector<f64>) -> f64 {
        let n = self.z[0].len();
        let scal = &scal.as_slice()[..n];
        let mut sum = 0.0;
        for gi in self.g.iter() {
            for (&g, &s) in gi.as_slice()[..n].iter().zip(scal) {
                let r = g / s;
                sum += r * r;
            }
        }
        (sum / (STAGES * n) as f64).sqrt()
    }

    /// The simplified Newton iteration from the starting values in `z`/`w`; `Err` with
    /// the attempt's outcome where it does not converge.
    fn newton<S: OdeSystem>(&mut self, core: &mut Core<S>, h: f64) -> Result<usize, Attempt> {
        let mut newton = core.start_newton();
        loop {
            core.may_iterate(&newton)?;
            for (i, fi) in self.f.iter_mut().enumerate() {
                core.stage_point(&self.z[i]);
                core.stage_rhs(RADAU9_C[i], h, fi)
                    .map_err(Attempt::Failed)?;
            }
            self.newton_increments(h);
            let converged = core.judge(&mut newton, self.increment_norm(&core.scal))?;
            for (wi, gi) in self.w.iter_mut().zip(self.g.iter()) {
                *wi += gi;
            }
            Self::transform(&T, &self.w, &mut self.z);
            if converged {
                return Ok(newton.iterations);
            }
        }
    }
}

impl Kernel for FiveStages {
    const NODES: &'static [f64] = &RADAU9_C;
    /// The three-stage method's 2/3 (RADAU's `(NS + 1)/(2 NS)` = 0.6 is looser; see the
    /// module docs).
    const TOLERANCE_EXPONENT: f64 = 2.0 / 3.0;
    const ERROR_EXPONENT: f64 = 1.0 / (STAGES as f64 + 1.0);

    fn amplification_squared(y: f64) -> f64 {
        oscillation_amplification9_squared(y)
    }

    fn error_root(err: f64) -> f64 {
        err.powf(Self::ERROR_EXPONENT)
    }

    fn new(n: usize, m1: usize, x0: &DVector<f64>) -> Self {
        let zeros = DVector::zeros(n);
        FiveStages {
            factors: [Factors::new(n, m1), Factors::new(n, m1)],
            f: std::array::from_fn(|_| zeros.clone()),
            g: std::array::from_fn(|_| zeros.clone()),
            z: std::array::from_fn(|_| zeros.clone()),
            w: std::array::from_fn(|_| zeros.clone()),
            cont: std::array::from_fn(|_| zeros.clone()),
            stage_states: std::array::from_fn(|_| x0.clone()),
        }
    }

    /// E1 = γ/h − J with the first pair's matrix, and the second pair's (its E1 unused).
    fn factorize(&mut self, jac: &DMatrix<f64>, h: f64) -> bool {
        self.factors[0].factorize(jac, GAMMA / h, ALPHA[0] / h, BETA[0] / h)
            && self.factors[1].factorize_complex(jac, ALPHA[1] / h, BETA[1] / h)
    }

    fn attempt<S: OdeSystem>(&mut self, core: &mut Core<S>, h: f64) -> Attempt {
        self.starting_values(&core.ctl, h);
        let newt = match self.newton(core, h) {
            Ok(newt) => newt,
            Err(outcome) => return outcome,
        };
        // Error estimate: (γ/h − J)⁻¹ (f(x0) + Σ e_i z_i/h).
        for k in 0..core.n {
            let combination: f64 = (0..STAGES).map(|i| E[i] / h * self.z[i][k]).sum();
            core.ftmp[k] = combination;
            core.etmp[k] = combination + core.f0[k];
        }
        match core.error_estimate(&self.factors[0]) {
            Ok(err) => Attempt::Converged { newt, err },
            Err(failure) => Attempt::Failed(failure),
        }
    }

    fn last_increment(&self) -> &DVector<f64> {
        &self.z[STAGES - 1]
    }

    /// Stage states and the collocation polynomial's divided differences.
    fn commit(&mut self, x: &DVector<f64>) {
        let c = RADAU9_C;
        let (c1m1, c2m1, c3m1, c4m1) = (c[0] - 1.0, c[1] - 1.0, c[2] - 1.0, c[3] - 1.0);
        let n = x.len();
        let x = &x.as_slice()[..n];
        let zs: [&[f64]; STAGES] = std::array::from_fn(|i| &self.z[i].as_slice()[..n]);
        let mut states = self
            .stage_states
            .each_mut()
            .map(|y| &mut y.as_mut_slice()[..n]);
        let mut cont = self.cont.each_mut().map(|c| &mut c.as_mut_slice()[..n]);
        for k in 0..n {
            let z: [f64; STAGES] = std::array::from_fn(|i| zs[i][k]);
            for (y, &zi) in states.iter_mut().zip(&z) {
                y[k] = x[k] + zi;
            }
            let cont1 = (z[3] - z[4]) / c4m1;
            let tmp1 = (z[2] - z[3]) / (c[2] - c[3]);
            let cont2 = (tmp1 - cont1) / c3m1;
            let tmp2 = (z[1] - z[2]) / (c[1] - c[2]);
            let tmp3 = (tmp2 - tmp1) / (c[1] - c[3]);
            let cont3 = (tmp3 - cont2) / c2m1;
            let tmp4 = (z[0] - z[1]) / (c[0] - c[1]);
            let tmp5 = (tmp4 - tmp2) / (c[0] - c[2]);
            let tmp6 = (tmp5 - tmp3) / (c[0] - c[3]);
            let cont4 = (tmp6 - cont3) / c1m1;
            let tmp7 = z[0] / c[0];
            let tmp8 = (tmp4 - tmp7) / c[1];
            let tmp9 = (tmp5 - tmp8) / c[2];
            let tmp10 = (tmp6 - tmp9) / c[3];
            let cont5 = cont4 - tmp10;
            for (c, v) in cont.iter_mut().zip([cont1, cont2, cont3, cont4, cont5]) {
                c[k] = v;
            }
        }
    }

    fn reset_stages(&mut self, x: &DVector<f64>) {
        for y in &mut self.stage_states {
            y.copy_from(x);
        }
    }

    fn stage_state(&self, i: usize) -> &DVector<f64> {
        &self.stage_states[i]
    }

    fn interpolate_component(&self, x: &DVector<f64>, s: f64, i: usize) -> f64 {
        let k = |j: usize| self.cont[j][i];
        let c = |j: usize| RADAU9_C[j] - 1.0;
        x[i] + s
            * (k(0)
                + (s - c(3))
                    * (k(1) + (s - c(2)) * (k(2) + (s - c(1)) * (k(3) + (s - c(0)) * k(4)))))
    }

    /// With `s ∈ [−1, 0]`,
    /// `p − x = s (k1 + (s − c4 + 1)(k2 + (s − c3 + 1)(k3 + (s − c2 + 1)(k4 + (s − c1 + 1) k5))))`
    /// and `|s − c_j + 1| ≤ max(c_j, 1 − c_j)` there.
    fn combination_reach(&self, weights: &[(usize, f64)]) -> f64 {
        let k = |j: usize| {
            weights
                .iter()
                .map(|&(i, w)| w * self.cont[j][i])
                .sum::<f64>()
                .abs()
        };
        let m = |j: usize| RADAU9_C[j].max(1.0 - RADAU9_C[j]);
        k(0) + m(3) * (k(1) + m(2) * (k(2) + m(1) * (k(3) + m(0) * k(4))))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Radau9, RadauOptions};
    use nalgebra::{Matrix5, Vector5};

    /// The collocation matrix A of the nodes: `A_ij = ∫_0^{c_i} ℓ_j`.
    fn butcher_a() -> Matrix5<f64> {
        let c = RADAU9_C;
        // A = C_q C_p⁻¹ with C_p[i][j] = c_i^j, C_q[i][j] = c_i^{j+1}/(j+1).
        let cp = Matrix5::from_fn(|i, j| c[i].powi(j as i32));
        let cq = Matrix5::from_fn(|i, j| c[i].powi(j as i32 + 1) / (j as f64 + 1.0));
        cq * cp.try_inverse().unwrap()
    }

    #[test]
    fn the_transformation_block_diagonalises_the_inverse_collocation_matrix() {
        let a_inv = butcher_a().try_inverse().unwrap();
        let t = Matrix5::from_fn(|i, j| T[i][j]);
        let ti = Matrix5::from_fn(|i, j| TI[i][j]);
        assert!((t * ti - Matrix5::identity()).abs().max() < 1e-12);
        let lambda = ti * a_inv * t;
        let mut expected = Matrix5::zeros();
        expected[(0, 0)] = GAMMA;
        for p in 0..2 {
            let (r, i) = (1 + 2 * p, 2 + 2 * p);
            expected[(r, r)] = ALPHA[p];
            expected[(i, i)] = ALPHA[p];
            expected[(r, i)] = -BETA[p];
            expected[(i, r)] = BETA[p];
        }
        assert!(
            (lambda - expected).abs().max() < 1e-9,
            "T⁻¹ A⁻¹ T = {lambda}"
        );
    }

    #[test]
    fn the_stability_function_is_the_collocation_methods() {
        // R(z) = 1 + z bᵀ (I − z A)⁻¹ 1, with b the last row of A (stiffly accurate).
        use nalgebra::Complex;
        let a = butcher_a().map(|v| Complex::new(v, 0.0));
        let b = a.row(4).transpose();
        for y in [0.1, 0.5, 1.0, 1.4, 3.0] {
            let z = Complex::new(0.0, y);
            let m = Matrix5::<Complex<f64>>::identity() - a * z;
            let ones = Vector5::repeat(Complex::new(1.0, 0.0));
            let x = m.lu().solve(&ones).unwrap();
            let r = Complex::new(1.0, 0.0) + z * b.dot(&x);
            let expected = oscillation_amplification9_squared(y);
            assert!((r.norm_sqr() - expected).abs() < 1e-12, "y = {y}");
        }
        // The leading term: 1 − |R(iy)| ≈ 4! 5!/(9! 10!) y¹⁰.
        let y: f64 = 0.5;
        let loss = 1.0 - oscillation_amplification9_squared(y).sqrt();
        let leading = 24.0 * 120.0 / (362_880.0 * 3_628_800.0) * y.powi(10);
        assert!((loss / leading - 1.0).abs() < 0.01, "{loss} vs {leading}");
    }

    struct Oscillator {
        omega: f64,
    }

    impl OdeSystem for Oscillator {
        fn dimension(&self) -> usize {
            2
        }
        fn second_order(&self) -> usize {
            1
        }
        fn rhs(&mut self, _t: f64, x: &DVector<f64>, d: &mut DVector<f64>) -> Result<(), String> {
            d[0] = x[1];
            d[1] = -self.omega * self.omega * x[0];
            Ok(())
        }
    }

    fn fixed(h: f64) -> RadauOptions {
        RadauOptions {
            rtol: 1e-3,
            atol: 1e-3,
            initial_step: Some(h),
            max_step: h,
            ..RadauOptions::default()
        }
    }

    /// With the error test never failing (loose tolerances) and the step fixed, the
    /// free oscillation's amplitude after N steps is |R(i h ω)|^N, and the error at the
    /// end falls as h⁹ (the method's order).
    #[test]
    fn a_fixed_step_oscillation_keeps_the_stability_function_and_converges_at_order_nine() {
        let omega = 1.0;
        let end = 10.0;
        let mut errors = Vec::new();
        for steps in [20usize, 40] {
            let h = end / steps as f64;
            let mut s = Radau9::new(
                Oscillator { omega },
                0.0,
                DVector::from_vec(vec![1.0, 0.0]),
                RadauOptions {
                    rtol: 1e-14,
                    atol: 1e-14,
                    ..fixed(h)
                },
            )
            .unwrap();
            // Force the fixed step: loose error test by construction of the check below.
            s.loosen_error_test();
            while s.t() < end - 1e-12 {
                s.step(end).unwrap();
            }
            let x = s.state();
            let amplitude = (x[0] * x[0] + x[1] * x[1] / (omega * omega)).sqrt();
            let expected = oscillation_amplification9_squared(h * omega).powf(steps as f64 / 2.0);
            assert!(
                (amplitude - expected).abs() < 1e-12,
                "{steps} steps: {amplitude} vs {expected}"
            );
            errors.push(((x[0] - end.cos()).powi(2) + (x[1] + end.sin()).powi(2)).sqrt());
            // Dense output at a point inside the last step.
            let tm = s.t_previous() + 0.3 * (s.t() - s.t_previous());
            let p = s.interpolate_component(tm, 0);
            assert!(
                (p - tm.cos()).abs() < 1e-5,
                "dense output {p} vs {}",
                tm.cos()
            );
        }
        let order = (errors[0] / errors[1]).log2();
        assert!((8.5..10.0).contains(&order), "order {order}: {errors:?}");
    }

    /// Van der Pol at μ = 1e3 (stiff): the adaptive method reaches the reference value
    /// of x(2) within the tolerance.
    #[test]
    fn stiff_van_der_pol_reaches_its_reference() {
        struct Vdp;
        impl OdeSystem for Vdp {
            fn dimension(&self) -> usize {
                2
            }
            fn rhs(
                &mut self,
                _t: f64,
                x: &DVector<f64>,
                d: &mut DVector<f64>,
            ) -> Result<(), String> {
                let mu = 1e3;
                d[0] = x[1];
                d[1] = mu * ((1.0 - x[0] * x[0]) * x[1] - x[0]);
                Ok(())
            }
        }
        let solve = |rtol: f64| {
            let mut s = Radau9::new(
                Vdp,
                0.0,
                DVector::from_vec(vec![2.0, 0.0]),
                RadauOptions {
                    rtol,
                    atol: rtol,
                    ..RadauOptions::default()
                },
            )
            .unwrap();
            while s.t() < 2.0 {
                s.step(2.0).unwrap();
            }
            (s.state()[0], s.stats())
        };
        let (reference, _) = solve(1e-12);
        let (x, stats) = solve(1e-6);
        assert!((x - reference).abs() < 1e-4, "{x} vs {reference}");
        assert!(stats.accepted < 2000, "{stats:?}");
    }
}
