//! The joint with clearance (the four-bar's crank–coupler joint A by default).
//!
//! The joint sets the eccentricity `ε = B − A` between the crank's pin centre A and the
//! coupler's bearing centre B, the joint coordinates it adds to the generalised
//! coordinates, and the generalised forces it applies.
//!
//! - **Ideal** revolute joint: `ε = 0`, no coordinates.
//! - **Clearance link** (after Earles and Wu): pin and bearing stay in contact, so
//!   `ε = c e(α2)` with the radial clearance `c` fixed and `α2` a generalised coordinate.
//!   The massless link transmits force only along itself; its dissipation is
//!   `D = ½ C_α (α̇2 − θ̇2)²` (relative to the crank that carries the pin), giving the
//!   generalised forces `Q_α = −C_α (α̇2 − θ̇2)` and `Q_θ2 = +C_α (α̇2 − θ̇2)`:
//!
//!   ```text
//!   ε̇ = c α̇2 n(α2),     ε̈ = c α̈2 n(α2) − c α̇2² e(α2)
//!   ```
//!
//! - **Contact** (free flight, impact and contact, after Flores, Ambrósio and Lankarani):
//!   `ε = (εx, εy)` has two free coordinates. With journal radius `R_j` and bearing radius
//!   `R_b = R_j + c` the penetration is `δ = |ε| − c`; for `δ > 0` a normal force `F_n`
//!   acts along `u = ε/|ε|`, on the coupler as `−F_n u` and on the crank as `+F_n u`:
//!
//!   ```text
//!   F_n = max(0, K δ^{3/2} (1 + D δ̇/δ̇⁻)),   δ̇ = u·ε̇,
//!   K = 4 / (3 (σ_i + σ_j)) · √(R_j R_b / (R_b − R_j)),   σ = (1 − ν²)/E
//!   D = 3 (1 − c_e²)/4 (Lankarani–Nikravesh), 8 (1 − c_e)/(5 c_e) (Flores),
//!       3 (1 − c_e)/2 (Hunt–Crossley)
//!   ```
//!
//!   `δ̇⁻` is the approach speed when the contact began (held for the whole contact, and
//!   at least `c |ω|` so that a contact that starts at rest is not given unbounded
//!   damping). The clamp at zero keeps the contact from pulling. Friction acts along the
//!   tangent `t = u⊥` against the sliding speed of the surfaces at the contact point,
//!   `v_t = t·ε̇ − R_b ω_b + R_j θ̇2` (ω_b the rate of the coupler's end section at B):
//!   `F_t = −μ c_d(v_t) F_n sign(v_t)`, with Ambrósio's dynamic correction
//!   `c_d = 0` below `v0`, `1` above `v1` and a cubic smoothstep between.
use crate::kinematics::Eccentricity;
use crate::link::frame;

/// The clearance-link model of a worn joint.
#[derive(Clone, Debug, PartialEq)]
pub struct ClearanceLink {
    /// Radial clearance `c = r2` (m): the length of the clearance link.
    pub clearance: f64,
    /// Damping of the link's swing relative to the crank `C_α` (N m s).
    pub damping: f64,
    /// Given `α2(0)` (rad); by default the stable quasi-static root.
    pub initial_angle: Option<f64>,
    /// Given `α̇2(0)` (rad/s); by default the crank rate.
    pub initial_rate: Option<f64>,
}

/// The continuous contact-force law of a journal bearing with clearance.
#[derive(Clone, Debug, PartialEq)]
pub struct ContactJoint {
    /// Radial clearance `c = R_b − R_j` (m).
    pub clearance: f64,
    /// Journal (pin) radius `R_j` (m).
    pub journal_radius: f64,
    /// Generalised Hertz stiffness `K` (N/m^1.5).
    pub stiffness: f64,
    /// Hysteresis damping factor `D` of the chosen law.
    pub hysteresis: f64,
    /// Coefficient of restitution `c_e`.
    pub restitution: f64,
    /// Friction coefficient `μ`.
    pub friction: f64,
    /// Sliding speed below which friction vanishes, `v0` (m/s).
    pub friction_v0: f64,
    /// Sliding speed above which friction is fully developed, `v1` (m/s).
    pub friction_v1: f64,
    /// Smallest approach speed used for `δ̇⁻` (m/s).
    pub min_approach_speed: f64,
    /// Start the journal pressed against the bearing along the joint force (else centred).
    pub start_in_contact: bool,
}

/// Whether the journal is in a contact, and the approach speed when it began.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactState {
    /// In contact (between an onset and a separation event).
    pub active: bool,
    /// `δ̇⁻` of the present contact (m/s).
    pub approach_speed: f64,
}

impl ContactJoint {
    /// Generalised Hertz stiffness for journal radius `rj`, clearance `c`, and one material
    /// (Young's modulus `e`, Poisson ratio `nu`) for pin and bearing.
    pub fn hertz_stiffness(rj: f64, c: f64, e: f64, nu: f64) -> f64 {
        let sigma = (1.0 - nu * nu) / e;
        let rb = rj + c;
        4.0 / (3.0 * 2.0 * sigma) * (rj * rb / (rb - rj)).sqrt()
    }

    /// The journal's own rate on the contact (rad/s): the linearised Hertz spring at 1 % of
    /// the clearance's penetration, `sqrt(1.5 K sqrt(0.01 c) / m)`, carrying the coupler's
    /// mass `m`.
    pub fn natural_rate(&self, coupler_mass: f64) -> f64 {
        (1.5 * self.stiffness * (0.01 * self.clearance).sqrt() / coupler_mass).sqrt()
    }

    /// Elastic (Hertz) part of the normal force `K δ^{3/2}` (N; 0 out of contact).
    pub fn elastic_force(&self, penetration: f64) -> f64 {
        if penetration <= 0.0 {
            0.0
        } else {
            self.stiffness * penetration * penetration.sqrt()
        }
    }

    /// Normal force `F_n(δ, δ̇)` during a contact with approach speed `approach` (N).
    pub fn normal_force(&self, penetration: f64, rate: f64, approach: f64) -> f64 {
        let elastic = self.elastic_force(penetration);
        (elastic * (1.0 + self.hysteresis * rate / approach)).max(0.0)
    }

    /// Elastic contact energy `2/5 K δ^{5/2}` (J).
    pub fn contact_energy(&self, penetration: f64) -> f64 {
        if penetration <= 0.0 {
            0.0
        } else {
            0.4 * self.stiffness * penetration * penetration * penetration.sqrt()
        }
    }

    /// Ambrósio's dynamic friction correction `c_d(v)`.
    pub fn friction_correction(&self, sliding: f64) -> f64 {
        let v = sliding.abs();
        if v <= self.friction_v0 {
            0.0
        } else if v >= self.friction_v1 {
            1.0
        } else {
            let x = (v - self.friction_v0) / (self.friction_v1 - self.friction_v0);
            x * x * (3.0 - 2.0 * x)
        }
    }

    /// Friction force along the tangent for sliding speed `sliding` and normal force `normal` (N).
    pub fn friction_force(&self, sliding: f64, normal: f64) -> f64 {
        -self.friction * self.friction_correction(sliding) * normal * sliding.signum()
    }
}

/// Model of joint A.
#[derive(Clone, Debug, PartialEq)]
pub enum JointModel {
    /// Ideal revolute joint: `ε = 0`.
    Ideal,
    /// Constant-contact clearance link with the angle `α2` as coordinate.
    ClearanceLink(ClearanceLink),
    /// Journal-bearing contact with the eccentricity `ε` as coordinates.
    Contact(ContactJoint),
}

impl JointModel {
    /// Number of generalised coordinates the joint adds.
    pub fn coordinates(&self) -> usize {
        match self {
            JointModel::Ideal => 0,
            JointModel::ClearanceLink(_) => 1,
            JointModel::Contact(_) => 2,
        }
    }

    /// Largest `|ε|` the joint allows (m): how far B may be from A.
    pub fn max_eccentricity(&self) -> f64 {
        match self {
            JointModel::Ideal => 0.0,
            JointModel::ClearanceLink(c) => c.clearance,
            // The journal may go a few penetrations past the clearance.
            JointModel::Contact(c) => 1.1 * c.clearance,
        }
    }

    /// Eccentricity, its Jacobian and convective acceleration for joint coordinates
    /// `coords` and their rates `rates`.
    pub fn eccentricity(&self, coords: &[f64], rates: &[f64]) -> Eccentricity {
        match self {
            JointModel::Ideal => Eccentricity::default(),
            JointModel::ClearanceLink(link) => {
                let (e, n) = frame(coords[0]);
                let c = link.clearance;
                Eccentricity {
                    offset: e * c,
                    jacobian: [n * c, Default::default()],
                    convective: -e * (c * rates[0] * rates[0]),
                }
            }
            JointModel::Contact(_) => Eccentricity {
                offset: nalgebra::Vector2::new(coords[0], coords[1]),
                jacobian: [nalgebra::Vector2::x(), nalgebra::Vector2::y()],
                convective: nalgebra::Vector2::zeros(),
            },
        }
    }
}

/// What the joint does at one instant (zero for the ideal joint).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct JointLoad {
    /// Penetration `δ = |ε| − c` (m; negative in free flight). Contact model only.
    pub penetration: f64,
    /// Normal contact force `F_n` (N).
    pub normal_force: f64,
    /// Friction force along the tangent `F_t` (N).
    pub friction_force: f64,
    /// Sliding speed `v_t` at the contact point (m/s).
    pub sliding_speed: f64,
    /// Power dissipated in the joint: link damping, contact hysteresis, friction (W).
    pub dissipation: f64,
    /// Elastic contact energy (J).
    pub potential: f64,
    /// Moment of the joint forces on the bearing's body (the four-bar's coupler) about the
    /// bearing centre (N m): the friction force acts at the contact point, `R_b` from it.
    pub coupler_moment: f64,
    /// Moment of the joint forces on the journal's body about the journal centre (N m):
    /// the friction force at `R_j`.
    pub journal_moment: f64,
}
