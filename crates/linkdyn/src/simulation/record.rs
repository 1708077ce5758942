//! Sampling a run: the schedule of output and section times, and the recorder that
//! turns an evaluated system into a row of the time series.

use super::constant_speed::DerivativeRule;
use super::energy::{Powers, Work};
use super::{ConstantSpeed, FreeCrank, SimulationError};
use crate::dynamics::{Energies, EquationsOfMotion};
use crate::joint::JointSample;
use crate::mechanism::{BodyKind, Connection, Template};
use crate::model::Model;
use crate::model::{invalid, ModelError};
use crate::output::{joint_column, Storage};
use crate::output::{ColumnSet, TimeSeries};
use nalgebra::DVector;
use std::f64::consts::PI;

/// Appends samples to a time series.
pub(super) struct Recorder<'m> {
    pub(super) series: TimeSeries,
    /// Rigid counterpart for the reference current (none when the model is rigid).
    rigid: Option<ConstantSpeed<'m>>,
    derivative: DerivativeRule,
    initial_energy: Option<f64>,
    pub(super) throughput: f64,
    modal_values: Vec<f64>,
    /// Rates of the joint's and the modal coordinates of the last sample.
    rate_values: Vec<f64>,
    full_accel: Vec<f64>,
    /// Contact onsets after t = 0, per joint law.
    pub(super) impacts: Vec<usize>,
    /// The wear of each wearing joint law over the run (set at its end).
    pub(super) wear: Vec<Option<crate::joint::WearTally>>,
    /// Armature resistance, for the copper loss (Ω).
    resistance: f64,
    /// What each pushed sample is, in push order (outputs only when empty).
    pub(super) roles: Vec<Role>,
    pushed: usize,
    /// The Poincaré section: the outputs at each crossing of the section angle.
    pub(super) section: TimeSeries,
    /// The buffers of recorded samples, for the next ones (no allocation per sample).
    spare: Vec<Vec<f64>>,
    /// The columns of the joint law `joint.*` models, in its order.
    law_columns: Vec<String>,
}

/// The empty time series of a run of `model` and of its Poincaré section, with the
/// columns the model declares ([`Model::output_columns`], [`Model::section_columns`]).
fn empty_series(model: &Model) -> (TimeSeries, TimeSeries) {
    let set = match model.mechanism.template {
        Template::FourBar(_) => ColumnSet::FourBar,
        Template::SliderCrank { .. } => ColumnSet::SliderCrank,
        Template::Custom => ColumnSet::Custom,
    };
    let mut series = TimeSeries::with_columns(model.output_columns());
    let mut section = TimeSeries::with_columns(model.section_columns());
    series.set = set;
    section.set = set;
    (series, section)
}

/// Check that no two columns a run of `model` may write have the same name (a custom
/// mechanism's come from its bodies' and joints' names: a joint `A` and a joint
/// `A_force` would both give `A_force_x`, a joint `joint` the four-bar's
/// `joint_force_x`), else an error naming the column and the bodies or joints it comes
/// from. Every column counts, written or not by this run: the section's rates and the
/// named columns a run fills only with a clearance or a controller included.
pub(crate) fn check_column_names(model: &Model) -> Result<(), ModelError> {
    let (_, section) = empty_series(model);
    let mut names: Vec<&str> = section.declared.iter().map(|c| c.name.as_str()).collect();
    // The built-in columns of the mechanism count, written by this run or not (a
    // clearance's or a controller's).
    let declared_built_in: Vec<&str> = section
        .declared
        .iter()
        .filter(|c| c.storage == Storage::Named)
        .map(|c| c.name.as_str())
        .collect();
    names.extend(
        TimeSeries::built_in_names()
            .into_iter()
            .filter(|n| !section.set.omitted().contains(n) && !declared_built_in.contains(n)),
    );
    names.sort_unstable();
    let Some(column) = names.windows(2).find(|w| w[0] == w[1]).map(|w| w[0]) else {
        return Ok(());
    };
    // Where the column comes from: the built-in columns, and each body or joint whose
    // name is a part of it (between underscores or at either end).
    let topology = &model.mechanism.topology;
    let part_of = |name: &str| {
        column.starts_with(&format!("{name}_"))
            || column.ends_with(&format!("_{name}"))
            || column.contains(&format!("_{name}_"))
    };
    let mut sources: Vec<(String, String)> = Vec::new();
    for (table, list) in [
        (
            "bodies",
            topology.bodies.iter().map(|b| &b.name).collect::<Vec<_>>(),
        ),
        ("joints", topology.joints.iter().map(|j| &j.name).collect()),
    ] {
        for name in list.into_iter().filter(|n| part_of(n)) {
            let noun = if table == "bodies" { "body" } else { "joint" };
            sources.push((format!("{table}.{name}.name"), format!("{noun} {name:?}")));
        }
    }
    let mut others: Vec<String> = Vec::new();
    if TimeSeries::built_in_names().contains(&column) {
        others.push("a built-in column".to_string());
    }
    let (key, value) = match sources.pop() {
        Some((key, source)) => (key, source),
        None => ("bodies".to_string(), "(their names)".to_string()),
    };
    others.extend(sources.into_iter().map(|(_, source)| source));
    let value = value
        .split_once(' ')
        .map_or(value.clone(), |(_, v)| v.to_string());
    Err(invalid(
        &key,
        value,
        format!(
            "gives the output column {column:?}, which {} also gives: every column of a run \
             needs its own name, so rename one of them",
            if others.is_empty() {
                "another column".to_string()
            } else {
                others.join(" and ")
            }
        ),
    ))
}

/// What a sample of the schedule is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Role {
    output: bool,
    section: bool,
}

impl<'m> Recorder<'m> {
    pub(super) fn new(model: &Model, rigid_model: &'m Model, system: &ConstantSpeed) -> Self {
        let (series, section) = empty_series(model);
        Recorder {
            section,
            roles: Vec::new(),
            pushed: 0,
            series,
            rigid: (!model.is_ideal_rigid() || model.drive.is_free())
                .then(|| ConstantSpeed::new(rigid_model)),
            derivative: system.derivative_rule(),
            initial_energy: None,
            throughput: 0.0,
            modal_values: Vec::new(),
            rate_values: Vec::new(),
            full_accel: Vec::new(),
            impacts: vec![0; model.joint_laws.len()],
            wear: vec![None; model.joint_laws.len()],
            resistance: model.motor.resistance,
            spare: Vec::new(),
            law_columns: model.joint_laws[0]
                .law
                .law()
                .columns()
                .iter()
                .map(|c| joint_column(0, "", c.name))
                .collect(),
        }
    }

    /// The mechanism's part of a sample from an evaluated system (`eom` holds the state
    /// `x, v`; `self.full_accel` holds `ẍ`). The modal coordinates go to `self.modal_values`.
    fn mechanism_part(
        &mut self,
        eom: &mut EquationsOfMotion,
        x: &[f64],
        v: &[f64],
        t: f64,
    ) -> Sample {
        let model = eom.model();
        let mut deflections = self.buffer();
        deflections.extend(
            (0..model.links().len()).map(|j| eom.mid_span_deflection(j, x, &self.full_accel)),
        );
        self.modal_values.clear();
        if model.condensed_modes.is_empty() {
            self.modal_values
                .extend_from_slice(&x[1 + eom.layout().joint..]);
        } else {
            for j in 0..model.links().len() {
                self.modal_values
                    .extend_from_slice(&x[eom.layout().modal(j)]);
                eom.condensed_deflections(j, &self.full_accel, &mut self.modal_values);
            }
        }
        let kinematics = Pose::of(eom, x[0], [self.buffer(), self.buffer()]);
        // The joint forces first: the mechanism's columns read them.
        let joint_force = eom.joint_force_on_bearing(x, &self.full_accel);
        let mut extra = self.buffer();
        mechanism_values(eom, x, &self.full_accel, &self.impacts, &mut extra);
        let mut joint_values = self.buffer();
        law_values(eom, x, 0, self.impacts[0], &mut joint_values);
        self.rate_values.clear();
        self.rate_values.extend_from_slice(&v[1..]);
        Sample {
            t,
            kinematics,
            torque: 0.0,
            torque_rate: 0.0,
            crank_momentum: 0.0,
            momentum_rate: 0.0,
            current: 0.0,
            voltage: 0.0,
            current_rigid: 0.0,
            deflections,
            energies: eom.energies_of_last(x, v),
            drive_energy: 0.0,
            controller_integral: None,
            joint_force,
            extra,
            joint_values,
        }
    }

    /// The current rigid links with an ideal joint need at constant speed at this crank
    /// angle (at the time the prescribed crank reaches it).
    fn reference_current(
        &mut self,
        model: &Model,
        crank_angle: f64,
        t: f64,
    ) -> Result<Option<f64>, SimulationError> {
        let Some(rigid) = &mut self.rigid else {
            return Ok(None);
        };
        let drive = &model.drive;
        let t_ref = if drive.speed == 0.0 {
            t
        } else {
            (crank_angle - drive.initial_angle) / drive.speed
        };
        rigid
            .evaluate(t_ref, &[], &[])
            .map_err(|source| SimulationError::Kinematics { t, source })?;
        Ok(Some(model.motor.current_for_torque(
            rigid.torque,
            drive.speed,
            0.0,
        )))
    }

    /// Evaluate every output of the prescribed-crank system at `(t, y, ẏ)`.
    pub(super) fn measure(
        &mut self,
        sys: &mut ConstantSpeed,
        t: f64,
        y: &[f64],
        ydot: &[f64],
    ) -> Result<Sample, SimulationError> {
        let kin_err = |source| SimulationError::Kinematics { t, source };
        let model = sys.eom.model();
        let omega = model.drive.speed;
        sys.evaluate(t, y, ydot).map_err(kin_err)?;
        self.full_accel.clear();
        self.full_accel.push(0.0);
        self.full_accel.extend_from_slice(&sys.accel);
        let mut sample = self.mechanism_part(&mut sys.eom, &sys.x, &sys.v, t);
        sample.torque = sys.torque;
        sample.crank_momentum = sys.crank_momentum();
        // τ̇ and ṗ_θ along the flow (this moves the system's buffers off the sample state).
        (sample.torque_rate, sample.momentum_rate) = if omega == 0.0 && y.is_empty() {
            (0.0, 0.0)
        } else {
            sys.torque_rate_from_evaluated(t, y, ydot, &self.derivative)
                .map_err(kin_err)?
        };
        let motor = &model.motor;
        sample.current = motor.current_for_torque(sample.torque, omega, 0.0);
        sample.voltage = motor.voltage(
            sample.current,
            motor.current_rate_for_torque_rate(sample.torque_rate),
            omega,
        );
        sample.current_rigid = self
            .reference_current(model, sample.kinematics.crank_angle, t)?
            .unwrap_or(sample.current);
        Ok(sample)
    }

    /// Evaluate every output of the free-crank system at state `X`.
    pub(super) fn measure_free(
        &mut self,
        sys: &mut FreeCrank,
        t: f64,
        state: &DVector<f64>,
    ) -> Result<Sample, SimulationError> {
        sys.evaluate(t, state.as_slice())
            .map_err(|source| SimulationError::Kinematics { t, source })?;
        self.full_accel.clear();
        self.full_accel.extend_from_slice(&sys.accel);
        let n = sys.accel.len();
        let (x, v) = state.as_slice()[..2 * n].split_at(n);
        let mut sample = self.mechanism_part(&mut sys.eom, x, v, t);
        let model = sys.eom.model();
        sample.torque = sys.torque;
        sample.current = state[2 * n];
        sample.voltage = sys.voltage;
        sample.drive_energy = sys.drive_energy(state.as_slice());
        sample.controller_integral = sys.closed_loop.then(|| state[2 * n + 1]);
        sample.current_rigid = self
            .reference_current(model, x[0], t)?
            .unwrap_or(sample.current);
        Ok(sample)
    }

    /// An empty buffer for a sample's values, a recycled one where there is one.
    fn buffer(&mut self) -> Vec<f64> {
        let mut v = self.spare.pop().unwrap_or_default();
        v.clear();
        v
    }

    /// Keep a recorded sample's buffers for the next samples.
    pub(super) fn recycle(&mut self, sample: Sample) {
        let Pose { angles, rates, .. } = sample.kinematics;
        self.spare.extend([
            angles,
            rates,
            sample.deflections,
            sample.extra,
            sample.joint_values,
        ]);
    }

    /// Record a sample of the schedule: an output, a section point, or both.
    pub(super) fn push(&mut self, sample: &Sample, work: Work) {
        let role = self.roles.get(self.pushed).copied().unwrap_or(Role {
            output: true,
            section: false,
        });
        self.pushed += 1;
        let energy = sample.energies.mechanical() + sample.drive_energy;
        let e0 = *self.initial_energy.get_or_insert(energy);
        if role.output {
            self.throughput = work.throughput;
            let (context, outputs, _) = self.split();
            context.fill(outputs, sample, work, energy - e0);
        }
        if role.section {
            self.push_section(sample, work);
        }
    }

    /// Record a crossing of the section angle found between samples (a free crank).
    pub(super) fn push_section(&mut self, sample: &Sample, work: Work) {
        let energy = sample.energies.mechanical() + sample.drive_energy;
        let e0 = *self.initial_energy.get_or_insert(energy);
        let (context, _, section) = self.split();
        context.fill(section, sample, work, energy - e0);
    }

    /// What [`FillContext::fill`] needs of the recorder, borrowed apart from the two
    /// series it fills: the outputs and the Poincaré section.
    fn split(&mut self) -> (FillContext<'_>, &mut TimeSeries, &mut TimeSeries) {
        let Recorder {
            series,
            section,
            resistance,
            modal_values,
            rate_values,
            law_columns,
            ..
        } = self;
        let context = FillContext {
            resistance: *resistance,
            modal_values,
            rate_values,
            law_columns,
        };
        (context, series, section)
    }
}

/// The recorder's state a sample's row is made with.
struct FillContext<'a> {
    resistance: f64,
    /// The columns of the joint law `joint.*` models ([`Sample::joint_values`]).
    law_columns: &'a [String],
    modal_values: &'a [f64],
    rate_values: &'a [f64],
}

impl FillContext<'_> {
    /// Append a sample's outputs to `s` (`gained`: the energy change since t = 0).
    fn fill(&self, s: &mut TimeSeries, sample: &Sample, work: Work, gained: f64) {
        let kin = &sample.kinematics;
        let angles = &kin.angles;
        s.t.push(sample.t);
        s.theta2.push(angles[0]);
        s.omega2.push(kin.rates[0]);
        if s.set != ColumnSet::Custom {
            s.theta3.push(angles[1]);
            s.omega3.push(kin.rates[1]);
            s.w_crank_mid.push(sample.deflections[0]);
        }
        if s.set == ColumnSet::FourBar {
            s.theta4.push(angles[2]);
            s.omega4.push(kin.rates[2]);
            s.w_coupler_mid.push(sample.deflections[1]);
            s.w_rocker_mid.push(sample.deflections[2]);
        }
        s.torque.push(sample.torque);
        s.current.push(sample.current);
        s.voltage.push(sample.voltage);
        s.electrical_power.push(sample.voltage * sample.current);
        s.copper_loss
            .push(self.resistance * sample.current * sample.current);
        if let Some(integral) = sample.controller_integral {
            s.controller_integral.push(integral);
        }
        s.current_rigid.push(sample.current_rigid);
        s.joint_force_x.push(sample.joint_force.x);
        s.joint_force_y.push(sample.joint_force.y);
        for (name, v) in self.law_columns.iter().zip(&sample.joint_values) {
            s.named_mut(name)
                .expect("the first joint law's columns are built-in")
                .push(*v);
        }
        for ((_, _, column), v) in s.extra.iter_mut().zip(&sample.extra) {
            column.push(*v);
        }
        s.kinetic_energy.push(sample.energies.kinetic);
        s.elastic_energy.push(sample.energies.elastic);
        s.gravitational_energy.push(sample.energies.gravitational);
        s.input_work.push(work.input);
        s.dissipated_energy.push(work.dissipated);
        s.energy_residual.push(work.residual(gained));
        for ((_, col), q) in s.modal.iter_mut().zip(self.modal_values) {
            col.push(*q);
        }
        if s.rates.len() == self.rate_values.len() {
            for ((_, col), r) in s.rates.iter_mut().zip(self.rate_values) {
                col.push(*r);
            }
        }
    }
}

/// The values of the joint laws' columns beyond the first's at the last assembly, each
/// followed by its joint's force where the mechanism's columns do not have it (all but a
/// custom mechanism's) (`impacts`: the contact onsets so far of each joint law).
fn joint_values(eom: &EquationsOfMotion, x: &[f64], impacts: &[usize], values: &mut Vec<f64>) {
    let model = eom.model();
    for site in 1..model.joint_laws.len() {
        law_values(eom, x, site, impacts[site], values);
        if model.mechanism.template != Template::Custom {
            let f = eom.joint_forces_at(model.joint_laws[site].at);
            values.extend([f.x, f.y]);
        }
    }
}

/// The values of joint law `site`'s columns at the last assembly, appended to `values`.
fn law_values(
    eom: &EquationsOfMotion,
    x: &[f64],
    site: usize,
    impacts: usize,
    values: &mut Vec<f64>,
) {
    let model = eom.model();
    let r = eom.layout().joint_range(site);
    model.joint_laws[site].law.law().column_values(
        &JointSample {
            coordinates: &x[r],
            load: &eom.joint_loads[site],
            in_contact: eom.contacts[site].active,
            impacts,
        },
        values,
    );
}

/// The values of the mechanism's own columns ([`crate::mechanism::Mechanism::body_columns`])
/// and the further joint laws' at the last assembly, with generalised coordinates `x` and
/// accelerations `a` (the joint forces of the last [`EquationsOfMotion::joint_forces`]).
fn mechanism_values(
    eom: &mut EquationsOfMotion,
    x: &[f64],
    a: &[f64],
    impacts: &[usize],
    values: &mut Vec<f64>,
) {
    values.extend(template_values(eom, x, a));
    joint_values(eom, x, impacts, values);
}

/// The values of the mechanism's own columns.
fn template_values(eom: &mut EquationsOfMotion, x: &[f64], a: &[f64]) -> Vec<f64> {
    let model = eom.model();
    let mechanism = &model.mechanism;
    match mechanism.template {
        Template::FourBar(_) => Vec::new(),
        Template::SliderCrank { guide_angle, .. } => {
            let (e, n) = crate::link::frame(guide_angle);
            let [position, velocity, acceleration] = slide(&eom.frames()[SLIDER], e, a);
            let guide = eom.joint_forces_at(GUIDE);
            vec![
                eom.mid_span_deflection(1, x, a),
                position,
                velocity,
                acceleration,
                n.dot(&guide),
            ]
        }
        Template::Custom => {
            let topology = &mechanism.topology;
            let driven = topology.driven_body();
            let mut values = Vec::new();
            for (j, body) in topology.bodies.iter().enumerate() {
                let frame = &eom.frames()[j];
                match body.kind {
                    BodyKind::Bar { .. } => {
                        if j != driven {
                            values.push(frame.axis.y.atan2(frame.axis.x));
                            values.push(frame.rate);
                        }
                        if eom.is_flexible(j) {
                            values.push(eom.mid_span_deflection(j, x, a));
                        }
                    }
                    BodyKind::Block => values.extend(slide(frame, frame.axis, a)),
                }
            }
            for (k, joint) in topology.joints.iter().enumerate() {
                let p = match joint.connection {
                    Connection::Revolute { journal, .. } => eom.linkage.anchor(&journal),
                    Connection::Prismatic { body, .. } => eom.frames()[body].origin,
                };
                let f = eom.joint_forces_at(k);
                values.extend([p.x, p.y, f.x, f.y]);
            }
            values
        }
    }
}

/// A block's guide coordinate, its rate and its acceleration along the guide direction
/// `e`, for generalised accelerations `a`.
fn slide(frame: &crate::kinematics::BodyFrame, e: nalgebra::Vector2<f64>, a: &[f64]) -> [f64; 3] {
    let mut acceleration = frame.convective.xy();
    for (k, column) in frame.jacobian.iter().enumerate() {
        acceleration += column.xy() * a[k];
    }
    [frame.slide[0], frame.slide[1], e.dot(&acceleration)]
}

/// The slider-crank's slider body and its guide joint.
const SLIDER: usize = 2;
const GUIDE: usize = 3;

/// Instantaneous outputs at one output time.
pub(super) struct Sample {
    t: f64,
    pub(super) kinematics: Pose,
    pub(super) torque: f64,
    torque_rate: f64,
    /// Crank momentum p_θ and its rate along the flow (prescribed crank only).
    pub(super) crank_momentum: f64,
    pub(super) momentum_rate: f64,
    current: f64,
    voltage: f64,
    current_rigid: f64,
    deflections: Vec<f64>,
    energies: Energies,
    joint_force: nalgebra::Vector2<f64>,
    /// The mechanism's own columns' values, then the further joint laws'.
    extra: Vec<f64>,
    /// The values of the columns of the joint law `joint.*` models.
    joint_values: Vec<f64>,
    /// Energy stored in the motor: `½ L i² + ½ n² J θ̇2²` (free crank only) (J).
    drive_energy: f64,
    /// PI integral state (closed loop only) (V).
    controller_integral: Option<f64>,
}

/// The bodies' angles and rates at a sample.
#[derive(Clone, Debug, Default)]
pub(super) struct Pose {
    /// Crank angle θ2 as given (rad).
    crank_angle: f64,
    /// Body angles, θ2 first as given, the others in (−π, π] (rad).
    angles: Vec<f64>,
    /// Body rates (rad/s).
    pub(super) rates: Vec<f64>,
}

impl Pose {
    /// The pose of the last kinematics solve, in the (emptied) buffers `[angles, rates]`.
    fn of(
        eom: &EquationsOfMotion,
        crank_angle: f64,
        [mut angles, mut rates]: [Vec<f64>; 2],
    ) -> Pose {
        let frames = eom.frames();
        angles.extend(frames.iter().enumerate().map(|(j, f)| {
            if eom.is_crank(j) {
                crank_angle
            } else {
                f.axis.y.atan2(f.axis.x)
            }
        }));
        rates.extend(frames.iter().map(|f| f.rate));
        Pose {
            crank_angle,
            angles,
            rates,
        }
    }
}

impl Sample {
    /// Input power, dissipated power, |input power| and the rate of the input power.
    pub(super) fn powers(&self) -> (Powers, f64) {
        let omega = self.kinematics.rates[0];
        let p = self.torque * omega;
        let powers = Powers {
            input: p,
            dissipated: self.energies.dissipation,
            magnitude: p.abs(),
        };
        (powers, self.torque_rate * omega)
    }
}

/// Output times `0, Δt, 2Δt, …` and the end time.
pub(super) fn output_times(duration: f64, step: f64) -> Vec<f64> {
    let n = (duration / step * (1.0 + 1e-12)).floor() as usize;
    let mut times: Vec<f64> = (0..=n).map(|k| k as f64 * step).collect();
    if duration - times[n] > 1e-9 * step {
        times.push(duration);
    }
    times
}

/// The instants a prescribed crank passes the section angle θ_P (mod 2π) in `[0, T]`:
/// `θ2(0) + ω t = θ_P + 2π k`, every period `2π/|ω|` from the first (none at rest).
pub(super) fn section_times(model: &Model) -> Vec<f64> {
    let omega = model.drive.speed;
    if omega == 0.0 {
        return Vec::new();
    }
    let period = 2.0 * PI / omega.abs();
    let offset = (model.simulation.poincare_angle - model.drive.initial_angle) / omega;
    let mut first = offset.rem_euclid(period);
    if period - first < 1e-12 * period {
        first = 0.0;
    }
    let end = model.simulation.duration * (1.0 + 1e-12);
    (0..)
        .map(|k| first + k as f64 * period)
        .take_while(|t| *t <= end)
        .collect()
}

/// The merged, sorted instants of the outputs and the section, with the role of each (an
/// instant within 1e-12 of the span of both is one sample with both roles).
pub(super) fn schedule(outputs: &[f64], sections: &[f64]) -> (Vec<f64>, Vec<Role>) {
    let span = outputs.last().copied().unwrap_or(0.0).max(1.0);
    let (mut i, mut j) = (0, 0);
    let mut times = Vec::with_capacity(outputs.len() + sections.len());
    let mut roles = Vec::with_capacity(times.capacity());
    while i < outputs.len() || j < sections.len() {
        let (o, p) = (outputs.get(i).copied(), sections.get(j).copied());
        let role = match (o, p) {
            (Some(a), Some(b)) if (a - b).abs() <= 1e-12 * span => {
                i += 1;
                j += 1;
                times.push(a);
                Role {
                    output: true,
                    section: true,
                }
            }
            (Some(a), Some(b)) if a < b => {
                i += 1;
                times.push(a);
                Role {
                    output: true,
                    section: false,
                }
            }
            (Some(a), None) => {
                i += 1;
                times.push(a);
                Role {
                    output: true,
                    section: false,
                }
            }
            (_, Some(b)) => {
                j += 1;
                times.push(b);
                Role {
                    output: false,
                    section: true,
                }
            }
            (None, None) => unreachable!("the loop runs while one is left"),
        };
        roles.push(role);
    }
    (times, roles)
}
