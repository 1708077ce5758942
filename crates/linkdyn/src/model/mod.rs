//! The validated, immutable model of a run.
//!
//! [`Model::new`] checks a [`Scenario`] once — every number finite and in range, the
//! links' mass matrices positive definite, the mechanism able to assemble at every crank
//! angle the run visits — and builds the link bodies, the motor and the loop geometry.
//! Inside the library a `Model` is trusted: no solver re-checks its parameters.

use crate::control::{PiController, VoltageProfile};
use crate::drive::Motor;
use crate::joint::JointModel;
use crate::kinematics::KinematicsError;
use crate::link::{CondensedMode, Link};
use crate::mechanism::{Mechanism, Template};
use crate::scenario::{
    DriveMode, DriveSpec, DriveStart, InitialDeflection, InitialSpec, IntegratorChoice, LinkSpec,
    MechanismType, ModalStart, Scenario, VoltageSpec,
};
use std::f64::consts::PI;

pub mod description;
mod joints;
mod templates;
pub use joints::{JointSite, MAX_CLEARANCE_JOINTS, MAX_CONTACT_RATE_RATIO, MIN_CLEARANCE_RATIO};

pub(crate) use crate::error::{check, invalid};
pub use crate::error::{show, ModelError};
pub(crate) use crate::schema::checked;
pub use crate::schema::MAX_MODES;

fn finite(key: &str, value: f64) -> Result<f64, ModelError> {
    check(key, value, true, "")
}

/// Largest number of output samples of a run (each holds about 50 columns).
pub const MAX_SAMPLES: f64 = 1e7;

/// The most revolutions a run may make: each is a point of the Poincaré section (all the
/// outputs, about 300 bytes), so 1e6 of them hold 300 MB. A free crank records no more.
pub const MAX_REVOLUTIONS: f64 = 1e6;

/// Smallest non-zero |crank speed| (rad/s).
pub const MIN_SPEED: f64 = 1e-6;

pub use crate::schema::MAX_ANGLE;

/// The time span and the integrator settings of a run.
#[derive(Clone, Debug, PartialEq)]
pub struct SimulationSettings {
    /// Simulated time span `T` (s).
    pub duration: f64,
    /// Output sampling interval (s).
    pub output_step: f64,
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance in units of each state's natural scale.
    pub atol: f64,
    /// Largest integration step the user asks for (s).
    pub max_step: Option<f64>,
    /// Modes above this frequency are quasi-static (Hz); automatic when `None`.
    pub mode_cutoff: Option<f64>,
    /// Quasi-static modes above this frequency are condensed (Hz); automatic when `None`.
    pub condensation_cutoff: Option<f64>,
    /// Largest number of integrator steps.
    pub max_steps: usize,
    /// Which integrator the run uses.
    pub integrator: IntegratorChoice,
    /// Evaluate the outputs on a second thread (`simulation.output_thread`).
    pub output_thread: bool,
    /// Crank angle of the Poincaré section (rad).
    pub poincare_angle: f64,
    /// Section crossings before this index are transient (revolutions).
    pub discard_cycles: f64,
    /// Time from which a wearing contact's wear is tallied (s): 0 (the whole run) unless
    /// a caller measures the wear after a start-up ([`crate::simulation::RunOptions`]).
    pub wear_from: f64,
}

/// The drive of the crank.
#[derive(Clone, Debug, PartialEq)]
pub struct Drive {
    /// Drive mode.
    pub mode: DriveMode,
    /// Crank speed `ω`, or the controller's reference (rad/s).
    pub speed: f64,
    /// Crank angle at t = 0, `θ2(0)` (rad).
    pub initial_angle: f64,
    /// PI speed controller (closed-loop mode).
    pub controller: PiController,
    /// Supply voltage (voltage mode).
    pub voltage: VoltageProfile,
    /// Start of a free crank.
    pub start: DriveStart,
}

impl Drive {
    /// Whether the crank is free (closed-loop or voltage mode).
    pub fn is_free(&self) -> bool {
        self.mode != DriveMode::ConstantSpeed
    }
}

impl Drive {
    /// Prescribed crank angle `θ2(t) = θ2(0) + ω t`.
    pub fn crank_angle(&self, t: f64) -> f64 {
        self.initial_angle + self.speed * t
    }
}

/// A validated model: mechanism, links, motor, drive and run settings.
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    /// Bodies, joints, their masses and elasticity, and the assembly branch.
    pub mechanism: Mechanism,
    /// Gravitational acceleration along −y, `g` (m/s²).
    pub gravity: f64,
    /// The joints' laws: first the one `joint.*` models (ideal when there is no
    /// clearance; the four-bar's A by default), then those of `[clearances.<joint>]`.
    pub joint_laws: Vec<JointSite>,
    /// DC motor and gearbox.
    pub motor: Motor,
    /// Crank drive.
    pub drive: Drive,
    /// Initial elastic state.
    pub initial_deflection: InitialDeflection,
    /// With [`InitialDeflection::Explicit`]: each body's modal coordinates and rates at
    /// t = 0 (one of each per mode; empty for a rigid body). Empty lists otherwise.
    pub initial_modes: Vec<ModalStart>,
    /// Time span and tolerances.
    pub simulation: SimulationSettings,
    /// The modes statically condensed out of each body, in order after the body's own
    /// (`StructuralPlan::integrated`); empty for a model built from a scenario.
    pub condensed_modes: Vec<Vec<CondensedMode>>,
}

/// Largest explicit modal coordinate, as a fraction of the body's length: the model's
/// small-deflection (linear beam) theory.
pub const MAX_INITIAL_DEFLECTION: f64 = 0.05;

/// The explicit initial modal state per body (`initial.modal`), checked against the
/// bodies: a flexible body's name, one value per mode, finite, within the linear theory.
fn build_initial_modes(
    spec: &InitialSpec,
    mechanism: &Mechanism,
) -> Result<Vec<ModalStart>, ModelError> {
    let bodies = &mechanism.topology.bodies;
    let explicit = spec.deflection == InitialDeflection::Explicit;
    if !explicit {
        if let Some(name) = spec.modal.keys().next() {
            return Err(invalid(
                &format!("initial.modal.{name}"),
                "given",
                "is read only with initial.deflection = \"explicit\" (set it, or remove initial.modal)",
            ));
        }
    }
    for name in spec.modal.keys() {
        if !bodies.iter().any(|b| &b.name == name) {
            let names: Vec<&str> = bodies.iter().map(|b| b.name.as_str()).collect();
            return Err(invalid(
                &format!("initial.modal.{name}"),
                format!("{name:?}"),
                format!(
                    "names no body of the mechanism (its bodies: {})",
                    names.join(", ")
                ),
            ));
        }
    }
    let mut starts = Vec::with_capacity(bodies.len());
    for (j, (body, link)) in bodies.iter().zip(&mechanism.bodies).enumerate() {
        let modes = link.natural_frequencies().len();
        let Some(given) = spec.modal.get(&body.name) else {
            let zeros = if explicit {
                vec![0.0; modes]
            } else {
                Vec::new()
            };
            starts.push(ModalStart {
                coordinates: zeros.clone(),
                rates: zeros,
            });
            continue;
        };
        let values = |what: &str, v: &[f64], bound: f64, why: &str| {
            let key = format!("initial.modal.{}.{what}", body.name);
            let shown = format!("{v:?}");
            if v.is_empty() {
                Ok(vec![0.0; modes])
            } else if modes == 0 {
                Err(invalid(
                    &key,
                    shown,
                    format!(
                        "{}.modes = 0: a rigid body has no modal coordinates",
                        mechanism.body_key(j)
                    ),
                ))
            } else if v.len() != modes {
                Err(invalid(
                    &key,
                    shown,
                    format!(
                        "has {} values: one per mode of {}.modes = {modes}",
                        v.len(),
                        mechanism.body_key(j)
                    ),
                ))
            } else if v.iter().any(|x| !x.is_finite() || x.abs() > bound) {
                Err(invalid(
                    &key,
                    shown,
                    format!("every value must be finite{why}"),
                ))
            } else {
                Ok(v.to_vec())
            }
        };
        let bound = MAX_INITIAL_DEFLECTION * link.length;
        let why = format!(
            " and within ±{MAX_INITIAL_DEFLECTION} × the body's length = ±{} m: the links are linear (small-deflection) beams",
            show(bound)
        );
        let coordinates = values("coordinates", &given.coordinates, bound, &why)?;
        let rates = values("rates", &given.rates, f64::MAX, "")?;
        starts.push(ModalStart { coordinates, rates });
    }
    Ok(starts)
}

fn build_drive(d: &DriveSpec, start: DriveStart) -> Result<Drive, ModelError> {
    let c = &d.controller;
    let controller = PiController {
        kp: checked("drive.controller.kp", c.kp)?,
        ki: checked("drive.controller.ki", c.ki)?,
        voltage_limit: checked("drive.controller.voltage_limit", c.voltage_limit)?,
    };
    let voltage = match &d.voltage {
        VoltageSpec::Constant(v) => VoltageProfile::Constant(checked("drive.voltage", *v)?),
        VoltageSpec::Table(points) => {
            if points.is_empty() {
                return Err(invalid(
                    "drive.voltage",
                    "[]",
                    "needs at least one [t, V] pair",
                ));
            }
            for (k, [t, v]) in points.iter().enumerate() {
                finite(&format!("drive.voltage[{k}][0]"), *t)?;
                finite(&format!("drive.voltage[{k}][1]"), *v)?;
                if k > 0 && *t <= points[k - 1][0] {
                    return Err(invalid(
                        &format!("drive.voltage[{k}][0]"),
                        t,
                        format!("times must increase (previous {})", points[k - 1][0]),
                    ));
                }
            }
            VoltageProfile::Table(points.iter().map(|[t, v]| (*t, *v)).collect())
        }
    };
    Ok(Drive {
        mode: d.mode,
        speed: check(
            "drive.speed",
            d.speed,
            d.speed == 0.0 || d.speed.abs() >= MIN_SPEED,
            "must be 0 (the crank held still) or at least 1e-6 rad/s in magnitude (a slower crank's period is beyond the run's time scales)",
        )?,
        initial_angle: checked("drive.initial_angle", d.initial_angle)?,
        controller,
        voltage,
        start,
    })
}

fn build_link(name: &str, spec: &LinkSpec) -> Result<Link, ModelError> {
    build_link_at(&format!("links.{name}"), spec)
}

/// A link from its keys, named `<prefix>.<field>` in messages.
pub(crate) fn build_link_at(prefix: &str, spec: &LinkSpec) -> Result<Link, ModelError> {
    let key = |field: &str| format!("{prefix}.{field}");
    let length = checked(&key("length"), spec.length)?;
    let mass = checked(&key("mass"), spec.mass)?;
    let inertia = checked(&key("inertia"), spec.inertia)?;
    let flexural_rigidity = checked(&key("flexural_rigidity"), spec.flexural_rigidity)?;
    let modal_damping = checked(&key("modal_damping"), spec.modal_damping)?;
    checked(&key("modes"), spec.modes as f64)?;
    let link = Link::new(
        length,
        mass,
        inertia,
        flexural_rigidity,
        spec.modes,
        modal_damping,
    );
    // The modal quantities the integrators scale by must be normal numbers: a static
    // deflection q = m g/k, a frequency ω, ω² and the products q ω, q ω² of every mode
    // (they overflow or vanish when the link's mass, length and EI are far apart in scale).
    let scales_ok = link
        .modal_scale()
        .zip(link.natural_frequencies())
        .all(|(q, w)| {
            let w2 = w * w;
            q.is_normal() && w2.is_normal() && (q * w).is_normal() && (q * w2).is_normal()
        });
    if !scales_ok {
        let first = link
            .natural_frequencies()
            .first()
            .copied()
            .unwrap_or(f64::NAN);
        let deflection = link.modal_scale().next().unwrap_or(f64::NAN);
        return Err(invalid(
            &key("flexural_rigidity"),
            show(flexural_rigidity),
            format!(
                "with {prefix}.mass = {} kg and {prefix}.length = {} m the modes' static deflection ({}) or frequency ({} rad/s) is outside the range of 64-bit floating point; check the scales of these keys",
                show(mass),
                show(length),
                show(deflection),
                show(first)
            ),
        ));
    }
    // The modes can represent part of the rigid rotation about the centre of mass; the
    // given centroidal inertia must exceed that part or the mass matrix is indefinite.
    // A link that its own weight would bend by a tenth of its length is far outside the
    // small-deflection beam model (its first mode's static deflection under 1 g,
    // transverse: 4 m g L³/(π⁵ EI)); the integrator would fail on it without a key.
    if spec.modes > 0 {
        let sag = 4.0 * mass * 9.81 * length.powi(3) / (PI.powi(5) * flexural_rigidity);
        if sag > MAX_WEIGHT_SAG * length {
            return Err(invalid(
                &key("flexural_rigidity"),
                show(flexural_rigidity),
                format!(
                    "is too soft: the link's own weight (1 g, transverse) would bend it {sag:.3e} m at mid-span, {} its {} m length, far outside the small-deflection beam model (at most {:.0} %; the loads in motion bend it further): must be ≥ {:.3e} N m²",
                    if sag < 10.0 * length {
                        format!("{:.0} % of", 100.0 * sag / length)
                    } else {
                        format!("{:.3e} times", sag / length)
                    },
                    show(length),
                    100.0 * MAX_WEIGHT_SAG,
                    flexural_rigidity * sag / (MAX_WEIGHT_SAG * length)
                ),
            ));
        }
    }
    let carried = link.inertia_carried_by_modes();
    if inertia <= carried {
        return Err(invalid(
            &key("inertia"),
            inertia,
            format!(
                "must be > {carried:.6e} kg m², the rotary inertia that {} modes of a uniform beam already carry (use fewer modes or a larger inertia)",
                spec.modes
            ),
        ));
    }
    Ok(link)
}

/// The largest static mid-span deflection of a flexible link under its own weight, as a
/// share of its length, that the model accepts: 10 %. The small-deflection beam model
/// holds to a few % (a run warns above [`crate::simulation::MAX_DEFLECTION_RATIO`]), and
/// the loads in motion add to the weight (the baseline coupler at EI = 1 N m² sags 6.2 %
/// under its weight and reaches 26 % in motion; at 1e-3 the integrator failed at once).
pub const MAX_WEIGHT_SAG: f64 = 0.1;

/// The step limit of a run that does not set `simulation.max_steps`, for runs of up to
/// 50 revolutions.
pub const DEFAULT_MAX_STEPS: usize = 1_000_000;

/// The step limit per simulated revolution of a longer run: about 2.3 times what the
/// contact model takes over 100 revolutions (70 000 a revolution with the flexible
/// baseline, its modes up to 10.2 kHz resolved; 9 000 with rigid links), so that long runs
/// work at the defaults.
pub const STEPS_PER_REVOLUTION: f64 = 160_000.0;

/// The ratio of a link's first natural frequency to the crank's rate (at least 1 rad/s)
/// above which the flexible model is refused: the modes' response to the crank, of
/// relative size `(ω/ω₁)²`, is then below 1e-24 of the loads, and the fourth-order
/// difference for `L di/dt` loses its accuracy in f64 (measured on the baseline with every
/// link equally stiff: the peak voltage is within 4e-6 of its limit at ω₁/ω = 4e10,
/// EI = 1e20 N m², and 3 % off at 1.3e13, EI = 1e25).
pub const MAX_STIFFNESS_RATIO: f64 = 1e12;

/// The ratio above which a run warns that the links' flexibility changes nothing that f64
/// resolves: `(ω/ω₁)² < 1e-16` of the current.
pub const RIGID_STIFFNESS_RATIO: f64 = 1e8;

/// `ω₁ / max(|ω|, 1)` of a flexible link (0 for a rigid one).
pub fn stiffness_ratio(link: &Link, crank_speed: f64) -> f64 {
    link.natural_frequencies()
        .first()
        .map_or(0.0, |w| w / crank_speed.abs().max(1.0))
}

/// A link whose first mode is more than [`MAX_STIFFNESS_RATIO`] times faster than the
/// crank is refused, naming its flexural rigidity.
fn check_stiffness_scale(
    prefix: &str,
    link: &Link,
    flexural_rigidity: f64,
    crank_speed: f64,
) -> Result<(), ModelError> {
    let ratio = stiffness_ratio(link, crank_speed);
    if ratio <= MAX_STIFFNESS_RATIO {
        return Ok(());
    }
    Err(invalid(
        &format!("{prefix}.flexural_rigidity"),
        show(flexural_rigidity),
        format!(
            "makes the first mode ({:.3e} Hz) {:.3e} times faster than the crank: its response, about {:.0e} of the loads, vanishes in 64-bit floating point and the computation of L di/dt loses its accuracy (at most {MAX_STIFFNESS_RATIO:e} times); for a link this stiff set {prefix}.modes = 0 (rigid)",
            link.natural_frequencies()[0] / (2.0 * PI),
            ratio,
            ratio.powi(-2),
        ),
    ))
}

impl Model {
    /// Validate a scenario and build the model.
    pub fn new(scenario: &Scenario) -> Result<Model, ModelError> {
        let gravity = checked("gravity", scenario.gravity)?;
        let m = &scenario.motor;
        let motor = Motor {
            resistance: checked("motor.resistance", m.resistance)?,
            inductance: checked("motor.inductance", m.inductance)?,
            torque_constant: checked("motor.torque_constant", m.torque_constant)?,
            emf_constant: checked("motor.emf_constant", m.emf_constant)?,
            inertia: checked("motor.inertia", m.inertia)?,
            load_torque: checked("motor.load_torque", m.load_torque)?,
            damping: checked("motor.damping", m.damping)?,
            gear_ratio: checked("motor.gear_ratio", m.gear_ratio)?,
        };

        let drive = build_drive(&scenario.drive, scenario.initial.drive)?;
        if drive.is_free() && motor.inductance == 0.0 {
            return Err(invalid(
                "motor.inductance",
                0,
                "must be > 0 when the crank is free (drive.mode = \"closed-loop\" or \"voltage\"): the current is a state",
            ));
        }

        let mechanism = build_mechanism(scenario, drive.initial_angle)?;
        let joint_laws = joints::joint_sites(scenario, &mechanism, gravity, drive.speed)?;
        for (j, link) in mechanism.bodies.iter().enumerate() {
            if !link.is_rigid() {
                let prefix = mechanism.body_key(j);
                check_stiffness_scale(&prefix, link, link.flexural_rigidity, drive.speed)?;
            }
        }
        let initial_modes = build_initial_modes(&scenario.initial, &mechanism)?;

        let sim = &scenario.simulation;
        let duration = match sim.duration {
            Some(t) => checked("simulation.duration", t)?,
            None => {
                let cycles = checked("simulation.cycles", sim.cycles)?;
                if drive.speed == 0.0 {
                    return Err(invalid(
                        "simulation.cycles",
                        cycles,
                        "cannot set the span when drive.speed = 0: give simulation.duration",
                    ));
                }
                cycles * 2.0 * PI / drive.speed.abs()
            }
        };
        let output_step = checked("simulation.output_step", sim.output_step)?;
        let samples = duration / output_step;
        if samples.is_nan() || samples > MAX_SAMPLES {
            return Err(invalid(
                "simulation.output_step",
                show(output_step),
                format!(
                    "a span of {duration:.4e} s (simulation.duration, or simulation.cycles at drive.speed) at this step makes {samples:.4e} samples: at most {MAX_SAMPLES:e} (about 4 GB of outputs); raise simulation.output_step or shorten the run"
                ),
            ));
        }
        let revolutions = duration * drive.speed.abs() / (2.0 * PI);
        if revolutions > MAX_REVOLUTIONS {
            return Err(invalid(
                "drive.speed",
                show(drive.speed),
                format!(
                    "turns the crank {revolutions:.4e} times in the {} s span: at most {MAX_REVOLUTIONS:e} revolutions (each is a Poincaré section point); lower drive.speed or shorten the run (simulation.duration)",
                    show(duration)
                ),
            ));
        }
        if output_step > duration {
            return Err(invalid(
                "simulation.output_step",
                output_step,
                format!("must be ≤ the simulated span {} s (simulation.duration, or simulation.cycles at drive.speed)", show(duration)),
            ));
        }
        let rtol = checked("simulation.rtol", sim.rtol)?;
        let max_step = sim
            .max_step
            .map(|h| checked("simulation.max_step", h))
            .transpose()?;
        let atol = match sim.atol {
            Some(a) => checked("simulation.atol", a)?,
            None => rtol,
        };
        let mode_cutoff = sim
            .mode_cutoff
            .map(|f| checked("simulation.mode_cutoff", f))
            .transpose()?;
        let condensation_cutoff = sim
            .condensation_cutoff
            .map(|f| checked("simulation.condensation_cutoff", f))
            .transpose()?;
        let max_steps = match sim.max_steps {
            Some(n) => {
                checked("simulation.max_steps", n as f64)?;
                n
            }
            None => {
                // A step may end at each output sample (the exponential integrator takes
                // at least one per sample): the samples are counted on top.
                let revolutions = duration * drive.speed.abs() / (2.0 * PI);
                ((STEPS_PER_REVOLUTION * revolutions).max(DEFAULT_MAX_STEPS as f64) + samples)
                    .min(usize::MAX as f64) as usize
            }
        };

        let analysis = &scenario.analysis;
        let poincare_angle = match analysis.poincare_angle {
            Some(a) => checked("analysis.poincare_angle", a)?,
            None => drive.initial_angle,
        };
        let discard_cycles = match analysis.discard_cycles {
            Some(d) => checked("analysis.discard_cycles", d)?,
            None => (0.5 * duration * drive.speed.abs() / (2.0 * PI)).floor(),
        };
        let model = Model {
            mechanism,
            gravity,
            joint_laws,
            motor,
            drive,
            initial_deflection: scenario.initial.deflection,
            initial_modes,
            simulation: SimulationSettings {
                duration,
                output_step,
                rtol,
                atol,
                max_step,
                mode_cutoff,
                condensation_cutoff,
                max_steps,
                integrator: sim.integrator,
                output_thread: sim.output_thread,
                poincare_angle,
                discard_cycles,
                wear_from: 0.0,
            },
            condensed_modes: Vec::new(),
        };
        crate::simulation::check_column_names(&model)?;
        model.check_assembly()?;
        Ok(model)
    }

    /// The bodies in order (the four-bar's crank, coupler, rocker).
    pub fn links(&self) -> &[Link] {
        &self.mechanism.bodies
    }

    /// Whether mode `i` (from 0) of body `j` has an explicit nonzero start
    /// (`initial.modal`): the automatic cut-off resolves such a mode.
    pub fn starts_mode(&self, j: usize, i: usize) -> bool {
        self.initial_modes.get(j).is_some_and(|m| {
            m.coordinates.get(i).is_some_and(|&q| q != 0.0)
                || m.rates.get(i).is_some_and(|&r| r != 0.0)
        })
    }

    /// Body `j`, mutably.
    pub fn link_mut(&mut self, j: usize) -> &mut Link {
        &mut self.mechanism.bodies[j]
    }

    /// The index of the body named `name` (0 when there is none).
    pub fn body_index(&self, name: &str) -> usize {
        self.mechanism.topology.body_index(name).unwrap_or(0)
    }

    /// The names of the bodies, in order.
    pub fn body_names(&self) -> impl Iterator<Item = &str> {
        self.mechanism
            .topology
            .bodies
            .iter()
            .map(|b| b.name.as_str())
    }

    /// The law of the joint that `joint.*` models (ideal when it has no clearance).
    pub fn joint(&self) -> &JointModel {
        &self.joint_laws[0].law
    }

    /// The index of the joint that `joint.*` models (the four-bar's A by default).
    pub fn joint_at(&self) -> usize {
        self.joint_laws[0].at
    }

    /// The number of generalised coordinates the joints' laws add.
    pub fn joint_coordinates(&self) -> usize {
        self.joint_laws.iter().map(|s| s.law.coordinates()).sum()
    }

    /// The mass of the body that carries the bearing of joint law `site` (the four-bar's
    /// coupler at A): the mass that rides on the contact (kg).
    pub fn bearing_mass_at(&self, site: usize) -> f64 {
        let (journal, bearing) = self.mechanism.joint_bodies(self.joint_laws[site].at);
        bearing
            .or(journal)
            .map_or(0.0, |b| self.mechanism.bodies[b].mass)
    }

    /// The mass that rides on the contact of the joint `joint.*` models (kg).
    pub fn bearing_mass(&self) -> f64 {
        self.bearing_mass_at(0)
    }

    /// The column prefix of joint law `site`: none for the one `joint.*` models, the
    /// joint's name and `_` for the others (`C_ex`).
    pub fn joint_prefix(&self, site: usize) -> String {
        if site == 0 {
            String::new()
        } else {
            let at = self.joint_laws[site].at;
            format!("{}_", self.mechanism.topology.joints[at].name)
        }
    }

    /// The keys of joint law `site`: `joint` for the one `joint.*` models,
    /// `clearances.<joint>` for the others.
    pub fn joint_key(&self, site: usize) -> String {
        if site == 0 {
            "joint".into()
        } else {
            let at = self.joint_laws[site].at;
            format!("clearances.{}", self.mechanism.topology.joints[at].name)
        }
    }

    /// The same mechanism with rigid links and ideal joints: the reference for the
    /// current ripple that flexibility and clearance add.
    pub fn ideal_rigid_counterpart(&self) -> Model {
        let mut m = Model {
            joint_laws: vec![JointSite {
                at: self.joint_at(),
                law: JointModel::Ideal,
            }],
            ..self.clone()
        };
        for b in &mut m.mechanism.bodies {
            *b = b.rigid();
        }
        m.condensed_modes.clear();
        m
    }

    /// The modes condensed out of body `j` (none for a model built from a scenario).
    pub fn condensed_modes_of(&self, j: usize) -> &[CondensedMode] {
        self.condensed_modes.get(j).map_or(&[], Vec::as_slice)
    }

    /// Whether the links are rigid and the joints ideal (nothing to integrate).
    pub fn is_ideal_rigid(&self) -> bool {
        self.is_rigid() && self.joint_coordinates() == 0
    }

    /// Lower edge of the structural band, where flexibility shows in the outputs: half the
    /// lowest first-mode frequency `ω_{j,1}/2π` of the flexible links (Hz); `None` when
    /// every link is rigid.
    pub fn structural_band_start_hz(&self) -> Option<f64> {
        self.links()
            .iter()
            .filter(|l| !l.is_rigid())
            .map(|l| 0.5 * l.natural_frequencies()[0] / (2.0 * PI))
            .reduce(f64::min)
    }

    /// Whether every link is rigid.
    pub fn is_rigid(&self) -> bool {
        self.links().iter().all(|l| l.is_rigid())
    }

    /// Check that the loop closes, away from a toggle, at every crank angle of the run.
    fn check_assembly(&self) -> Result<(), ModelError> {
        let swept = (self.drive.speed * self.simulation.duration).abs();
        // A free crank's angle is not known before the run: the whole revolution.
        let span = if self.drive.is_free() {
            2.0 * PI
        } else {
            swept.min(2.0 * PI)
        };
        // 1 mrad resolution, plus the analytic extremes of |O4 − A| (crank along ±O4).
        let samples = (span / 1e-3).ceil() as usize + 1;
        // With several clearances the bearings may drift by their sum.
        let slack: f64 = self
            .joint_laws
            .iter()
            .map(|s| s.law.max_eccentricity())
            .sum();
        let wrap = |source: KinematicsError| match self.drive.mode {
            DriveMode::ConstantSpeed => ModelError::Geometry(source),
            DriveMode::ClosedLoop => ModelError::FreeCrankGeometry {
                mode: "closed-loop",
                source,
            },
            DriveMode::Voltage => ModelError::FreeCrankGeometry {
                mode: "voltage",
                source,
            },
        };
        let dir = self.drive.speed.signum();
        let sampled = |k: usize| {
            self.drive.initial_angle + dir * span * k as f64 / (samples - 1).max(1) as f64
        };
        match &self.mechanism.template {
            Template::FourBar(geometry) => {
                let theta1 = geometry.ground_angle;
                let mut angles: Vec<f64> = (0..samples).map(sampled).collect();
                if span >= 2.0 * PI - 1e-12 {
                    angles.extend([theta1, theta1 + PI]);
                }
                for theta2 in angles {
                    geometry.check_assembles(theta2, slack).map_err(wrap)?;
                }
            }
            Template::Custom => {
                description::check_custom_assembly(&self.mechanism, (0..samples).map(sampled))
                    .map_err(wrap)?;
            }
            Template::SliderCrank {
                offset,
                guide_angle,
            } => {
                // The crank pin's distance from the guide, |e − L2 sin(θ2 − φ)|, plus the
                // joint's slack, below the rod's length; its extremes at θ2 − φ = ±π/2.
                let (l2, l3) = (
                    self.mechanism.bodies[0].length,
                    self.mechanism.bodies[1].length,
                );
                let mut angles: Vec<f64> = (0..samples).map(sampled).collect();
                if span >= 2.0 * PI - 1e-12 {
                    angles.extend([guide_angle + 0.5 * PI, guide_angle - 0.5 * PI]);
                }
                for theta2 in angles {
                    let distance = (offset - l2 * (theta2 - guide_angle).sin()).abs() + slack;
                    if distance.is_nan() || distance >= l3 * (1.0 - 1e-9) {
                        return Err(wrap(KinematicsError::CannotReachGuide {
                            crank_angle: theta2,
                            distance,
                            reach: l3,
                        }));
                    }
                }
            }
        }
        Ok(())
    }
}

/// A key of one template set in a scenario of the other.
fn foreign_key(key: &str, kind: MechanismType) -> ModelError {
    invalid(
        key,
        "(set)",
        format!(
            "is not a key of the {} (its bodies: {}); set mechanism.type for another mechanism",
            kind.noun(),
            kind.bodies().join(", ")
        ),
    )
}

/// The mechanism of a scenario.
fn build_mechanism(scenario: &Scenario, crank_angle: f64) -> Result<Mechanism, ModelError> {
    let mech = &scenario.mechanism;
    let links = &scenario.links;
    // The keys of one mechanism set in a scenario of another, by the one membership rule.
    let set = [
        ("bodies", !scenario.bodies.is_empty()),
        ("joints", !scenario.joints.is_empty()),
        ("mechanism.drive", mech.drive.is_some()),
        ("links.rod", links.rod.is_some()),
        ("links.slider", links.slider.is_some()),
        ("mechanism.offset", mech.offset.is_some()),
        ("mechanism.guide_angle", mech.guide_angle.is_some()),
    ];
    if let Some((key, _)) = set
        .iter()
        .find(|(key, set)| *set && !mech.kind.has_key(key))
    {
        return Err(foreign_key(key, mech.kind));
    }
    description::build(description::at(scenario, crank_angle)?)
}
