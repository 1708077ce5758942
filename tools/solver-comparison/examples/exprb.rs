//! The exponential Rosenbrock method exprb43 (Hochbruck, Ostermann and Schweitzer, SIAM J.
//! Numer. Anal. 47, 2009) on the default contact scenario's full model, for the
//! work–precision table of docs/work-precision.md: the exact Jacobian at every step
//! (central differences), its eigendecomposition (faer) for the φ-functions, the dense
//! output of the method's own interpolant, the contact events located on it. A study, not
//! a production integrator: its steps cost about 300 µs.
//!
//! ```sh
//! cd tools/solver-comparison && cargo run --release --example exprb -- [modal error scale] [high-mode scale] [revolutions]
//! ```
//!
//! The modal error scale multiplies the natural scale of every mode's coordinate and rate in
//! the error test (1 = linkdyn's), the high-mode scale those of the crank's modes and of the
//! coupler's and the rocker's second and third (1e8 leaves them out of the test). It prints
//! the steps per revolution and, over the first revolution, the current's largest
//! deviation from linkdyn's full model at rtol 1e-11 (every mode resolved by Radau IIA
//! with five stages) before the first impact and in the 50 ms after it, in units of that
//! run's peak current.

use linkdyn::integration::OdeSystem;
use linkdyn::joint::JointModel;
use linkdyn::model::Model;
use linkdyn::scenario::{JointKind, Scenario};
use linkdyn::simulation::{simulate, ConstantSpeed};
use nalgebra::{Complex, DMatrix, DVector};

type C64 = Complex<f64>;

/// φ0..φ7 at complex z.
fn phis(z: C64) -> [C64; 8] {
    let mut p = [C64::new(0.0, 0.0); 8];
    let fact = [1.0, 1.0, 2.0, 6.0, 24.0, 120.0, 720.0, 5040.0];
    if z.norm() < 2.0 {
        // φ7 = Σ z^m/(m+7)!
        let mut term = C64::new(1.0 / 5040.0, 0.0);
        let mut s = term;
        for m in 1..40 {
            term = term * z / (m + 7) as f64;
            s += term;
            if term.norm() < 1e-18 * s.norm() {
                break;
            }
        }
        p[7] = s;
        for k in (0..7).rev() {
            p[k] = z * p[k + 1] + 1.0 / fact[k];
        }
    } else {
        p[0] = z.exp();
        for k in 0..7 {
            p[k + 1] = (p[k] - 1.0 / fact[k]) / z;
        }
    }
    p
}

/// The exact Jacobian, eigendecomposed (complex).
pub struct FullFrame {
    j: DMatrix<f64>,
    v: nalgebra::DMatrix<C64>,
    vinv: nalgebra::DMatrix<C64>,
    lam: Vec<C64>,
}

impl FullFrame {
    fn new(j: &DMatrix<f64>) -> FullFrame {
        let n = j.nrows();
        let a = faer::Mat::<f64>::from_fn(n, n, |r, c| j[(r, c)]);
        let e = a.eigen().unwrap();
        let u = e.U();
        let s = e.S().column_vector();
        let v = nalgebra::DMatrix::<C64>::from_fn(n, n, |r, c| {
            let z = u[(r, c)];
            C64::new(z.re, z.im)
        });
        let lam = (0..n).map(|i| C64::new(s[i].re, s[i].im)).collect();
        let vinv = v.clone().try_inverse().expect("eigenvectors invertible");
        FullFrame { j: j.clone(), v, vinv, lam }
    }
}

impl FullFrame {
    fn apply(&self, w: &DVector<f64>) -> DVector<f64> {
        &self.j * w
    }
    fn phi_sum(&self, tau: f64, terms: &[(usize, f64, &DVector<f64>)]) -> DVector<f64> {
        let n = self.lam.len();
        let mut acc = nalgebra::DVector::<C64>::zeros(n);
        let ph: Vec<[C64; 8]> = self.lam.iter().map(|&l| phis(l * tau)).collect();
        for &(k, wgt, w) in terms {
            let wc = w.map(|x| C64::new(x, 0.0));
            let m = &self.vinv * wc;
            for i in 0..n {
                acc[i] += m[i] * ph[i][k] * wgt;
            }
        }
        let out = &self.v * acc;
        out.map(|z| z.re)
    }
}


struct Stats {
    steps: usize,
    rejected: usize,
    impacts: usize,
    per_revolution: Vec<usize>,
}

/// The run: sample times and currents.
fn run(model: &Model, rtol: f64, modal: f64, high: f64, t_end: f64) -> (Vec<f64>, Vec<f64>, Stats) {
    let mut sys = ConstantSpeed::new(model);
    let (y0, v0) = sys.initial_state().unwrap();
    let ny = y0.len();
    let n2 = 2 * ny;
    let mut u = DVector::from_iterator(n2, y0.into_iter().chain(v0));
    let mut scale = sys.state_scale();
    // y = (ex, ey, crank 1..3, coupler 1..3, rocker 1..3)
    for i in 0..n2 {
        let k = i % ny;
        if k >= 2 {
            scale[i] *= modal;
        }
        if matches!(k, 2 | 3 | 4 | 6 | 7 | 9 | 10) {
            scale[i] *= high;
        }
    }
    let atol = rtol;
    let mut stats = Stats { steps: 0, rejected: 0, impacts: 0, per_revolution: vec![0; t_end.ceil() as usize] };
    let motor = model.motor.clone();
    let omega = model.drive.speed;
    let current = |sys: &mut ConstantSpeed, t: f64, x: &DVector<f64>| -> f64 {
        let (y, v) = x.as_slice().split_at(ny);
        sys.evaluate(t, y, v).unwrap();
        motor.current_for_torque(sys.torque(), omega, 0.0)
    };
    let f = |sys: &mut ConstantSpeed, t: f64, x: &DVector<f64>| -> DVector<f64> {
        let mut d = DVector::zeros(n2);
        sys.rhs(t, x, &mut d).unwrap();
        d
    };
    let dt_out = model.simulation.output_step;
    let (mut t, mut h) = (0.0_f64, 1e-5_f64);
    let mut times = vec![0.0];
    let mut currents = vec![current(&mut sys, 0.0, &u)];
    let mut next_out = dt_out;
    let law = model.joint_laws[0].law.clone();
    let JointModel::Contact(contact) = &law else { panic!("a contact joint") };
    let clearance = contact.clearance;
    let ex = sys.equations().layout().joint_start[0] - 1;
    let evx = ex + ny;
    while t < t_end * (1.0 - 1e-14) {
        h = h.min(t_end - t);
        let fn_ = f(&mut sys, t, &u);
        let mut jac = DMatrix::zeros(n2, n2);
        for i in 0..ny {
            jac[(i, ny + i)] = 1.0;
        }
        for j in 0..n2 {
            let del = 1e-5 * scale[j].max(u[j].abs());
            let mut up = u.clone();
            up[j] += del;
            let fp = f(&mut sys, t, &up);
            up[j] -= 2.0 * del;
            let fm = f(&mut sys, t, &up);
            for i in 0..ny {
                jac[(ny + i, j)] = (fp[ny + i] - fm[ny + i]) / (2.0 * del);
            }
        }
        let dt_fd = 1e-6;
        let vn = (f(&mut sys, t + dt_fd, &u) - f(&mut sys, t - dt_fd, &u)) / (2.0 * dt_fd);
        let lin = FullFrame::new(&jac);
        loop {
            stats.steps += 1;
            let u2 = &u + lin.phi_sum(0.5 * h, &[(1, 0.5 * h, &fn_), (2, 0.25 * h * h, &vn)]);
            let f2 = f(&mut sys, t + 0.5 * h, &u2);
            let d2 = &f2 - &fn_ - lin.apply(&(&u2 - &u)) - &vn * (0.5 * h);
            let fd = &fn_ + &d2;
            let u3 = &u + lin.phi_sum(h, &[(1, h, &fd), (2, h * h, &vn)]);
            let f3 = f(&mut sys, t + h, &u3);
            let d3 = &f3 - &fn_ - lin.apply(&(&u3 - &u)) - &vn * h;
            let a = &d2 * 8.0 - &d3;
            let b = &d3 * 2.0 - &d2 * 8.0;
            let unew = &u + lin.phi_sum(h, &[(1, h, &fn_), (2, h * h, &vn), (3, 2.0 * h, &a), (4, 6.0 * h, &b)]);
            let e = lin.phi_sum(h, &[(4, 6.0 * h, &b)]);
            let err = ((0..n2)
                .map(|i| (e[i] / (atol * scale[i] + rtol * u[i].abs().max(unew[i].abs()))).powi(2))
                .sum::<f64>()
                / n2 as f64)
                .sqrt();
            let fac = (0.9 * err.powf(-0.25)).clamp(0.2, 4.0);
            if !(err <= 1.0 && unew.iter().all(|v| v.is_finite())) {
                stats.rejected += 1;
                h *= fac.min(0.5);
                continue;
            }
            // The method's own interpolant.
            let dense = |theta: f64| -> DVector<f64> {
                let tau = theta * h;
                &u + lin.phi_sum(tau, &[(1, tau, &fn_), (2, tau * tau, &vn), (3, 2.0 * theta.powi(3) * h, &a), (4, 6.0 * theta.powi(4) * h, &b)])
            };
            // The penetration's first change of side, scanned at 32 points and bisected.
            let active = sys.equations().contacts[0].active;
            let crossed = |x: &DVector<f64>| {
                let level = x[ex].hypot(x[ex + 1]) - clearance;
                if active { level <= 0.0 } else { level > 0.0 }
            };
            let mut event = None;
            let mut lo = 0.0;
            for k in 1..=32 {
                let th = k as f64 / 32.0;
                if crossed(&dense(th)) {
                    let mut hi = th;
                    for _ in 0..60 {
                        let mid = 0.5 * (lo + hi);
                        if mid <= lo || mid >= hi {
                            break;
                        }
                        if crossed(&dense(mid)) { hi = mid } else { lo = mid }
                    }
                    event = Some(hi);
                    break;
                }
                lo = th;
            }
            let t_cut = t + event.unwrap_or(1.0) * h;
            while next_out <= t_cut + 1e-15 && next_out <= t_end + 1e-12 {
                let x = dense((next_out - t) / h);
                times.push(next_out);
                currents.push(current(&mut sys, next_out, &x));
                next_out += dt_out;
            }
            let revolution = ((t_cut * omega / (2.0 * std::f64::consts::PI)).ceil() as usize).max(1) - 1;
            if let Some(c) = stats.per_revolution.get_mut(revolution) {
                *c += 1;
            }
            if let Some(th) = event {
                let x = dense(th);
                let on = law.law().switch(sys.contact_state_mut(0), &[x[ex], x[ex + 1]], &[x[evx], x[evx + 1]]);
                stats.impacts += usize::from(on);
                u = x;
                t = t_cut;
                h = (h * th * fac).max(1e-9);
            } else {
                u = unew;
                t += h;
                h *= fac;
            }
            h = h.min(5e-4);
            break;
        }
    }
    (times, currents, stats)
}

fn main() {
    let args: Vec<f64> = std::env::args().skip(1).map(|s| s.parse().expect("a number")).collect();
    let modal = args.first().copied().unwrap_or(1.0);
    let high = args.get(1).copied().unwrap_or(1.0);
    let revolutions = args.get(2).copied().unwrap_or(1.0);
    let mut scenario = Scenario::default();
    scenario.joint.model = JointKind::Contact;
    scenario.simulation.cycles = revolutions.max(1.0);
    scenario.simulation.mode_cutoff = Some(1e6);
    scenario.simulation.condensation_cutoff = Some(1e9);
    scenario.simulation.max_steps = Some(100_000_000);
    scenario.simulation.output_thread = false;
    let model = Model::new(&scenario).unwrap();
    let clock = std::time::Instant::now();
    let (_, current, stats) = run(&model, model.simulation.rtol, modal, high, model.simulation.duration);
    let wall = clock.elapsed().as_secs_f64();
    println!(
        "exprb43, modal scale {modal:e}, high modes {high:e}: {} steps ({} rejected) over {revolutions} revolutions, per revolution {:?}, {} impacts, {wall:.1} s",
        stats.steps, stats.rejected, stats.per_revolution, stats.impacts
    );
    // The reference over the first revolution (and 50 ms).
    let mut reference = scenario.clone();
    reference.simulation.cycles = 1.0;
    reference.simulation.rtol = 1e-11;
    let model = Model::new(&reference).unwrap();
    let run = simulate(&model, &mut |_| {}).unwrap();
    let (t, i) = (&run.series.t, &run.series.current);
    let peak = i.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let impacts = run.series.column("impacts").unwrap();
    let first = (0..t.len()).find(|&k| impacts[k] > 0.0).map_or(f64::INFINITY, |k| t[k]);
    let (mut before, mut after) = (0.0f64, 0.0f64);
    for k in 0..t.len().min(current.len()) {
        let d = (i[k] - current[k]).abs() / peak;
        if t[k] < first { before = before.max(d) } else if t[k] <= first + 0.05 { after = after.max(d) }
    }
    println!("first revolution against the rtol-1e-11 full model (peak {peak:.1} A, first impact at {first:.4} s): before {before:.1e}, 50 ms after {after:.1e} of the peak");
}
