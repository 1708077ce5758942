//! An independent reference for the current ripple `i − i_rigid` at constant crank speed:
//! the classical fourth-order Runge–Kutta method at a fixed step far below the period of
//! the fastest mode (an explicit method with no error control, unrelated to the Radau
//! integrator of `simulate`), on the same equations of motion (`ConstantSpeed`).
//!
//! `cargo run --release -p linkdyn --example ripple_reference -- EI JOINT Y OUT.csv`
//! with JOINT `ideal` or `clearance-link` and Y = h ω_max (the step in units of the
//! fastest mode's period / 2π). Halving Y shows the convergence.
use linkdyn::{
    model::Model,
    scenario::{JointKind, Scenario},
    simulation::ConstantSpeed,
};
use std::io::Write;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let ei: f64 = args[1].parse()?;
    let mut scenario = Scenario::flexible(ei);
    if args[2] == "clearance-link" {
        scenario.joint.model = JointKind::ClearanceLink;
    }
    let y_max: f64 = args[3].parse()?;
    let model = Model::new(&scenario)?;
    let rigid = model.ideal_rigid_counterpart();
    let mut sys = ConstantSpeed::new(&model);
    let mut rigid_sys = ConstantSpeed::new(&rigid);
    let fastest = model
        .links()
        .iter()
        .flat_map(|l| l.natural_frequencies().iter().copied())
        .fold(0.0, f64::max);
    let dt = model.simulation.output_step;
    let substeps = (dt * fastest / y_max).ceil() as usize;
    let h = dt / substeps as f64;
    let samples = (model.simulation.duration / dt).round() as usize;
    let (y0, v0) = sys.initial_state()?;
    let ny = y0.len();
    let mut x: Vec<f64> = y0.into_iter().chain(v0).collect();
    let motor = &model.motor;
    let omega = model.drive.speed;
    let f = |sys: &mut ConstantSpeed, t: f64, x: &[f64], out: &mut [f64]| -> f64 {
        sys.evaluate(t, &x[..ny], &x[ny..]).unwrap();
        out[..ny].copy_from_slice(&x[ny..]);
        out[ny..].copy_from_slice(sys.accelerations());
        sys.torque()
    };
    let mut out = std::fs::File::create(&args[4])?;
    writeln!(
        out,
        "# {} ; RK4, h = {h:e} s (h omega_max = {:.4}), EI = {ei}, joint = {}",
        args.join(" "),
        h * fastest,
        args[2]
    )?;
    writeln!(out, "t,ripple")?;
    let n = 2 * ny;
    let (mut k1, mut k2, mut k3, mut k4, mut xt) = (
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
    );
    for k in 0..=samples {
        let t0 = k as f64 * dt;
        let tau = f(&mut sys, t0, &x, &mut k1);
        rigid_sys.evaluate(t0, &[], &[])?;
        let ripple = motor.current_for_torque(tau, omega, 0.0)
            - motor.current_for_torque(rigid_sys.torque(), omega, 0.0);
        writeln!(out, "{t0:.6},{ripple:.12e}")?;
        if k == samples {
            break;
        }
        for s in 0..substeps {
            let t = t0 + s as f64 * h;
            if s > 0 {
                f(&mut sys, t, &x, &mut k1);
            }
            for i in 0..n {
                xt[i] = x[i] + 0.5 * h * k1[i];
            }
            f(&mut sys, t + 0.5 * h, &xt, &mut k2);
            for i in 0..n {
                xt[i] = x[i] + 0.5 * h * k2[i];
            }
            f(&mut sys, t + 0.5 * h, &xt, &mut k3);
            for i in 0..n {
                xt[i] = x[i] + h * k3[i];
            }
            f(&mut sys, t + h, &xt, &mut k4);
            for i in 0..n {
                x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
    }
    Ok(())
}
