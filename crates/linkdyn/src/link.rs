//! Link bodies: a uniform Euler–Bernoulli beam in a floating chord frame.
//!
//! A point of link *j* at chord coordinate `s ∈ [0, L]` (measured from its first joint
//! `P`) sits at
//!
//! ```text
//! r(s, t) = P + s e(θ) + w(s, t) n(θ),     w(s, t) = Σ_{i=1..S} sin(iπ s / L) q_i(t)
//! ```
//!
//! with `e(θ) = (cos θ, sin θ)` the chord axis and `n(θ) = (−sin θ, cos θ)` its normal.
//! The pinned–pinned shapes vanish at both ends, so the chord always joins the two joints
//! and the loop-closure kinematics stay those of the rigid mechanism. The link is axially
//! rigid, has no shear and no rotary inertia of its cross-sections, and its mass
//! `m = μ L` is spread uniformly for the elastic terms. The centroidal inertia `I` that the
//! user gives is kept exactly by the rotary correction `½ (I − m L²/12) θ̇²`.
//!
//! # Link coordinates and the link mass matrix
//!
//! In its own coordinates `p = (Px, Py, θ, q_1 … q_S)` the link has the kinetic energy
//! `T = ½ ṗᵀ M_link(θ, q) ṗ`, with, writing `A(q) = Σ a_i q_i`,
//!
//! ```text
//! M_PP  = m I₂                      M_Pθ = (m L / 2) n − A e        M_Pq_i = a_i n
//! M_θθ  = I + m L²/4 + (μ L/2)|q|²  M_θq_i = b_i                    M_q_i q_k = (μ L / 2) δ_ik
//! ```
//!
//! from the closed-form shape integrals
//!
//! ```text
//! a_i = ∫ μ φ_i ds   = μ L (1 − cos iπ) / (iπ)        (2 μ L / iπ for odd i, 0 for even i)
//! b_i = ∫ μ s φ_i ds = −μ L² cos(iπ) / (iπ)
//! ∫ μ φ_i φ_k ds      = (μ L / 2) δ_ik               (the modal mass)
//! ```
//!
//! # Forces in link coordinates
//!
//! The acceleration of a material point is
//! `r̈ = P̈ + θ̈ (s n − w e) + ẅ n − θ̇² (s e + w n) − 2 θ̇ ẇ e`. Projecting the velocity-product
//! terms on the partial velocities `(I₂, s n − w e, φ_i n)` gives the inertial forces
//! that the link equations carry on their right-hand side (`Ȧ = Σ a_i q̇_i`):
//!
//! ```text
//! f_P  = θ̇² ((m L / 2) e + A n) + 2 θ̇ Ȧ e
//! f_θ  = −2 θ̇ (μ L / 2) Σ q_i q̇_i
//! f_qi = θ̇² (μ L / 2) q_i                          (the centrifugal term)
//! ```
//!
//! to which gravity (`−g ∂/∂p ∫ μ y ds`), the modal stiffness `k_i = EI (iπ/L)⁴ L/2` and the
//! modal damping `c_i = 2 ζ ω_i (μ L / 2)` add
//!
//! ```text
//! f_P += −m g e_y,   f_θ += −g ((m L/2) cos θ − A sin θ),   f_qi += −g a_i cos θ − k_i q_i − c_i q̇_i
//! ```
//!
//! The pinned–pinned natural frequencies are `ω_i = (iπ/L)² √(EI/μ)`.

use nalgebra::{DMatrix, Matrix3, Vector2, Vector3};
use std::f64::consts::PI;

/// A link (crank, coupler or rocker) with its validated physical parameters and the
/// derived modal quantities of its assumed modes.
#[derive(Clone, Debug, PartialEq)]
pub struct Link {
    /// Chord length `L_j` between the two joints (m).
    pub length: f64,
    /// Total mass `m_j` (kg), centre of mass at mid-chord.
    pub mass: f64,
    /// Centroidal moment of inertia `I_j` (kg m²).
    pub inertia: f64,
    /// Flexural rigidity `EI_j` (N m²).
    pub flexural_rigidity: f64,
    /// Modal damping ratio `ζ` of every mode.
    pub modal_damping: f64,
    modal_stiffness: Vec<f64>,
    natural_frequencies: Vec<f64>,
    damping_coefficients: Vec<f64>,
    shape_mean: Vec<f64>,
    shape_moment: Vec<f64>,
}

/// The state of one link in its own coordinates `(P, θ, q)` and their rates.
#[derive(Clone, Copy, Debug)]
pub struct LinkMotion<'a> {
    /// First joint `P_j` (m).
    pub origin: Vector2<f64>,
    /// Velocity of the first joint `Ṗ_j` (m/s).
    pub origin_velocity: Vector2<f64>,
    /// Chord axis `e(θ_j)` (unit vector from the first joint to the second).
    pub axis: Vector2<f64>,
    /// Chord angular rate `θ̇_j` (rad/s).
    pub rate: f64,
    /// Modal coordinates `q_{j,i}` (m).
    pub modal: &'a [f64],
    /// Modal rates `q̇_{j,i}` (m/s).
    pub modal_rates: &'a [f64],
}

impl Link {
    /// Build a link with `modes` pinned–pinned assumed modes (0 = rigid).
    /// The parameters are expected to be validated already (see [`crate::model`]).
    pub fn new(
        length: f64,
        mass: f64,
        inertia: f64,
        flexural_rigidity: f64,
        modes: usize,
        modal_damping: f64,
    ) -> Self {
        let mu = mass / length;
        let modal_mass = 0.5 * mass;
        let mut link = Link {
            length,
            mass,
            inertia,
            flexural_rigidity,
            modal_damping,
            modal_stiffness: Vec::with_capacity(modes),
            natural_frequencies: Vec::with_capacity(modes),
            damping_coefficients: Vec::with_capacity(modes),
            shape_mean: Vec::with_capacity(modes),
            shape_moment: Vec::with_capacity(modes),
        };
        for i in 1..=modes {
            let ipi = i as f64 * PI;
            let wavenumber = ipi / length;
            let stiffness = flexural_rigidity * wavenumber.powi(4) * length / 2.0;
            link.modal_stiffness.push(stiffness);
            let omega = (stiffness / modal_mass).sqrt();
            link.natural_frequencies.push(omega);
            link.damping_coefficients
                .push(2.0 * modal_damping * omega * modal_mass);
            let cos_ipi = if i % 2 == 0 { 1.0 } else { -1.0 };
            link.shape_mean.push(mu * length * (1.0 - cos_ipi) / ipi);
            link.shape_moment
                .push(-mu * length * length * cos_ipi / ipi);
        }
        link
    }

    /// A rigid slider block of mass `mass`: a point mass at its pin (length 0, no
    /// rotary inertia; its angle is held by its guide).
    pub fn block(mass: f64) -> Link {
        Link::new(0.0, mass, 0.0, 1.0, 0, 0.0)
    }

    /// The same link without modes.
    pub fn rigid(&self) -> Link {
        Link::new(
            self.length,
            self.mass,
            self.inertia,
            self.flexural_rigidity,
            0,
            self.modal_damping,
        )
    }

    /// The same link with its first `modes` modes only (their damping kept), and the
    /// modes it leaves out as [`CondensedMode`]s, in order.
    pub fn split_modes(&self, modes: usize) -> (Link, Vec<CondensedMode>) {
        let mut kept = self.clone();
        let condensed = (modes..self.modes())
            .map(|i| CondensedMode {
                mode: i,
                stiffness: self.modal_stiffness[i],
                shape_mean: self.shape_mean[i],
                shape_moment: self.shape_moment[i],
                modal_mass: self.modal_mass(),
                mid_span: ((i + 1) as f64 * 0.5 * PI).sin(),
            })
            .collect();
        kept.modal_stiffness.truncate(modes);
        kept.natural_frequencies.truncate(modes);
        kept.damping_coefficients.truncate(modes);
        kept.shape_mean.truncate(modes);
        kept.shape_moment.truncate(modes);
        (kept, condensed)
    }

    /// Number of assumed modes `S` (0 for a rigid link).
    pub fn modes(&self) -> usize {
        self.modal_stiffness.len()
    }

    /// Whether the link is rigid (no modes).
    pub fn is_rigid(&self) -> bool {
        self.modes() == 0
    }

    /// Mass per unit length `μ_j = m_j / L_j` (kg/m).
    pub fn mass_per_length(&self) -> f64 {
        self.mass / self.length
    }

    /// Modal mass `∫ μ φ_i² ds = μ L / 2` (kg), the same for every mode.
    pub fn modal_mass(&self) -> f64 {
        0.5 * self.mass
    }

    /// Modal stiffness `k_i = EI (iπ/L)⁴ L / 2` (N/m) of each mode.
    pub fn modal_stiffness(&self) -> &[f64] {
        &self.modal_stiffness
    }

    /// Pinned–pinned natural frequencies `ω_i = (iπ/L)² √(EI/μ)` (rad/s).
    pub fn natural_frequencies(&self) -> &[f64] {
        &self.natural_frequencies
    }

    /// Raise the damping ratio of mode `mode` (0-based) to at least `ratio`: a damping
    /// beyond the scenario's, which no run applies by itself (the quasi-static treatment
    /// did until 2026-12-24); a run of such a model names it `"added"` in its summary and
    /// warns where it damps a vibration out ([`crate::structural::ModeMonitor`]).
    pub fn damp_mode_at_least(&mut self, mode: usize, ratio: f64) {
        let minimum = 2.0 * ratio * self.natural_frequencies[mode] * 0.5 * self.mass;
        let c = &mut self.damping_coefficients[mode];
        *c = c.max(minimum);
    }

    /// Modal damping coefficients `c_i = 2 ζ ω_i μ L / 2` (N s/m).
    pub fn modal_damping_coefficient(&self, mode: usize) -> f64 {
        self.damping_coefficients[mode]
    }

    /// Shape integrals `a_i = ∫ μ φ_i ds` (kg).
    pub fn shape_mean(&self) -> &[f64] {
        &self.shape_mean
    }

    /// Shape integrals `b_i = ∫ μ s φ_i ds` (kg m).
    pub fn shape_moment(&self) -> &[f64] {
        &self.shape_moment
    }

    /// Moment of inertia about the first joint, `I + m L²/4` (kg m²).
    pub fn inertia_about_joint(&self) -> f64 {
        self.inertia + 0.25 * self.mass * self.length * self.length
    }

    /// The part of the centroidal rotary inertia that the assumed modes of the uniform beam
    /// already represent, `Σ_i (b_i − L a_i / 2)² / (μ L / 2)` (kg m²): the even modes are
    /// rotations about the centre, and with `S → ∞` this tends to `m L²/12`. The link mass
    /// matrix is positive definite exactly when the given inertia `I` exceeds it.
    pub fn inertia_carried_by_modes(&self) -> f64 {
        self.shape_moment
            .iter()
            .zip(&self.shape_mean)
            .map(|(b, a)| (b - 0.5 * self.length * a).powi(2) / self.modal_mass())
            .sum()
    }

    /// Natural scale of each modal coordinate: the static modal deflection under the link's
    /// own weight at standard gravity, `m g₀ / k_i` (m). Used to scale tolerances.
    pub fn modal_scale(&self) -> impl Iterator<Item = f64> + '_ {
        const STANDARD_GRAVITY: f64 = 9.806_65;
        self.modal_stiffness
            .iter()
            .map(move |k| self.mass * STANDARD_GRAVITY / k)
    }

    /// Transverse deflection `w(s) = Σ sin(iπ s/L) q_i` at chord coordinate `s` (m).
    pub fn deflection(&self, s: f64, modal: &[f64]) -> f64 {
        modal
            .iter()
            .enumerate()
            .map(|(i, q)| ((i + 1) as f64 * PI * s / self.length).sin() * q)
            .sum()
    }

    fn weighted_modal_sum(weights: &[f64], values: &[f64]) -> f64 {
        weights.iter().zip(values).map(|(a, q)| a * q).sum()
    }

    /// The `(Px, Py, θ)` block of the link mass matrix at chord axis `axis`.
    pub fn rigid_block(&self, axis: Vector2<f64>, modal: &[f64]) -> Matrix3<f64> {
        let (e, n) = (axis, normal(axis));
        let a_sum = Self::weighted_modal_sum(&self.shape_mean, modal);
        let p_theta = n * (0.5 * self.mass * self.length) - e * a_sum;
        let q_norm2: f64 = modal.iter().map(|q| q * q).sum();
        Matrix3::new(
            self.mass,
            0.0,
            p_theta.x,
            0.0,
            self.mass,
            p_theta.y,
            p_theta.x,
            p_theta.y,
            self.inertia_about_joint() + self.modal_mass() * q_norm2,
        )
    }

    /// Row of the link mass matrix coupling mode `i` to `(Px, Py, θ)`: `(a_i n, b_i)`.
    pub fn modal_coupling(&self, axis: Vector2<f64>, mode: usize) -> Vector3<f64> {
        let n = normal(axis);
        let a = self.shape_mean[mode];
        Vector3::new(a * n.x, a * n.y, self.shape_moment[mode])
    }

    /// Fill the full link mass matrix `M_link` (size `3 + S`, coordinates `Px, Py, θ, q`).
    pub fn mass_matrix(&self, axis: Vector2<f64>, modal: &[f64], out: &mut DMatrix<f64>) {
        let s = self.modes();
        debug_assert_eq!(out.nrows(), 3 + s);
        out.fill(0.0);
        out.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&self.rigid_block(axis, modal));
        for i in 0..s {
            let row = self.modal_coupling(axis, i);
            for r in 0..3 {
                out[(3 + i, r)] = row[r];
                out[(r, 3 + i)] = row[r];
            }
            out[(3 + i, 3 + i)] = self.modal_mass();
        }
    }

    /// Fill the generalised forces in link coordinates: velocity-product inertial terms,
    /// gravity (`g` along −y), modal stiffness and modal damping. Size `3 + S`.
    pub fn forces(&self, motion: &LinkMotion, gravity: f64, out: &mut [f64]) {
        let (e, n) = (motion.axis, normal(motion.axis));
        let a_sum = Self::weighted_modal_sum(&self.shape_mean, motion.modal);
        let a_rate = Self::weighted_modal_sum(&self.shape_mean, motion.modal_rates);
        let w2 = motion.rate * motion.rate;
        let half_ml = 0.5 * self.mass * self.length;
        let f_p = (e * half_ml + n * a_sum) * w2 + e * (2.0 * motion.rate * a_rate);
        out[0] = f_p.x;
        out[1] = f_p.y - self.mass * gravity;
        let q_dot_q: f64 = Self::weighted_modal_sum(motion.modal, motion.modal_rates);
        out[2] = -2.0 * motion.rate * self.modal_mass() * q_dot_q
            - gravity * (half_ml * e.x - a_sum * e.y);
        for i in 0..self.modes() {
            out[3 + i] = w2 * self.modal_mass() * motion.modal[i]
                - gravity * self.shape_mean[i] * e.x
                - self.modal_stiffness[i] * motion.modal[i]
                - self.modal_damping_coefficient(i) * motion.modal_rates[i];
        }
    }

    /// Kinetic energy `½ ∫ μ |ṙ|² ds + ½ (I − m L²/12) θ̇²` (J), i.e. `½ ṗᵀ M_link ṗ`
    /// expanded with the entries of the link mass matrix.
    pub fn kinetic_energy(&self, motion: &LinkMotion) -> f64 {
        let (e, n) = (motion.axis, normal(motion.axis));
        let v = motion.origin_velocity;
        let w = motion.rate;
        let a_sum = Self::weighted_modal_sum(&self.shape_mean, motion.modal);
        let a_rate = Self::weighted_modal_sum(&self.shape_mean, motion.modal_rates);
        let b_rate = Self::weighted_modal_sum(&self.shape_moment, motion.modal_rates);
        let q2: f64 = motion.modal.iter().map(|q| q * q).sum();
        let qd2: f64 = motion.modal_rates.iter().map(|q| q * q).sum();
        let p_theta = n * (0.5 * self.mass * self.length) - e * a_sum;
        0.5 * self.mass * v.norm_squared()
            + w * v.dot(&p_theta)
            + v.dot(&n) * a_rate
            + 0.5 * (self.inertia_about_joint() + self.modal_mass() * q2) * w * w
            + w * b_rate
            + 0.5 * self.modal_mass() * qd2
    }

    /// Elastic strain energy `½ Σ k_i q_i²` (J).
    pub fn elastic_energy(&self, modal: &[f64]) -> f64 {
        0.5 * self
            .modal_stiffness
            .iter()
            .zip(modal)
            .map(|(k, q)| k * q * q)
            .sum::<f64>()
    }

    /// Gravitational energy `∫ μ g y ds = g (m P_y + (m L/2) sin θ + A cos θ)` (J).
    pub fn gravitational_energy(&self, motion: &LinkMotion, gravity: f64) -> f64 {
        let e = motion.axis;
        let a_sum = Self::weighted_modal_sum(&self.shape_mean, motion.modal);
        gravity * (self.mass * motion.origin.y + 0.5 * self.mass * self.length * e.y + a_sum * e.x)
    }

    /// Power dissipated by modal damping, `Σ c_i q̇_i²` (W).
    pub fn damping_power(&self, modal_rates: &[f64]) -> f64 {
        modal_rates
            .iter()
            .enumerate()
            .map(|(i, v)| self.modal_damping_coefficient(i) * v * v)
            .sum()
    }
}

/// A mode statically condensed out of the integrated state (`crate::structural`): its
/// inertia and its rate are dropped, so its modal equation
/// `a_i n·P̈ + b_i θ̈ + (μL/2) q̈_i = θ̇² (μL/2) q_i − g a_i cos θ − k_i q_i − c_i q̇_i`
/// becomes the static balance of its loads,
/// `q_i = −(g a_i cos θ + a_i n·P̈ + b_i θ̈)/(k_i − θ̇² μL/2)`,
/// and the mode carries nothing back into the motion (the chord's inertia is the link's
/// own, and the mode's terms in the other equations are of order `q_i`).
#[derive(Clone, Debug, PartialEq)]
pub struct CondensedMode {
    /// Mode index in its link (0-based).
    pub mode: usize,
    /// Modal stiffness `k_i` (N/m).
    pub stiffness: f64,
    /// Shape integral `a_i` (kg).
    pub shape_mean: f64,
    /// Shape integral `b_i` (kg m).
    pub shape_moment: f64,
    /// Modal mass `μL/2` (kg).
    pub modal_mass: f64,
    /// The shape at mid-span, `sin(iπ/2)`.
    pub mid_span: f64,
}

impl CondensedMode {
    /// The static modal deflection (m) with the chord along `axis`, turning at `rate`
    /// (rad/s), accelerating at `(P̈x, P̈y, θ̈)` (m/s², rad/s²), under gravity `gravity`.
    pub fn deflection(
        &self,
        axis: Vector2<f64>,
        rate: f64,
        acceleration: Vector3<f64>,
        gravity: f64,
    ) -> f64 {
        let n = normal(axis);
        let load = -self.shape_mean
            * (gravity * axis.x + n.x * acceleration.x + n.y * acceleration.y)
            - self.shape_moment * acceleration.z;
        load / (self.stiffness - rate * rate * self.modal_mass)
    }
}

/// The normal `n = e⊥` (axis turned by +90°).
pub fn normal(axis: Vector2<f64>) -> Vector2<f64> {
    Vector2::new(-axis.y, axis.x)
}

/// Chord axis `e(θ)` and normal `n(θ)`.
pub fn frame(angle: f64) -> (Vector2<f64>, Vector2<f64>) {
    let (s, c) = angle.sin_cos();
    (Vector2::new(c, s), Vector2::new(-s, c))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A condensed mode's deflection is the static balance of the link's own modal equation
    /// (`Link::forces`, the independent statement of it): with that deflection at rest
    /// (q̈ = q̇ = 0), the modal row of `M_link p̈ = f_link` holds, `a_i n·P̈ + b_i θ̈ = f_qi`,
    /// for every mode of a three-mode link in a turning, accelerating chord.
    #[test]
    fn a_condensed_mode_sits_at_the_static_balance_of_its_equation() {
        let link = Link::new(0.305, 1.2, 0.0093, 47.4e3, 3, 0.0);
        let (_, condensed) = link.split_modes(0);
        let axis = Vector2::new(0.6_f64.cos(), 0.6_f64.sin());
        let (rate, acceleration, gravity) = (40.0, Vector3::new(-3.0e3, 1.5e3, 2.0e4), 9.81);
        let q: Vec<f64> = condensed
            .iter()
            .map(|m| m.deflection(axis, rate, acceleration, gravity))
            .collect();
        let rates = [0.0; 3];
        let motion = LinkMotion {
            origin: Vector2::zeros(),
            origin_velocity: Vector2::zeros(),
            axis,
            rate,
            modal: &q,
            modal_rates: &rates,
        };
        let mut f = [0.0; 6];
        link.forces(&motion, gravity, &mut f);
        let n = normal(axis);
        for i in 0..3 {
            let inertial = link.shape_mean()[i] * n.dot(&acceleration.xy())
                + link.shape_moment()[i] * acceleration.z;
            assert!(
                (inertial - f[3 + i]).abs()
                    <= 1e-12 * link.modal_stiffness()[i] * q[i].abs().max(1e-12),
                "mode {}: {inertial} against {}",
                i + 1,
                f[3 + i]
            );
        }
        // The split keeps the first modes of the link as they were.
        let (kept, rest) = link.split_modes(1);
        assert_eq!(kept.modes(), 1);
        assert_eq!(rest.len(), 2);
        assert_eq!(kept.natural_frequencies()[0], link.natural_frequencies()[0]);
        assert_eq!(rest[1].mode, 2);
        assert_eq!(rest[1].mid_span, (1.5 * PI).sin());
    }
}
