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
