//! The mechanism with a free crank (closed-loop or voltage drive): the state
//! `X = (x, ẋ, i[, I])` with the motor's armature circuit and the controller.

use super::constant_speed::ConstantSpeed;
use super::energy::{PowerHistory, Powers};
use super::initial::initial_state;
use super::integrate::RunSystem;
use super::record::{Recorder, Sample};
use super::SimulationError;
use crate::dynamics::EquationsOfMotion;
use crate::integration::OdeSystem;
use crate::joint::ContactState;
use crate::kinematics::KinematicsError;
use crate::model::Model;
use crate::scenario::{DriveMode, DriveStart};
use nalgebra::DVector;

/// The mechanism with a free crank driven by the DC motor, as a first-order system in
/// `X = (x, ẋ, i, I)` — generalised coordinates and velocities, armature current and (closed
/// loop) the controller integral. The motor's reflected inertia `n² J` joins `M_θθ`, its
/// torque `n Km i − n TL − n² B θ̇2` the θ2 row of `Q`, and
/// `L di/dt = V − R i − n Kg θ̇2` with `V` from the controller or the voltage profile.
pub struct FreeCrank<'m> {
    pub(super) eom: EquationsOfMotion<'m>,
    pub(super) accel: Vec<f64>,
    pub(super) torque: f64,
    pub(super) voltage: f64,
    pub(super) current_rate: f64,
    integral_rate: f64,
    pub(super) closed_loop: bool,
    history: PowerHistory,
}

impl<'m> FreeCrank<'m> {
    /// The system for a model (closed-loop or voltage drive).
    pub fn new(model: &'m Model) -> Self {
        let eom = EquationsOfMotion::new(model);
        let n = eom.layout().len;
        FreeCrank {
            eom,
            accel: vec![0.0; n],
            torque: 0.0,
            voltage: 0.0,
            current_rate: 0.0,
            integral_rate: 0.0,
            closed_loop: model.drive.mode == DriveMode::ClosedLoop,
            history: PowerHistory::default(),
        }
    }

    pub(super) fn generalised(&self) -> usize {
        self.accel.len()
    }

    /// Input power, losses and |input power| of the last evaluation, at `state`.
    fn powers_of_last(&self, state: &DVector<f64>) -> Powers {
        let n = self.generalised();
        let (omega, current) = (state[n], state[2 * n]);
        let m = &self.eom.model().motor;
        let input = self.voltage * current;
        let losses = m.losses(current, omega) + self.eom.dissipation(&state.as_slice()[n..2 * n]);
        Powers {
            input,
            dissipated: losses,
            magnitude: input.abs(),
        }
    }

    /// Evaluate `ẍ`, the drive torque, the voltage and the current and integral rates.
    pub fn evaluate(&mut self, t: f64, state: &[f64]) -> Result<(), KinematicsError> {
        let n = self.generalised();
        let (x, rest) = state.split_at(n);
        let (v, electrical) = rest.split_at(n);
        let current = electrical[0];
        self.eom.assemble(x, v)?;
        let model = self.eom.model();
        let m = &model.motor;
        let omega = v[0];
        let motor_torque = m.shaft_torque(current, omega);
        self.eom.mass[(0, 0)] += m.reflected_inertia();
        self.eom.force[0] += motor_torque;
        self.eom
            .solve_partitioned(0, self.eom.force.as_slice(), &mut self.accel);
        self.torque = motor_torque - m.reflected_inertia() * self.accel[0];
        let drive = &model.drive;
        if self.closed_loop {
            let (voltage, rate) = drive.controller.output(drive.speed - omega, electrical[1]);
            self.voltage = voltage;
            self.integral_rate = rate;
        } else {
            self.voltage = drive.voltage.at(t);
        }
        self.current_rate = m.current_rate(self.voltage, current, omega);
        Ok(())
    }

    /// Energy stored in the motor, `½ L i² + ½ n² J θ̇2²` (J).
    pub(super) fn drive_energy(&self, state: &[f64]) -> f64 {
        let n = self.generalised();
        self.eom.model().motor.stored_energy(state[2 * n], state[n])
    }
}

impl OdeSystem for FreeCrank<'_> {
    fn dimension(&self) -> usize {
        2 * self.generalised() + 1 + usize::from(self.closed_loop)
    }

    /// `X = (x, ẋ, i[, I])`.
    fn second_order(&self) -> usize {
        self.generalised()
    }

    fn rhs(&mut self, t: f64, x: &DVector<f64>, dxdt: &mut DVector<f64>) -> Result<(), String> {
        self.evaluate(t, x.as_slice()).map_err(|e| e.to_string())?;
        self.history.record(t, self.powers_of_last(x));
        let n = self.generalised();
        let out = dxdt.as_mut_slice();
        out[..n].copy_from_slice(&x.as_slice()[n..2 * n]);
        out[n..2 * n].copy_from_slice(&self.accel);
        out[2 * n] = self.current_rate;
        if self.closed_loop {
            out[2 * n + 1] = self.integral_rate;
        }
        Ok(())
    }
}

impl RunSystem for FreeCrank<'_> {
    fn equations(&self) -> &EquationsOfMotion<'_> {
        &self.eom
    }

    /// At rest: the prescribed-crank start at zero speed, i = 0, I = 0. Steady: the
    /// prescribed-crank start at the reference speed, with its current and voltage at t = 0.
    fn initial(&mut self, rigid: &Model) -> Result<DVector<f64>, SimulationError> {
        let model = self.eom.model();
        let n = self.generalised();
        let steady = model.drive.start == DriveStart::Steady;
        let mut reference = model.clone();
        // The reference's rigid counterpart: the plan's, with the crank at rest where the
        // reference's is.
        let rigid_at_rest;
        let rigid = if steady {
            rigid
        } else {
            reference.drive.speed = 0.0;
            let mut at_rest = rigid.clone();
            at_rest.drive.speed = 0.0;
            rigid_at_rest = at_rest;
            &rigid_at_rest
        };
        let mut prescribed = ConstantSpeed::new(&reference);
        let (y, ydot) = initial_state(&mut prescribed, rigid)?;
        self.eom.contacts = prescribed.eom.contacts.clone();
        let omega = reference.drive.speed;
        let mut state = DVector::zeros(self.dimension());
        state[0] = model.drive.initial_angle;
        state.as_mut_slice()[1..n].copy_from_slice(&y);
        state[n] = omega;
        state.as_mut_slice()[n + 1..2 * n].copy_from_slice(&ydot);
        if steady {
            let kin_err = |source| SimulationError::Kinematics { t: 0.0, source };
            prescribed.evaluate(0.0, &y, &ydot).map_err(kin_err)?;
            let torque = prescribed.torque;
            let rule = prescribed.derivative_rule();
            let (rate, _) = prescribed
                .torque_rate_from_evaluated(0.0, &y, &ydot, &rule)
                .map_err(kin_err)?;
            let m = &model.motor;
            let current = m.current_for_torque(torque, omega, 0.0);
            state[2 * n] = current;
            if self.closed_loop {
                state[2 * n + 1] = m.voltage(current, m.current_rate_for_torque_rate(rate), omega);
            }
        }
        Ok(state)
    }

    fn scale(&self) -> DVector<f64> {
        let n = self.generalised();
        let prescribed = ConstantSpeed::new(self.eom.model());
        let inner = prescribed.state_scale();
        let ny = n - 1;
        let mut scale = DVector::from_element(self.dimension(), 1.0);
        scale.as_mut_slice()[1..n].copy_from_slice(&inner.as_slice()[..ny]);
        scale[n] = self.eom.model().drive.speed.abs().max(1.0);
        scale.as_mut_slice()[n + 1..2 * n].copy_from_slice(&inner.as_slice()[ny..]);
        scale
    }

    fn coordinate_offsets(&self) -> (isize, isize) {
        (0, self.generalised() as isize)
    }

    /// Electrical input `V i`; losses `R i² + n² B θ̇2² + n TL θ̇2 + n (Kg − Km) i θ̇2` and the
    /// mechanism's dissipation.
    fn powers_at(&mut self, t: f64, state: &DVector<f64>) -> Result<Powers, KinematicsError> {
        self.evaluate(t, state.as_slice())?;
        Ok(self.powers_of_last(state))
    }
    fn recorded_powers(&self, t: f64) -> Option<Powers> {
        self.history.find(t)
    }

    fn sample(
        &mut self,
        recorder: &mut Recorder,
        t: f64,
        state: &DVector<f64>,
    ) -> Result<Sample, SimulationError> {
        recorder.measure_free(self, t, state)
    }

    fn joint_state_indices(&self) -> (usize, usize) {
        (1, self.generalised() + 1)
    }
    fn contact_mut(&mut self, site: usize) -> &mut ContactState {
        &mut self.eom.contacts[site]
    }
}
