//! Speed control and supply of the DC motor: the PI controller with anti-windup and the
//! open-loop voltage profile.
//!
//! PI speed control on the crank-speed error `e = ω_ref − θ̇2` with output limit ±V_max and
//! back-calculation anti-windup (tracking time `T_t = kp/ki`):
//!
//! ```text
//! V_u = kp e + I,     V = clamp(V_u, −V_max, V_max),     dI/dt = ki e + (V − V_u) ki / kp
//! ```
//!
//! `I` (V) is the controller's integral state. While the output is inside its limits the
//! tracking term vanishes and `I = ki ∫ e dt`; when it saturates the integral is driven
//! back toward the limit with time constant `T_t`, so it does not wind up. The right-hand
//! side stays continuous (a conditional-integration switch would not), which the implicit
//! integrator needs.

use crate::drive::Motor;

/// A PI speed controller with an output limit.
#[derive(Clone, Debug, PartialEq)]
pub struct PiController {
    /// Proportional gain `kp` (V s/rad).
    pub kp: f64,
    /// Integral gain `ki` (V/rad).
    pub ki: f64,
    /// Output limit `V_max` (V).
    pub voltage_limit: f64,
}

impl PiController {
    /// Voltage and integral rate for a speed error `error` and integral state `integral`.
    pub fn output(&self, error: f64, integral: f64) -> (f64, f64) {
        let unsaturated = self.kp * error + integral;
        let voltage = unsaturated.clamp(-self.voltage_limit, self.voltage_limit);
        let tracking = (voltage - unsaturated) * self.ki / self.kp;
        (voltage, self.ki * error + tracking)
    }
}

impl PiController {
    /// The largest integral gain for which the PI loop on the motor alone (armature
    /// circuit and the motor's inertia referred to the crank, `J_c = n² J`, `b = n² B`) is
    /// stable. Routh on the characteristic polynomial
    /// `L J_c s³ + (L b + R J_c) s² + (R b + n Km (kp + n Kg)) s + n Km ki` gives
    /// `ki < (L b + R J_c)(R b + n Km (kp + n Kg)) / (L J_c n Km)`, that is
    /// `ki/kp < R/L + B/J` for stiff gains. The mechanism's own inertia adds to `J_c`,
    /// which lowers the bound further (it is the loosest one). `None` without inductance
    /// or motor inertia (no third-order loop).
    pub fn integral_gain_limit(&self, motor: &Motor) -> Option<f64> {
        let (l, r, n, km) = (
            motor.inductance,
            motor.resistance,
            motor.gear_ratio,
            motor.torque_constant,
        );
        let j = n * n * motor.inertia;
        let b = n * n * motor.damping;
        (l > 0.0 && j > 0.0).then(|| {
            (l * b + r * j) * (r * b + n * km * (self.kp + n * motor.emf_constant))
                / (l * j * n * km)
        })
    }

    /// A warning when `ki` exceeds [`Self::integral_gain_limit`].
    pub fn stability_warning(&self, motor: &Motor) -> Option<String> {
        let limit = self.integral_gain_limit(motor)?;
        (self.ki > limit).then(|| {
            format!(
                "drive.controller.ki = {} V/rad is above {limit:.4e} V/rad, the Routh bound of the PI loop on this motor (ki/kp < R/L + B/J = {:.3} 1/s for stiff gains): the speed loop is unstable; lower ki or raise kp",
                self.ki,
                motor.resistance / motor.inductance + motor.damping / motor.inertia
            )
        })
    }
}

/// A supply voltage given in time: constant, or linear between `(t, V)` points and constant
/// outside them.
#[derive(Clone, Debug, PartialEq)]
pub enum VoltageProfile {
    /// Constant voltage (V).
    Constant(f64),
    /// Points `(t, V)` with increasing `t`.
    Table(Vec<(f64, f64)>),
}

impl VoltageProfile {
    /// Voltage at time `t` (V).
    pub fn at(&self, t: f64) -> f64 {
        match self {
            VoltageProfile::Constant(v) => *v,
            VoltageProfile::Table(points) => {
                let k = points.partition_point(|(tk, _)| *tk <= t);
                if k == 0 {
                    points[0].1
                } else if k == points.len() {
                    points[k - 1].1
                } else {
                    let ((t0, v0), (t1, v1)) = (points[k - 1], points[k]);
                    v0 + (v1 - v0) * (t - t0) / (t1 - t0)
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The baseline motor with a 2:1 gear (so that n enters the bound).
    fn baseline_motor() -> Motor {
        let scenario = crate::scenario::Scenario::default();
        let mut m = crate::model::Model::new(&scenario).unwrap().motor;
        m.gear_ratio = 2.0;
        m
    }

    /// Largest |state| after 20 s of the linear loop (i, ω, ∫e) under the PI controller
    /// without limit, started from a unit speed error (RK4, h = 1e-4 s).
    fn loop_growth(pi: &PiController, m: &Motor) -> f64 {
        let n = m.gear_ratio;
        let (j, b) = (n * n * m.inertia, n * n * m.damping);
        let f = |x: [f64; 3]| {
            let [i, w, integral] = x;
            let e = -w;
            let v = pi.kp * e + pi.ki * integral;
            [
                (v - m.resistance * i - n * m.emf_constant * w) / m.inductance,
                (n * m.torque_constant * i - b * w) / j,
                e,
            ]
        };
        let (h, mut x) = (1e-4, [0.0, 1.0, 0.0]);
        for _ in 0..200_000 {
            let add = |x: [f64; 3], k: [f64; 3], s: f64| [0, 1, 2].map(|c| x[c] + s * k[c]);
            let k1 = f(x);
            let k2 = f(add(x, k1, 0.5 * h));
            let k3 = f(add(x, k2, 0.5 * h));
            let k4 = f(add(x, k3, h));
            x = [0, 1, 2].map(|c| x[c] + h / 6.0 * (k1[c] + 2.0 * k2[c] + 2.0 * k3[c] + k4[c]));
        }
        x[1].abs()
    }

    /// The Routh bound separates decay from growth of the linear loop, at loose and stiff
    /// proportional gains (an independent time integration, not the formula).
    #[test]
    fn integral_gain_limit_is_the_stability_boundary() {
        let m = baseline_motor();
        for kp in [5.0, 1000.0] {
            let probe = PiController {
                kp,
                ki: 0.0,
                voltage_limit: 1.0,
            };
            let limit = probe.integral_gain_limit(&m).unwrap();
            let below = PiController {
                ki: 0.9 * limit,
                ..probe.clone()
            };
            let above = PiController {
                ki: 1.1 * limit,
                ..probe.clone()
            };
            assert!(
                loop_growth(&below, &m) < 1e-2,
                "kp = {kp}: decays below {limit}"
            );
            assert!(
                loop_growth(&above, &m) > 10.0,
                "kp = {kp}: grows above {limit}"
            );
            assert!(below.stability_warning(&m).is_none());
            assert!(above
                .stability_warning(&m)
                .unwrap()
                .contains("drive.controller.ki"));
        }
        // Stiff gains: ki/kp tends to R/L + B/J.
        let stiff = PiController {
            kp: 1e6,
            ki: 0.0,
            voltage_limit: 1.0,
        };
        let ratio = stiff.integral_gain_limit(&m).unwrap() / 1e6;
        assert!(
            (ratio - (0.4 / 0.05 + 0.226 / 0.056)).abs() < 1e-3,
            "{ratio}"
        );
    }

    #[test]
    fn pi_output_saturates_and_tracks_back() {
        let pi = PiController {
            kp: 10.0,
            ki: 100.0,
            voltage_limit: 24.0,
        };
        let (v, rate) = pi.output(1.0, 5.0);
        assert_eq!((v, rate), (15.0, 100.0));
        // Saturated: V = 24, the integral is driven down by (24 − 35)·ki/kp.
        let (v, rate) = pi.output(3.0, 5.0);
        assert_eq!(v, 24.0);
        assert!((rate - (300.0 + (24.0 - 35.0) * 10.0)).abs() < 1e-12);
    }

    #[test]
    fn table_interpolates_linearly_and_holds_outside() {
        let p = VoltageProfile::Table(vec![(0.0, 0.0), (1.0, 10.0), (2.0, 10.0)]);
        assert_eq!(p.at(-1.0), 0.0);
        assert_eq!(p.at(0.25), 2.5);
        assert_eq!(p.at(1.5), 10.0);
        assert_eq!(p.at(5.0), 10.0);
    }
}
