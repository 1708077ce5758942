//! How the structural modes of the flexible links are integrated.
//!
//! The pinned–pinned modes are undamped (or lightly damped) oscillators far above the crank
//! frequency. Each mode gets one of three treatments, chosen by its frequency against the
//! run's cut-offs `f_c` (`simulation.mode_cutoff`, automatic by default) and `f_s`
//! (`simulation.condensation_cutoff`):
//!
//! - **resolved** (`f ≤ f_c`): the step is bounded so that the Radau IIA method keeps the
//!   mode's free vibration. One step of size `h` multiplies it by `|R(i h ω)| ≈ 1 − y⁶/7200`
//!   (`y = h ω`), so over a run of length `T` it keeps `exp(−T ω y⁵/7200)`; the bound
//!   `y ≤ (7200 b/(T ω))^{1/5}` (at most [`MAX_RESOLVED_STEP`]) holds the loss to the
//!   budget `b` = [`AMPLITUDE_BUDGET`]. The mode is also in the step-size error test.
//! - **quasi-static** (`f > f_c`): the mode stays in the integrated state with the
//!   scenario's damping (nothing is added) but is left out of the error test and bounds no
//!   step. Its elastic compliance carries the load as in the full model; where the steps
//!   are long against its period (`h ω ≫ 1`) the L-stable method damps its free vibration
//!   numerically (by `|R(iy)| ≈ 3/y` per step), where they are short it keeps it. That
//!   numerical damping is what [`ModeMonitor`] measures and reports.
//! - **condensed** (quasi-static and `f > f_s`): the mode leaves the integrated state
//!   ([`StructuralPlan::integrated`]); its deflection is the static balance of its loads
//!   at each output sample ([`crate::link::CondensedMode`]) and it carries nothing back
//!   into the motion (its compliance is gone: the body is rigid in that mode for the rest
//!   of the mechanism). By default only the modes of the bodies that no joint law reaches
//!   ([`unreached_bodies`]) are condensed, in runs with a joint law from the quasi-static
//!   start: only the prescribed motion's smooth loads drive them. As `f_s` rises an
//!   explicit condensation converges to the quasi-static run (tested).
//!
//! These plans apply to the runs integrated by Radau IIA (the clearance link, the contact
//! joint, the free crank). With an ideal joint at a prescribed crank every mode is a
//! linear oscillator and the exponential integrator propagates all of them exactly
//! (`simulation`, [`crate::integration::Etdrk4`]).
//!
//! [`ModeMonitor`] checks both treatments on the steps the run really took and warns where
//! the integration damped out a free vibration worth more than 1 % of the run's largest
//! current ripple `|i − i_rigid|`. A mode's free vibration at the start of a step is
//! estimated from its acceleration, `A ≈ |q̈|/ω²` (the quasi-static part has
//! `|q̈| ≈ Ω² |q| ≪ ω² |q|`), and its worth in current from the crank torque of that modal
//! acceleration, `|M_θq| |q̈| / (n Km)` (the inertial coupling of the mode to the crank, at
//! the step's configuration). Two envelopes of that worth `V_n` follow each mode over the
//! steps: `U_n = max(V_n, U_{n−1} e^{−ζωh})` decays only by the physical damping, and
//! `D_n = max(V_n, D_{n−1} e^{−ζωh} |R(i h ω)|)` by the numerical damping too. A forced
//! (quasi-static) acceleration keeps both equal; a free vibration that the integrator
//! damps faster than the physics opens a gap, and the run warns when
//! `max_n (U_n − D_n) > 1 % · max |i − i_rigid|`.

use crate::dynamics::EquationsOfMotion;
use crate::model::Model;
use crate::output::ModeRetention;
use crate::scenario::{InitialDeflection, IntegratorChoice};
use nalgebra::{DVector, Vector3};
use std::f64::consts::PI;

/// Share of a resolved mode's free-vibration amplitude that the step bound lets the
/// integrator lose over the run (half the warning threshold).
pub const AMPLITUDE_BUDGET: f64 = 0.005;

/// Largest `h ω` of a resolved mode whatever the run length (phase and dense output).
pub const MAX_RESOLVED_STEP: f64 = 0.5;

/// A damped-out free vibration worth more than this share of the run's largest current
/// ripple `|i − i_rigid|` makes the run warn.
pub const WARNING_THRESHOLD: f64 = 0.01;

/// One structural mode and its treatment.
#[derive(Clone, Debug, PartialEq)]
pub struct StructuralMode {
    /// Link index (the four-bar's 0 crank, 1 coupler, 2 rocker).
    pub link: usize,
    /// The link's name.
    pub name: String,
    /// Mode number (1-based).
    pub mode: usize,
    /// Index of the modal coordinate in the generalised coordinates `x`.
    pub coordinate: usize,
    /// Natural frequency ω (rad/s).
    pub omega: f64,
    /// Physical decay rate of its free vibration, the scenario's ζ ω (1/s).
    pub decay: f64,
    /// Decay rate the run's equations apply to it, `c/(2 m_modal)` with `c` the mode's
    /// damping coefficient (1/s): the scenario's unless a model raised it
    /// ([`crate::link::Link::damp_mode_at_least`]).
    pub applied_decay: f64,
    /// Resolved (true) or quasi-static.
    pub resolved: bool,
    /// A quasi-static mode condensed out of the integrated state (above the condensation
    /// cut-off).
    pub condensed: bool,
}

impl StructuralMode {
    /// The mode's line of `summary.numerical_damping`: its treatment, the share of a free
    /// vibration kept, the vibration damped out (in units of its largest displacement),
    /// and the damping its equations carried with where it came from.
    pub fn retention(&self, treatment: &str, retained: f64, damped: f64) -> ModeRetention {
        let added = self.has_added_damping();
        ModeRetention {
            link: self.name.clone(),
            mode: self.mode,
            frequency_hz: self.omega / (2.0 * PI),
            treatment: treatment.to_string(),
            amplitude_retained: retained,
            largest_damped_vibration: damped,
            damping_ratio: self.applied_decay / self.omega,
            damping_source: if added { "added" } else { "scenario" }.to_string(),
        }
    }

    /// Whether the run's equations damp the mode more than the scenario's ζ ω (beyond
    /// round-off).
    pub fn has_added_damping(&self) -> bool {
        self.applied_decay > self.decay * (1.0 + 1e-12) + f64::MIN_POSITIVE
    }

    /// `"coupler mode 1 (906.8 Hz)"`.
    pub fn label(&self) -> String {
        format!(
            "{} mode {} ({:.1} Hz)",
            self.name,
            self.mode,
            self.omega / (2.0 * PI)
        )
    }
}

/// The treatment of every mode of a model.
#[derive(Clone, Debug, PartialEq)]
pub struct StructuralPlan {
    /// Cut-off frequency (Hz): modes at or below it are resolved.
    pub cutoff_hz: f64,
    /// Condensation cut-off (Hz): quasi-static modes above it are condensed (infinite
    /// when none is).
    pub condensation_cutoff_hz: f64,
    /// Every mode, link by link.
    pub modes: Vec<StructuralMode>,
}

/// The automatic cut-off resolves the modes up to this multiple of the lowest one.
pub const AUTOMATIC_CUTOFF_RATIO: f64 = 3.0;

/// The automatic cut-off also resolves the modes up to this multiple of the fastest joint
/// law's own rate (`JointLaw::natural_rate`: a contact journal ringing on its Hertz spring,
/// 1.02 kHz at the baseline), the modes an impact rings. On the default contact scenario
/// that is 10.2 kHz: every reached mode but the rocker's third (20.2 kHz), whose vibration
/// the long steps damp out is worth less than 1 % of the ripple (no warning); at
/// EI = 2.37e3 every reached mode; at EI = 47.4e6 none (the first is at 28.7 kHz).
/// Measured over 100 revolutions against the full model (docs/contact-convergence.md):
/// 3 × the rate (3.06 kHz, the coupler's and the rocker's first modes) left the 99 %
/// quantile of |i| 3.1 % high, 3.5 standard errors, and warned that the impacts' ringing of
/// the coupler's second and third and the rocker's second modes was damped out (8–16 % of
/// the ripple), for 2.2 × fewer steps; 10 × keeps every statistic within 1.9 % (1.6 % at ζ = 0.02).
pub const JOINT_CUTOFF_RATIO: f64 = 10.0;

/// The automatic cut-off resolves no more modes than the step bound allows in this many
/// steps per second of simulated time (the budget of 400 000 steps that two revolutions at
/// one per second had, kept per second so that a long run resolves what a short one does).
pub const AUTOMATIC_STEP_RATE: f64 = 200_000.0;

/// [`AUTOMATIC_CUTOFF_RATIO`] × the lowest of these frequencies (rad/s), in Hz: on the
/// paper's four-bar this resolves the coupler's and the rocker's first modes, which carry
/// all but 0.2 % of the ripple the quasi-static start leaves (docs/model.md, section 7b).
pub fn resolving_cutoff_hz(omegas: &[f64]) -> f64 {
    AUTOMATIC_CUTOFF_RATIO * omegas.iter().copied().fold(f64::INFINITY, f64::min) / (2.0 * PI)
}

/// The automatic cut-off (Hz) for modes of these frequencies (rad/s) over a run of
/// `duration` seconds whose fastest joint law rings at `joint_rate` (rad/s, 0 for none):
/// the larger of two rules. [`AUTOMATIC_CUTOFF_RATIO`] × the lowest frequency, lowered past
/// the highest resolved modes until resolving the rest takes at most
/// [`AUTOMATIC_STEP_RATE`] three-stage steps per simulated second (0 when even the lowest
/// mode would take more: the nearly rigid links' modes); and [`JOINT_CUTOFF_RATIO`] × the
/// joint's rate, the modes its events ring, whose cost that rate bounds (five-stage steps
/// of at least `1.5 / (JOINT_CUTOFF_RATIO × rate)` over a short run).
pub fn automatic_cutoff_hz(omegas: &[f64], duration: f64, joint_rate: f64) -> f64 {
    let joint = JOINT_CUTOFF_RATIO * joint_rate / (2.0 * PI);
    let mut sorted: Vec<f64> = omegas.to_vec();
    sorted.sort_by(f64::total_cmp);
    let Some(&lowest) = sorted.first() else {
        return joint;
    };
    let mut cutoff = resolving_cutoff_hz(&[lowest]);
    for &omega in sorted.iter().rev() {
        let hz = omega / (2.0 * PI);
        if hz > cutoff {
            continue;
        }
        if 1.0 / resolving_step(omega, duration) <= AUTOMATIC_STEP_RATE {
            return cutoff.max(joint);
        }
        // Resolving this mode costs too much: treat it (and the ones above) quasi-statically.
        cutoff = 0.5
            * (hz
                + sorted
                    .iter()
                    .copied()
                    .filter(|&w| w < omega)
                    .fold(0.0, f64::max)
                    / (2.0 * PI));
    }
    joint
}

/// The automatic condensation of a model (`simulation.condensation_cutoff` not set): for a
/// run with a joint law from the quasi-static start, the bodies that no joint law reaches
/// ([`unreached_bodies`]), whose modes follow the prescribed motion's smooth loads and are
/// condensed at any frequency; no frequency cut-off (infinity). Other runs condense
/// nothing: every other start rings the modes it releases. Condensing a mode that a joint
/// law reaches removes its compliance from the motion, which changes the impacts: on the
/// default contact scenario, condensing the rocker's third mode alone (20.2 kHz, 20 × the
/// contact's own rate) moves the current by 1.4e-5 of its peak before the first impact and
/// by 19 % of it in the 50 ms after, where the full model's runs at rtol 1e-8 and 1e-11
/// agree to 2e-4 (docs/model.md, section 7b). The crank's three modes, which the clearance
/// at its pin leaves unreached, change the current by 5e-10 of its peak when condensed.
pub fn automatic_condensation(model: &Model) -> (f64, Vec<bool>) {
    if model.initial_deflection != InitialDeflection::QuasiStatic {
        return (f64::INFINITY, vec![false; model.links().len()]);
    }
    (f64::INFINITY, unreached_bodies(model))
}

/// The bodies whose modes no joint law reaches, at a prescribed crank: a body whose chord
/// motion does not depend on any joint law's coordinate (its frame's Jacobian columns for
/// them vanish, as the crank's do ahead of a clearance at its pin) and which carries no
/// law that loads its end sections (friction). Its modes are driven by the prescribed
/// motion's smooth loads alone (centrifugal, gravity), never by an impact. With a free
/// crank every body is reached (θ2 itself follows the joint forces).
pub fn unreached_bodies(model: &Model) -> Vec<bool> {
    let n = model.links().len();
    if model.drive.is_free() || model.joint_coordinates() == 0 {
        return vec![false; n];
    }
    let mut eom = EquationsOfMotion::new(model);
    let layout = eom.layout().clone();
    let mut x = vec![0.0; layout.len];
    let mut v = vec![0.0; layout.len];
    x[0] = model.drive.initial_angle;
    v[0] = model.drive.speed;
    if eom.solve_kinematics(&x, &v).is_err() {
        return vec![false; n];
    }
    let joints = 1..layout.kinematic();
    (0..n)
        .map(|b| {
            let loaded = model.joint_laws.iter().any(|site| {
                let (journal, bearing) = model.mechanism.joint_bodies(site.at);
                site.law.law().loads_end_sections() && (journal == Some(b) || bearing == Some(b))
            });
            !loaded
                && eom.frames()[b].jacobian[joints.clone()]
                    .iter()
                    .all(|column| *column == Vector3::zeros())
        })
        .collect()
}

/// The fastest joint law's own rate in a model (`JointLaw::natural_rate` with the mass its
/// bearing carries; rad/s, 0 without a joint law).
pub fn fastest_joint_rate(model: &Model) -> f64 {
    (0..model.joint_laws.len())
        .map(|site| {
            model.joint_laws[site]
                .law
                .law()
                .natural_rate(model.bearing_mass_at(site))
        })
        .fold(0.0, f64::max)
}

impl StructuralPlan {
    /// The plan of a model, with its cut-off or the automatic one.
    pub fn new(model: &Model) -> Self {
        let omegas: Vec<f64> = model
            .links()
            .iter()
            .flat_map(|l| l.natural_frequencies().iter().copied())
            .collect();
        let cutoff_hz = model.simulation.mode_cutoff.unwrap_or_else(|| {
            automatic_cutoff_hz(
                &omegas,
                model.simulation.duration,
                fastest_joint_rate(model),
            )
        });
        let (condensation_cutoff_hz, unreached) = match model.simulation.condensation_cutoff {
            Some(cutoff) => (cutoff, vec![false; model.links().len()]),
            None => automatic_condensation(model),
        };
        let layout_start = 1 + model.joint_coordinates();
        let mut modes = Vec::new();
        let mut coordinate = layout_start;
        for (j, (link, name)) in model.links().iter().zip(model.body_names()).enumerate() {
            let first = modes.len();
            for (i, &omega) in link.natural_frequencies().iter().enumerate() {
                // An unreached body's modes are condensed below the cut-off too: resolving
                // them would bound the step for loads that are smooth.
                let resolved = (omega / (2.0 * PI) <= cutoff_hz && !unreached[j])
                    || (model.simulation.mode_cutoff.is_none() && model.starts_mode(j, i));
                modes.push(StructuralMode {
                    link: j,
                    name: name.to_string(),
                    mode: i + 1,
                    coordinate,
                    omega,
                    decay: link.modal_damping * omega,
                    applied_decay: link.modal_damping_coefficient(i) / (2.0 * link.modal_mass()),
                    resolved,
                    condensed: !resolved
                        && (omega / (2.0 * PI) > condensation_cutoff_hz || unreached[j])
                        && !model.starts_mode(j, i),
                });
                coordinate += 1;
            }
            // A link keeps its modes up to the last one that is not condensed (the
            // frequencies rise with the mode number, so only an explicit start breaks the
            // order).
            let link_modes = &mut modes[first..];
            if let Some(last) = link_modes.iter().rposition(|m| !m.condensed) {
                for m in &mut link_modes[..last] {
                    m.condensed = false;
                }
            }
        }
        StructuralPlan {
            cutoff_hz,
            condensation_cutoff_hz,
            modes,
        }
    }

    /// Whether the plan condenses any mode.
    pub fn condenses(&self) -> bool {
        self.modes.iter().any(|m| m.condensed)
    }

    /// The model a run integrates: `model` without its condensed modes (each body keeps
    /// its modes up to the first condensed one, [`Model::condensed_modes`] holds the
    /// rest). Every integrated mode keeps the scenario's damping: nothing is added.
    pub fn integrated(&self, model: &Model) -> Model {
        let mut integrated = model.clone();
        if self.condenses() {
            integrated.condensed_modes = vec![Vec::new(); model.links().len()];
            for j in 0..model.links().len() {
                let kept = self
                    .modes
                    .iter()
                    .filter(|m| m.link == j && !m.condensed)
                    .count();
                let (link, condensed) = integrated.links()[j].split_modes(kept);
                *integrated.link_mut(j) = link;
                integrated.condensed_modes[j] = condensed;
                if let Some(start) = integrated.initial_modes.get_mut(j) {
                    start.coordinates.truncate(kept);
                    start.rates.truncate(kept);
                }
            }
        }
        integrated
    }

    /// The retention report of the integrated modes (in order) with the condensed modes
    /// put in their places: `"condensed"`, no free vibration kept (none is monitored: the
    /// automatic condensation takes only modes that the joints do not ring, see
    /// [`CONDENSATION_RATIO`] and [`unreached_bodies`]).
    pub fn with_condensed(&self, integrated: Vec<ModeRetention>) -> Vec<ModeRetention> {
        let mut integrated = integrated.into_iter();
        self.modes
            .iter()
            .filter_map(|m| {
                if m.condensed {
                    Some(m.retention("condensed", 0.0, 0.0))
                } else {
                    integrated.next()
                }
            })
            .collect()
    }

    /// The retention report of a run whose integrator propagates every mode exactly (the
    /// exponential method of the ideal joint at a prescribed crank).
    pub fn exact(&self) -> Vec<ModeRetention> {
        self.modes
            .iter()
            .map(|m| m.retention("exact", 1.0, 0.0))
            .collect()
    }

    /// Largest step that keeps every resolved mode within [`AMPLITUDE_BUDGET`] over a run
    /// of `duration` seconds on `integrator` (infinity when none is resolved).
    pub fn step_bound(&self, duration: f64, five_stages: bool) -> f64 {
        self.modes
            .iter()
            .filter(|m| m.resolved)
            .map(|m| {
                if five_stages {
                    resolving_step9(m.omega, duration)
                } else {
                    resolving_step(m.omega, duration)
                }
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// Whether a run integrated by Radau IIA takes its five-stage method: `radau9`, or
    /// `auto` with a resolved mode (its step bound is several times longer on five
    /// stages); `radau` and runs without a resolved mode take three.
    pub fn five_stages(&self, integrator: IntegratorChoice) -> bool {
        match integrator {
            IntegratorChoice::Radau9 => true,
            IntegratorChoice::Radau => false,
            IntegratorChoice::Auto => self.modes.iter().any(|m| m.resolved),
        }
    }

    /// The resolved mode that sets [`Self::step_bound`], if any.
    pub fn limiting_mode(&self, duration: f64) -> Option<&StructuralMode> {
        self.modes.iter().filter(|m| m.resolved).min_by(|a, b| {
            resolving_step(a.omega, duration).total_cmp(&resolving_step(b.omega, duration))
        })
    }

    /// Error-test weights of a state `X` whose generalised coordinate `k` sits at
    /// `k + position_offset` and its rate at `k + rate_offset`: 0 for the quasi-static
    /// modes, 1 elsewhere.
    pub fn error_weights(
        &self,
        dimension: usize,
        position_offset: isize,
        rate_offset: isize,
    ) -> DVector<f64> {
        let mut w = DVector::from_element(dimension, 1.0);
        for m in self.modes.iter().filter(|m| !m.resolved) {
            w[(m.coordinate as isize + position_offset) as usize] = 0.0;
            w[(m.coordinate as isize + rate_offset) as usize] = 0.0;
        }
        w
    }
}

/// Step that keeps a free vibration at `omega` within [`AMPLITUDE_BUDGET`] over `duration`:
/// `h = min((7200 b/(T ω))^{1/5}, y_max)/ω` (s).
pub fn resolving_step(omega: f64, duration: f64) -> f64 {
    let y = (7200.0 * AMPLITUDE_BUDGET / (duration * omega)).powf(0.2);
    y.min(MAX_RESOLVED_STEP) / omega
}

/// Largest `h ω` of a resolved mode on the five-stage method: the degree-5 polynomial
/// through a step's six points interpolates a free vibration within
/// `max|s Π(s − c_i)| (hω)⁶/6! ≈ 1.5e-6 (hω)⁶` of its amplitude inside the step (1.7e-5 at
/// 1.5). A cap of 2 saves 8 % of the steps of the clearance link at 1 rev/s, whose
/// amplitude bound then takes over at 1.63.
pub const MAX_RESOLVED_STEP9: f64 = 1.5;

/// [`resolving_step`] for the five-stage method, whose step keeps `1 − C y¹⁰` of a free
/// vibration, `C = 4! 5!/(9! 10!)`: `h = min((b/(C T ω))^{1/9}, 1.5)/ω` (s).
pub fn resolving_step9(omega: f64, duration: f64) -> f64 {
    const C: f64 = 24.0 * 120.0 / (362_880.0 * 3_628_800.0);
    let y = (AMPLITUDE_BUDGET / (C * duration * omega)).powf(1.0 / 9.0);
    y.min(MAX_RESOLVED_STEP9) / omega
}

/// Watches the modes over the accepted steps of a run (see the module docs).
pub struct ModeMonitor {
    modes: Vec<StructuralMode>,
    /// Π |R(i h ω)|² per mode, and the powers of 1e-300 taken out of it to stay normal.
    retained_squared: Vec<f64>,
    retained_exponent: Vec<f64>,
    /// Physical damping rate ζω per mode, the scenario's (1/s).
    decay: Vec<f64>,
    /// Damping rate the run's equations apply per mode (1/s): the scenario's, or more where
    /// a model raised it.
    applied_decay: Vec<f64>,
    /// Envelopes of the free vibration's worth in current, without and with the numerical
    /// damping (A).
    undamped: Vec<f64>,
    damped: Vec<f64>,
    /// Largest gap between them (A), and the same in modal displacement (m).
    lost_current: Vec<f64>,
    lost_displacement: Vec<f64>,
    /// Largest |q| per mode (m).
    largest_displacement: Vec<f64>,
    /// The run's duration (s) and step limit, for the cost of resolving a mode.
    duration: f64,
    max_steps: usize,
    /// The integrator's `|R(iy)|²`.
    amplification_squared: fn(f64) -> f64,
    /// Whether resolving a mode would run on the five-stage method (the cost of the
    /// advice to resolve it).
    advice_five_stages: bool,
}

impl ModeMonitor {
    /// A monitor for a plan, over a run of `duration` seconds limited to `max_steps`
    /// steps.
    pub fn new(
        plan: &StructuralPlan,
        duration: f64,
        max_steps: usize,
        amplification_squared: fn(f64) -> f64,
        advice_five_stages: bool,
    ) -> Self {
        let n = plan.modes.len();
        ModeMonitor {
            modes: plan.modes.clone(),
            retained_squared: vec![1.0; n],
            retained_exponent: vec![0.0; n],
            decay: plan.modes.iter().map(|m| m.decay).collect(),
            applied_decay: plan.modes.iter().map(|m| m.applied_decay).collect(),
            undamped: vec![0.0; n],
            damped: vec![0.0; n],
            lost_current: vec![0.0; n],
            lost_displacement: vec![0.0; n],
            largest_displacement: vec![0.0; n],
            duration,
            max_steps,
            amplification_squared,
            advice_five_stages,
        }
    }

    /// Record an accepted step of size `h` that started with modal coordinates and
    /// accelerations given by `coordinate(k)` and `acceleration(k)` (generalised index k);
    /// `current(k)` is the motor current per unit acceleration of coordinate k (A s²/m).
    pub fn step(
        &mut self,
        h: f64,
        coordinate: impl Fn(usize) -> f64,
        acceleration: impl Fn(usize) -> f64,
        current: impl Fn(usize) -> f64,
    ) {
        for (k, m) in self.modes.iter().enumerate() {
            let amplification_squared = (self.amplification_squared)(h * m.omega);
            // Products, not logarithms (this runs every step): renormalised below 1e-300,
            // and no longer tracked once the retained amplitude is 0 in f64.
            if self.retained_exponent[k] < 3.0 {
                self.retained_squared[k] *= amplification_squared;
                if self.retained_squared[k] < 1e-300 {
                    self.retained_squared[k] *= 1e300;
                    self.retained_exponent[k] += 1.0;
                }
            }
            let accel = acceleration(m.coordinate).abs();
            let worth = accel * current(m.coordinate).abs();
            // The reference envelope decays by the scenario's damping, the other by the
            // damping the equations apply and the step's numerical damping: any damping
            // beyond the scenario's opens the gap, whatever the step.
            let decay = |rate: f64| if rate > 0.0 { (-rate * h).exp() } else { 1.0 };
            self.undamped[k] = worth.max(self.undamped[k] * decay(self.decay[k]));
            self.damped[k] = worth
                .max(self.damped[k] * decay(self.applied_decay[k]) * amplification_squared.sqrt());
            let gap = self.undamped[k] - self.damped[k];
            if gap > self.lost_current[k] {
                self.lost_current[k] = gap;
                // The same in modal displacement: gap / (current per acceleration) / ω².
                let per_accel = current(m.coordinate).abs();
                if per_accel > 0.0 {
                    self.lost_displacement[k] = gap / per_accel / (m.omega * m.omega);
                }
            }
            self.largest_displacement[k] =
                self.largest_displacement[k].max(coordinate(m.coordinate).abs());
        }
    }

    /// What resolving a mode of frequency `omega` would cost over this run: its step bound
    /// ([`resolving_step`], or [`resolving_step9`] where a run that resolves a mode takes
    /// five stages) alone takes `T / h` steps, and a run needing more than
    /// `simulation.max_steps` would stop on it.
    fn resolving_cost(&self, omega: f64) -> String {
        let step = if self.advice_five_stages {
            resolving_step9(omega, self.duration)
        } else {
            resolving_step(omega, self.duration)
        };
        let steps = self.duration / step;
        if steps > self.max_steps as f64 {
            format!(
                " (its step bound alone takes about {steps:.1e} steps over this run, more \
                 than simulation.max_steps = {}: raise that too, or run fewer revolutions)",
                self.max_steps
            )
        } else {
            format!(" (its step bound takes about {steps:.1e} steps over this run)")
        }
    }

    /// Per-mode retention of the integrated modes and the warnings of a run whose largest
    /// current ripple `|i − i_rigid|` is `ripple` (A).
    pub fn finish(self, ripple: f64) -> (Vec<ModeRetention>, Vec<String>) {
        let mut warnings = Vec::new();
        let mut retention = Vec::new();
        for (k, m) in self.modes.iter().enumerate() {
            let retained = if self.retained_exponent[k] > 0.0 {
                0.0
            } else {
                self.retained_squared[k].sqrt()
            };
            let lost = self.lost_current[k];
            let hz = m.omega / (2.0 * PI);
            if lost > WARNING_THRESHOLD * ripple {
                let share = 100.0 * lost / ripple;
                warnings.push(if m.has_added_damping() {
                    format!(
                        "{}: its equations carry a damping ratio of {:.3e} where the scenario \
                         gives {:.3e}, and the vibration that removed is worth about \
                         {lost:.2e} A of current ({share:.0} % of the largest ripple \
                         |i − i_rigid|)",
                        m.label(),
                        m.applied_decay / m.omega,
                        m.decay / m.omega
                    )
                } else if m.resolved {
                    format!(
                        "{}: the integrator kept {:.1} % of its free vibration, and the loss is \
                         worth about {lost:.2e} A of current ({share:.0} % of the largest ripple \
                         |i − i_rigid|); lower simulation.max_step",
                        m.label(),
                        100.0 * retained
                    )
                } else {
                    format!(
                        "{}: treated quasi-statically, and a free vibration worth about \
                         {lost:.2e} A of current ({share:.0} % of the largest ripple |i − i_rigid|) \
                         was damped out; set simulation.mode_cutoff ≥ {:.0} (Hz) to resolve it{}",
                        m.label(),
                        hz.ceil(),
                        self.resolving_cost(m.omega)
                    )
                });
            }
            let largest = self.largest_displacement[k];
            let removed = if largest > 0.0 {
                self.lost_displacement[k] / largest
            } else {
                0.0
            };
            let treatment = if m.resolved {
                "resolved"
            } else {
                "quasi-static"
            };
            retention.push(m.retention(treatment, retained, removed));
        }
        (retention, warnings)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integration::oscillation_amplification_squared;
    use crate::scenario::{JointKind, Scenario};

    /// No joint law reaches the crank ahead of the clearance at its pin at a prescribed
    /// crank; friction at the pin reaches it through its end section, and a free crank
    /// (θ2 follows the joint forces) reaches every body. The clearance link at the pin
    /// leaves the crank alone too; the ideal mechanism has no joint coordinate, and the
    /// rule does not apply.
    #[test]
    fn unreached_bodies_are_those_no_joint_law_moves() {
        use crate::scenario::DriveMode;
        let bodies = |s: &Scenario| unreached_bodies(&Model::new(s).unwrap());
        let mut s = Scenario::default();
        assert_eq!(bodies(&s), [false; 3]);
        s.joint.model = JointKind::Contact;
        assert_eq!(bodies(&s), [true, false, false]);
        let mut friction = s.clone();
        friction.joint.friction = 0.1;
        assert_eq!(bodies(&friction), [false; 3]);
        let mut free = s.clone();
        free.drive.mode = DriveMode::Voltage;
        assert_eq!(bodies(&free), [false; 3]);
        s.joint.model = JointKind::ClearanceLink;
        assert_eq!(bodies(&s), [true, false, false]);
    }

    fn plan(cycles: f64, cutoff: Option<f64>) -> StructuralPlan {
        let mut s = Scenario::default();
        s.simulation.cycles = cycles;
        s.simulation.mode_cutoff = cutoff;
        StructuralPlan::new(&Model::new(&s).unwrap())
    }

    /// The cost of resolving a mode is its step bound's `T / h`, and the warning asks for
    /// more steps where that exceeds the run's limit: the coupler's first mode over 2 s
    /// (3.6e4 steps) and over 100 s (3.9e6, above the limit of 2e6).
    #[test]
    fn resolving_cost_is_the_step_bound_over_the_run() {
        let omega = 2.0 * PI * 906.8;
        for (duration, raise) in [(2.0, false), (100.0, true)] {
            let monitor = ModeMonitor::new(
                &plan(duration, None),
                duration,
                2_000_000,
                oscillation_amplification_squared,
                false,
            );
            let text = monitor.resolving_cost(omega);
            let y = (7200.0 * AMPLITUDE_BUDGET / (duration * omega)).powf(0.2);
            let expected = format!("about {:.1e} steps", duration * omega / y);
            assert!(text.contains(&expected), "{text} ({expected})");
            assert_eq!(text.contains("raise that too"), raise, "{text}");
        }
    }

    /// Two revolutions of the baseline: 3 × 906.8 Hz resolves the coupler's and the
    /// rocker's first modes (906.8 and 2246.9 Hz, 1.1e5 steps); the budget is per second of
    /// simulated time, so 100 revolutions resolve the same two (1.2e5 three-stage steps a
    /// second). The nearly rigid links' modes (from 28.7 kHz) would take more than the
    /// budget: none is resolved.
    #[test]
    fn automatic_cutoff_resolves_what_the_budget_allows() {
        let short = plan(2.0, None);
        assert!(
            (short.cutoff_hz - 3.0 * 906.8).abs() < 1.0,
            "{}",
            short.cutoff_hz
        );
        let resolved: Vec<String> = short
            .modes
            .iter()
            .filter(|m| m.resolved)
            .map(StructuralMode::label)
            .collect();
        assert_eq!(
            resolved,
            ["coupler mode 1 (906.8 Hz)", "rocker mode 1 (2246.9 Hz)"]
        );
        let bound = short.step_bound(2.0, false);
        assert_eq!(short.limiting_mode(2.0).unwrap().link, 2);
        assert!(1.0 / bound <= AUTOMATIC_STEP_RATE);
        let long = plan(100.0, None);
        assert_eq!(long.cutoff_hz, short.cutoff_hz);
        let resolved_long: Vec<String> = long
            .modes
            .iter()
            .filter(|m| m.resolved)
            .map(StructuralMode::label)
            .collect();
        assert_eq!(resolved_long, resolved);
        assert!(1.0 / long.step_bound(100.0, false) <= AUTOMATIC_STEP_RATE);
        let mut stiff = Scenario::default();
        for link in [
            &mut stiff.links.crank,
            &mut stiff.links.coupler,
            &mut stiff.links.rocker,
        ] {
            link.flexural_rigidity = 47.4e6;
        }
        let stiff = StructuralPlan::new(&Model::new(&stiff).unwrap());
        assert!(stiff.modes.iter().all(|m| !m.resolved), "{stiff:?}");
    }

    /// A contact joint's own rate raises the cut-off to 10 × 1.02 kHz, the modes its impacts
    /// ring: at EI = 2.37e3 every reached mode (3 × the lowest mode, 609 Hz, would leave the
    /// coupler's second and third and the rocker's second and third quasi-static). The
    /// crank's modes, which the clearance at its pin leaves unreached, are condensed, even
    /// those below the cut-off (1427 and 5708 Hz). At EI = 47.4e6 no mode is below it.
    #[test]
    fn a_contact_raises_the_cutoff_to_the_modes_its_impacts_ring() {
        let contact = |ei: f64| {
            let mut s = Scenario::default();
            s.joint.model = JointKind::Contact;
            for link in [
                &mut s.links.crank,
                &mut s.links.coupler,
                &mut s.links.rocker,
            ] {
                link.flexural_rigidity = ei;
            }
            let model = Model::new(&s).unwrap();
            (StructuralPlan::new(&model), fastest_joint_rate(&model))
        };
        let (flexible, rate) = contact(2.37e3);
        let expected = JOINT_CUTOFF_RATIO * rate / (2.0 * PI);
        assert!((expected - 10_249.0).abs() < 1.0, "{expected}");
        assert_eq!(flexible.cutoff_hz, expected);
        let treated = |plan: &StructuralPlan, f: fn(&StructuralMode) -> bool| -> Vec<String> {
            plan.modes
                .iter()
                .filter(|m| f(m))
                .map(StructuralMode::label)
                .collect()
        };
        assert_eq!(
            treated(&flexible, |m| m.resolved),
            [
                "coupler mode 1 (202.8 Hz)",
                "coupler mode 2 (811.1 Hz)",
                "coupler mode 3 (1824.9 Hz)",
                "rocker mode 1 (502.4 Hz)",
                "rocker mode 2 (2009.7 Hz)",
                "rocker mode 3 (4521.8 Hz)"
            ]
        );
        assert_eq!(
            treated(&flexible, |m| m.condensed),
            [
                "crank mode 1 (1426.9 Hz)",
                "crank mode 2 (5707.7 Hz)",
                "crank mode 3 (12842.3 Hz)"
            ]
        );
        let (stiff, _) = contact(47.4e6);
        assert!(stiff.modes.iter().all(|m| !m.resolved));
    }

    /// The resolving step keeps exactly the budget: T ω y⁵/7200 = b, and y ≤ 0.5.
    #[test]
    fn resolving_step_spends_the_amplitude_budget() {
        let (omega, duration) = (5697.0, 2.0);
        let y = resolving_step(omega, duration) * omega;
        let loss = duration * omega * y.powi(5) / 7200.0;
        assert!((loss - AMPLITUDE_BUDGET).abs() < 1e-12, "{loss}");
        assert_eq!(resolving_step(10.0, 1.0) * 10.0, MAX_RESOLVED_STEP);
    }

    /// Quasi-static modes leave the error test at their position and their rate, and keep
    /// the scenario's damping, as the resolved ones do: the integrated model adds none, and
    /// the summary's line says so.
    #[test]
    fn quasi_static_modes_are_weighted_out_and_keep_the_scenarios_damping() {
        let p = plan(2.0, Some(1000.0));
        // Prescribed crank: X = (y, ẏ) with y = x[1..] (9 modes), offsets -1 and 8.
        let w = p.error_weights(18, -1, 8);
        for m in &p.modes {
            let expected = if m.resolved { 1.0 } else { 0.0 };
            assert_eq!(w[m.coordinate - 1], expected);
            assert_eq!(w[m.coordinate + 8], expected);
        }
        for zeta in [0.0, 0.02] {
            let mut s = Scenario::default();
            s.simulation.mode_cutoff = Some(1000.0);
            s.links.coupler.modal_damping = zeta;
            let model = Model::new(&s).unwrap();
            let integrated = p.integrated(&model);
            let applied = StructuralPlan::new(&integrated);
            for m in &applied.modes {
                let link = &integrated.links()[m.link];
                let c = link.modal_damping_coefficient(m.mode - 1);
                let ratio = c / (2.0 * m.omega * link.modal_mass());
                let expected = if m.name == "coupler" { zeta } else { 0.0 };
                assert!(
                    (ratio - expected).abs() < 1e-15,
                    "{}: ζ = {ratio}",
                    m.label()
                );
                let line = m.retention("quasi-static", 1.0, 0.0);
                assert!((line.damping_ratio - expected).abs() < 1e-15);
                assert_eq!(line.damping_source, "scenario");
            }
        }
        // A model that raises a mode's damping shows it as added.
        let mut model = Model::new(&Scenario::default()).unwrap();
        model.link_mut(1).damp_mode_at_least(0, 0.1);
        let raised = StructuralPlan::new(&model);
        let line = raised.modes[3].retention("quasi-static", 1.0, 0.0);
        assert_eq!(raised.modes[3].label(), "coupler mode 1 (906.8 Hz)");
        assert!((line.damping_ratio - 0.1).abs() < 1e-12);
        assert_eq!(line.damping_source, "added");
    }
}
