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
//! Left out against [`crate::Radau5`]: the partial Jacobians of the fast components (every
//! refresh forms the whole Jacobian) and the derivative of the dense output.
#![allow(clippy::excessive_precision)]

use nalgebra::{DMatrix, DVector};

use super::radau::{
    add, all_finite, check_state, euler_snap, gustafsson_quotient, invalid, next_step,
    step_quotient, validate_options, weighted_rms, Control, DifferencePoint, Factors, InitialStep,
    NewtonRate, Rate, THET, UROUND,
};
use super::{OdeSystem, RadauOptions, SolverError, SolverStats};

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

/// What one step attempt gave.
enum Attempt {
    Converged { newt: usize, err: f64 },
    NewtonSlow { factor: f64 },
    Failed,
}

/// Adaptive five-stage Radau IIA integrator (order 9); see the module documentation.
pub struct Radau9<S: OdeSystem> {
    system: S,
    n: usize,
    rtol: f64,
    atol: DVector<f64>,
    scale: DVector<f64>,
    error_weights: DVector<f64>,
    max_step: f64,
    max_steps: usize,
    jacobian_reuse: f64,
    nit: usize,
    fnewt: f64,
    t: f64,
    x: DVector<f64>,
    f0: DVector<f64>,
    t_prev: f64,
    /// The step-size and Newton control (h NaN: to be chosen by the initial-step
    /// heuristic).
    ctl: Control,
    stats: SolverStats,
    scal: DVector<f64>,
    jac: DMatrix<f64>,
    /// E1 = γ/h − J with the first pair's matrix, and the second pair's (its E1 unused).
    factors: [Factors; 2],
    /// The stage derivatives and the transformed right-hand sides of a Newton iteration.
    f: [DVector<f64>; STAGES],
    g: [DVector<f64>; STAGES],
    z: [DVector<f64>; STAGES],
    w: [DVector<f64>; STAGES],
    cont: [DVector<f64>; STAGES],
    /// The stage states of the last accepted step (the last is the new state).
    stage_states: [DVector<f64>; STAGES - 1],
    ytmp: DVector<f64>,
    ftmp: DVector<f64>,
    etmp: DVector<f64>,
}

impl<S: OdeSystem> Radau9<S> {
    /// Creates the solver at (t0, x0), as [`crate::Radau5::new`].
    pub fn new(
        mut system: S,
        t0: f64,
        x0: DVector<f64>,
        options: RadauOptions,
    ) -> Result<Self, SolverError> {
        let n = system.dimension();
        validate_options(&options, n)?;
        check_state(t0, &x0, n, "x0")?;
        let m1 = system.second_order();
        if 2 * m1 > n {
            return Err(invalid(format!(
                "second_order() = {m1}: must be at most half the dimension {n}"
            )));
        }
        // RADAU's tolerance transformation for NS stages: 0.1 tol^((NS+1)/(2 NS)).
        let expm = (STAGES as f64 + 1.0) / (2.0 * STAGES as f64);
        let rtol = 0.1 * options.rtol.powf(expm);
        let atol_internal = 0.1 * options.atol.powf(expm);
        let scale = options
            .scale
            .clone()
            .unwrap_or_else(|| DVector::from_element(n, 1.0));
        let atol = scale.map(|s| atol_internal * s);
        let error_weights = options
            .error_weights
            .clone()
            .unwrap_or_else(|| DVector::from_element(n, 1.0));
        let fnewt = (10.0 * UROUND / rtol).max(0.03f64.min(rtol.sqrt()));
        let mut f0 = DVector::zeros(n);
        if let Err(message) = system.rhs(t0, &x0, &mut f0) {
            return Err(SolverError::RhsFailure { t: t0, message });
        }
        if !all_finite(f0.as_slice()) {
            return Err(SolverError::NonFiniteState { t: t0 });
        }
        let zeros = DVector::zeros(n);
        let mut solver = Radau9 {
            system,
            n,
            rtol,
            atol,
            scale,
            error_weights,
            max_step: options.max_step,
            max_steps: options.max_steps,
            jacobian_reuse: options.jacobian_reuse,
            nit: options.max_newton_iterations,
            fnewt,
            t: t0,
            x: x0.clone(),
            f0,
            t_prev: t0,
            ctl: Control::new(options.initial_step.unwrap_or(f64::NAN)),
            stats: SolverStats {
                rhs_evaluations: 1,
                ..SolverStats::default()
            },
            scal: zeros.clone(),
            jac: DMatrix::zeros(n, n),
            factors: [Factors::new(n, m1), Factors::new(n, m1)],
            z: std::array::from_fn(|_| zeros.clone()),
            w: std::array::from_fn(|_| zeros.clone()),
            cont: std::array::from_fn(|_| zeros.clone()),
            f: std::array::from_fn(|_| zeros.clone()),
            g: std::array::from_fn(|_| zeros.clone()),
            stage_states: std::array::from_fn(|_| x0.clone()),
            ytmp: zeros.clone(),
            ftmp: zeros.clone(),
            etmp: zeros,
        };
        solver.update_scal();
        Ok(solver)
    }

    /// Current time.
    pub fn t(&self) -> f64 {
        self.t
    }

    /// Start of the last accepted step.
    pub fn t_previous(&self) -> f64 {
        self.t_prev
    }

    /// Current state.
    pub fn state(&self) -> &DVector<f64> {
        &self.x
    }

    /// f(t, x) at the current state.
    pub fn derivative(&self) -> &DVector<f64> {
        &self.f0
    }

    /// Counters.
    pub fn stats(&self) -> SolverStats {
        self.stats
    }

    /// The system.
    pub fn system(&self) -> &S {
        &self.system
    }

    /// The system, mutably.
    pub fn system_mut(&mut self) -> &mut S {
        &mut self.system
    }

    /// The stages of the last accepted step: times `t_prev + c_i h` and states (the last
    /// is the new state).
    pub fn stages(&self) -> [(f64, &DVector<f64>); STAGES] {
        let h = self.ctl.h_old;
        std::array::from_fn(|i| {
            let state = if i + 1 < STAGES {
                &self.stage_states[i]
            } else {
                &self.x
            };
            (self.t_prev + RADAU9_C[i] * h, state)
        })
    }

    /// Dense output: the collocation polynomial of the last accepted step.
    pub fn interpolate(&self, t: f64, out: &mut DVector<f64>) {
        for i in 0..self.n {
            out[i] = self.interpolate_component(t, i);
        }
    }

    /// Component `i` of [`Radau9::interpolate`].
    pub fn interpolate_component(&self, t: f64, i: usize) -> f64 {
        if !self.ctl.has_poly {
            return self.x[i];
        }
        let s = (t - self.t) / self.ctl.h_old;
        let k = |j: usize| self.cont[j][i];
        let c = |j: usize| RADAU9_C[j] - 1.0;
        self.x[i]
            + s * (k(0)
                + (s - c(3))
                    * (k(1) + (s - c(2)) * (k(2) + (s - c(1)) * (k(3) + (s - c(0)) * k(4)))))
    }

    /// A bound of `|Σ w p_i(t) − Σ w x_i|` over the last step: with `s ∈ [−1, 0]`,
    /// `p − x = s (k1 + (s − c4 + 1)(k2 + (s − c3 + 1)(k3 + (s − c2 + 1)(k4 + (s − c1 + 1) k5))))`
    /// and `|s − c_j + 1| ≤ max(c_j, 1 − c_j)` there. Zero without a polynomial.
    pub fn combination_reach(&self, weights: &[(usize, f64)]) -> f64 {
        if !self.ctl.has_poly {
            return 0.0;
        }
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

    /// Restart from a new state at time t (after a discontinuity), as
    /// [`crate::Radau5::restart`].
    pub fn restart(&mut self, t: f64, x: DVector<f64>, h: Option<f64>) -> Result<(), SolverError> {
        check_state(t, &x, self.n, "x")?;
        self.stats.rhs_evaluations += 1;
        if let Err(message) = self.system.rhs(t, &x, &mut self.ftmp) {
            return Err(SolverError::RhsFailure { t, message });
        }
        std::mem::swap(&mut self.f0, &mut self.ftmp);
        self.t = t;
        self.t_prev = t;
        for y in &mut self.stage_states {
            y.copy_from(&x);
        }
        self.x = x;
        self.ctl = Control::new(h.unwrap_or(f64::NAN));
        self.update_scal();
        Ok(())
    }

    /// Takes one accepted step that does not pass `t_stop`; returns the new time.
    pub fn step(&mut self, t_stop: f64) -> Result<f64, SolverError> {
        if !(t_stop.is_finite() && t_stop >= self.t) {
            return Err(invalid(format!(
                "t_stop = {t_stop}: must be finite and >= the current time t = {}",
                self.t
            )));
        }
        if t_stop == self.t {
            return Ok(self.t);
        }
        if 0.1 * (t_stop - self.t) <= self.t.abs() * UROUND {
            return self.snap_to(t_stop);
        }
        if self.ctl.h.is_nan() {
            self.ctl.h = self.initial_step_size(t_stop);
        }
        let expo = 1.0 / (STAGES as f64 + 1.0);
        loop {
            if self.stats.steps >= self.max_steps {
                return Err(SolverError::TooManySteps {
                    t: self.t,
                    max_steps: self.max_steps,
                });
            }
            let mut h = self.ctl.h.min(self.max_step);
            let clipped = self.t + 1.0001 * h >= t_stop;
            if clipped {
                h = t_stop - self.t;
            }
            if 0.1 * h <= self.t.abs() * UROUND || h < f64::MIN_POSITIVE {
                return Err(SolverError::StepSizeTooSmall { t: self.t, h });
            }
            if self.ctl.need_jac {
                self.compute_jacobian()?;
            }
            self.stats.steps += 1;
            if self.ctl.lu_h != h {
                self.stats.lu_decompositions += 1;
                let ok = self.factors[0].factorize(&self.jac, GAMMA / h, ALPHA[0] / h, BETA[0] / h)
                    && self.factors[1].factorize_complex(&self.jac, ALPHA[1] / h, BETA[1] / h);
                if !ok {
                    self.ctl.lu_h = f64::NAN;
                    self.unexpected_rejection(h);
                    continue;
                }
                self.ctl.lu_h = h;
            }
            let (newt, err) = match self.attempt(h) {
                Attempt::Converged { newt, err } => (newt, err),
                Attempt::NewtonSlow { factor } => {
                    self.stats.rejected += 1;
                    self.ctl.h = h * factor;
                    self.ctl.reject = true;
                    self.ctl.need_jac = !self.ctl.jac_current;
                    continue;
                }
                Attempt::Failed => {
                    self.unexpected_rejection(h);
                    continue;
                }
            };
            let mut quot = step_quotient(err.powf(expo), newt, self.nit);
            let mut h_new = h / quot;
            if err >= 1.0 {
                self.stats.rejected += 1;
                self.ctl.reject = true;
                self.ctl.h = if self.ctl.first { 0.1 * h } else { h_new };
                self.ctl.need_jac = !self.ctl.jac_current;
                continue;
            }
            let t_new = if clipped { t_stop } else { self.t + h };
            add(
                self.ytmp.as_mut_slice(),
                self.x.as_slice(),
                self.z[STAGES - 1].as_slice(),
            );
            self.stats.rhs_evaluations += 1;
            if self.system.rhs(t_new, &self.ytmp, &mut self.ftmp).is_err()
                || !all_finite(self.ytmp.as_slice())
                || !all_finite(self.ftmp.as_slice())
            {
                self.unexpected_rejection(h);
                continue;
            }
            self.ctl.accepted_since_restart += 1;
            if self.ctl.accepted_since_restart > 1 {
                let ratio = (err * err / self.ctl.err_acc).powf(expo);
                quot = quot.max(gustafsson_quotient(self.ctl.h_acc, h, ratio));
                h_new = h / quot;
            }
            self.ctl.h_acc = h;
            self.ctl.err_acc = err.max(1e-2);
            self.commit(t_new, h);
            self.ctl.h = next_step(h, h_new.min(self.max_step), self.ctl.reject, self.ctl.theta);
            self.ctl.reject = false;
            self.ctl.need_jac = self.ctl.theta > self.jacobian_reuse;
            return Ok(self.t);
        }
    }

    /// Advances to a t_stop closer than the smallest resolvable step by one explicit
    /// Euler update, as [`crate::Radau5`] does (the dense output there is the new state).
    fn snap_to(&mut self, t_stop: f64) -> Result<f64, SolverError> {
        let dt = t_stop - self.t;
        euler_snap(
            &mut self.system,
            (self.t, t_stop),
            (&mut self.x, &mut self.f0),
            (&mut self.ytmp, &mut self.ftmp),
            &mut self.stats,
        )?;
        for y in &mut self.stage_states {
            y.copy_from(&self.x);
        }
        self.t_prev = self.t;
        self.t = t_stop;
        self.ctl.h_old = dt;
        self.ctl.has_poly = false;
        self.ctl.jac_current = false;
        self.stats.steps += 1;
        self.stats.accepted += 1;
        self.update_scal();
        Ok(self.t)
    }

    fn unexpected_rejection(&mut self, h: f64) {
        self.stats.rejected += 1;
        self.ctl.h = 0.5 * h;
        self.ctl.reject = true;
        self.ctl.need_jac = !self.ctl.jac_current;
    }

    fn update_scal(&mut self) {
        for ((s, &a), &x) in self
            .scal
            .iter_mut()
            .zip(self.atol.iter())
            .zip(self.x.iter())
        {
            *s = (a + self.rtol * x.abs()).max(f64::MIN_POSITIVE);
        }
    }

    /// Hairer's HINIT, as [`crate::Radau5`]'s, for an error estimate of order 5.
    fn initial_step_size(&mut self, t_stop: f64) -> f64 {
        let mut start = InitialStep {
            t: self.t,
            x: &self.x,
            f0: &self.f0,
            scal: &self.scal,
            max_step: self.max_step,
            exponent: 1.0 / (STAGES as f64 + 1.0),
        };
        start.size(
            &mut self.system,
            t_stop,
            &mut self.ytmp,
            &mut self.ftmp,
            &mut self.stats,
        )
    }

    fn compute_jacobian(&mut self) -> Result<(), SolverError> {
        self.stats.jacobian_evaluations += 1;
        if !self
            .system
            .jacobian(self.t, &self.x, &self.f0, &mut self.jac)
        {
            let at = DifferencePoint {
                t: self.t,
                x: &self.x,
                f0: &self.f0,
                scale: &self.scale,
            };
            let columns: Vec<usize> = (0..self.n).collect();
            at.columns(
                &mut self.system,
                &columns,
                &mut self.jac,
                &mut self.ytmp,
                &mut self.ftmp,
                &mut self.stats,
            )?;
        }
        if !all_finite(self.jac.as_slice()) {
            return Err(SolverError::NonFiniteState { t: self.t });
        }
        self.ctl.need_jac = false;
        self.ctl.jac_current = true;
        self.ctl.lu_h = f64::NAN;
        Ok(())
    }

    /// `out_i = Σ_j m[i][j] v_j[k]` for every component k.
    fn transform(
        m: &[[f64; STAGES]; STAGES],
        from: &[DVector<f64>; STAGES],
        to: &mut [DVector<f64>; STAGES],
    ) {
        let n = from[0].len();
        for k in 0..n {
            let v: [f64; STAGES] = std::array::from_fn(|j| from[j][k]);
            for (i, row) in m.iter().enumerate() {
                to[i][k] = row.iter().zip(&v).map(|(a, b)| a * b).sum();
            }
        }
    }

    fn attempt(&mut self, h: f64) -> Attempt {
        let n = self.n;
        // Starting values: the last step's collocation polynomial, extrapolated.
        if self.ctl.first || !self.ctl.has_poly || h > 8.0 * self.ctl.h_old {
            for v in self.z.iter_mut().chain(self.w.iter_mut()) {
                v.fill(0.0);
            }
        } else {
            let ratio = h / self.ctl.h_old;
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
        let mut newt = 0;
        self.ctl.faccon = self.ctl.faccon.max(UROUND).powf(0.8);
        self.ctl.theta = THET;
        let (mut f, mut g) = (std::mem::take(&mut self.f), std::mem::take(&mut self.g));
        let outcome = self.newton(h, &mut f, &mut g, &mut newt);
        (self.f, self.g) = (f, g);
        if let Some(failed) = outcome {
            return failed;
        }
        self.error_estimate(h, newt)
    }

    /// The simplified Newton iteration from the starting values in `z`/`w`; `None` when it
    /// converged, else the attempt's outcome.
    fn newton(
        &mut self,
        h: f64,
        f: &mut [DVector<f64>; STAGES],
        g: &mut [DVector<f64>; STAGES],
        newt: &mut usize,
    ) -> Option<Attempt> {
        let n = self.n;
        let mut rate = NewtonRate::default();
        loop {
            if *newt >= self.nit {
                return Some(Attempt::Failed);
            }
            for (i, fi) in f.iter_mut().enumerate() {
                add(
                    self.ytmp.as_mut_slice(),
                    self.x.as_slice(),
                    self.z[i].as_slice(),
                );
                self.stats.rhs_evaluations += 1;
                if self
                    .system
                    .rhs(self.t + RADAU9_C[i] * h, &self.ytmp, fi)
                    .is_err()
                {
                    return Some(Attempt::Failed);
                }
            }
            Self::transform(&TI, f, g);
            for k in 0..n {
                g[0][k] -= GAMMA / h * self.w[0][k];
                for p in 0..2 {
                    let (a, b) = (ALPHA[p] / h, BETA[p] / h);
                    let (wr, wi) = (self.w[1 + 2 * p][k], self.w[2 + 2 * p][k]);
                    g[1 + 2 * p][k] += -a * wr + b * wi;
                    g[2 + 2 * p][k] += -a * wi - b * wr;
                }
            }
            self.factors[0].solve_real(g[0].as_mut_slice());
            for p in 0..2 {
                let (re, im) = g.split_at_mut(2 + 2 * p);
                self.factors[p].solve_complex(re[1 + 2 * p].as_mut_slice(), im[0].as_mut_slice());
            }
            *newt += 1;
            let mut sum = 0.0;
            for gi in g.iter() {
                for k in 0..n {
                    let r = gi[k] / self.scal[k];
                    sum += r * r;
                }
            }
            let dyno = (sum / (STAGES * n) as f64).sqrt();
            if !dyno.is_finite() {
                return Some(Attempt::Failed);
            }
            let (theta, faccon) = (&mut self.ctl.theta, &mut self.ctl.faccon);
            match rate.update(*newt, self.nit, dyno, self.fnewt, theta, faccon) {
                Rate::Going => {}
                Rate::Slow { factor } => return Some(Attempt::NewtonSlow { factor }),
                Rate::Diverging => return Some(Attempt::Failed),
            }
            for (wi, gi) in self.w.iter_mut().zip(g.iter()) {
                *wi += gi;
            }
            Self::transform(&T, &self.w, &mut self.z);
            if self.ctl.faccon * dyno <= self.fnewt {
                return None;
            }
        }
    }

    /// The error estimate of a converged attempt.
    fn error_estimate(&mut self, h: f64, newt: usize) -> Attempt {
        let n = self.n;
        // Error estimate: (γ/h − J)⁻¹ (f(x0) + Σ e_i z_i/h).
        for k in 0..n {
            let combination: f64 = (0..STAGES).map(|i| E[i] / h * self.z[i][k]).sum();
            self.ftmp[k] = combination;
            self.etmp[k] = combination + self.f0[k];
        }
        self.factors[0].solve_real(self.etmp.as_mut_slice());
        let mut err = weighted_rms(&self.etmp, &self.scal, &self.error_weights).max(1e-10);
        if err >= 1.0 && (self.ctl.first || self.ctl.reject) {
            add(
                self.ytmp.as_mut_slice(),
                self.x.as_slice(),
                self.etmp.as_slice(),
            );
            self.stats.rhs_evaluations += 1;
            let mut f_perturbed = DVector::zeros(n);
            if self
                .system
                .rhs(self.t, &self.ytmp, &mut f_perturbed)
                .is_ok()
            {
                add(
                    self.etmp.as_mut_slice(),
                    f_perturbed.as_slice(),
                    self.ftmp.as_slice(),
                );
                self.factors[0].solve_real(self.etmp.as_mut_slice());
                let refined = weighted_rms(&self.etmp, &self.scal, &self.error_weights);
                if refined.is_finite() {
                    err = refined.max(1e-10);
                }
            }
        }
        if !err.is_finite() {
            return Attempt::Failed;
        }
        Attempt::Converged { newt, err }
    }

    /// Accept the step: stage states, the collocation polynomial's divided differences,
    /// the new state (in `ytmp`, with f there in `ftmp`).
    fn commit(&mut self, t_new: f64, h: f64) {
        let c = RADAU9_C;
        let (c1m1, c2m1, c3m1, c4m1) = (c[0] - 1.0, c[1] - 1.0, c[2] - 1.0, c[3] - 1.0);
        for k in 0..self.n {
            let z: [f64; STAGES] = std::array::from_fn(|i| self.z[i][k]);
            for i in 0..STAGES - 1 {
                self.stage_states[i][k] = self.x[k] + z[i];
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
            for (j, v) in [cont1, cont2, cont3, cont4, cont5].into_iter().enumerate() {
                self.cont[j][k] = v;
            }
        }
        std::mem::swap(&mut self.x, &mut self.ytmp);
        std::mem::swap(&mut self.f0, &mut self.ftmp);
        self.t_prev = self.t;
        self.t = t_new;
        self.ctl.h_old = h;
        self.ctl.first = false;
        self.ctl.has_poly = true;
        self.ctl.jac_current = false;
        self.stats.accepted += 1;
        self.update_scal();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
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
            s.rtol = 1.0;
            s.atol.fill(1.0);
            s.update_scal();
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
