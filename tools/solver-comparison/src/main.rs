//! Work–precision comparison of linkdyn's own Radau IIA (order 5) integrator against the
//! BDF and SDIRK (TR-BDF2, ESDIRK34) solvers of the `diffsol` crate, on the paper's three
//! flexible cases (EI = 2.37e3, 47.4e3, 47.4e6 N m²), two crank cycles, motor current
//! sampled every 2e-4 s.
//!
//! Usage: `cargo run --release [-- --quick] [--family undeformed|quasi-static]
//! [--ei VALUE] [--repeats N]`. The markdown tables go to stdout, progress to stderr.
//!
//! Every solver integrates the same first-order system `X = (y, ẏ)` of
//! `linkdyn::simulation::ConstantSpeed` from the same initial state, with the same
//! per-component absolute tolerance `atol_i = atol * scale_i` (`scale` =
//! `ConstantSpeed::state_scale`, atol = rtol) and the same output times. The error is
//! `max |i(t_k) − i_ref(t_k)|` over the output times, `i_ref` from linkdyn's `simulate` at
//! rtol = 1e-12 (cross-checked against linkdyn at 1e-11 and diffsol at 1e-10, 1e-11).

use diffsol::{
    NalgebraLU, NalgebraMat, OdeBuilder, OdeSolverMethod, OdeSolverStopReason, VectorCommon,
};
use linkdyn::integration::{OdeSystem, Radau5, RadauOptions};
use linkdyn::model::Model;
use linkdyn::scenario::{InitialDeflection, Scenario};
use linkdyn::simulation::{dense_output_step_bound, simulate, ConstantSpeed, Run};
use nalgebra::DVector;
use std::cell::{Cell, RefCell};
use std::fmt::Write as _;
use std::panic::{self, AssertUnwindSafe};
use std::time::Instant;

const EIS: [f64; 3] = [2.37e3, 47.4e3, 47.4e6];
const RTOLS: [f64; 6] = [1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9];
/// Reference tolerance. 1e-11 (the first choice) is not converged enough for the
/// tightest rows: it differs from 1e-12 by up to ~1e-5 A, where diffsol BDF at 1e-11 and
/// linkdyn at 1e-12 agree to a few 1e-6 A (see the cross-validation lines).
const REF_RTOL: f64 = 1e-12;
/// Wall-clock cap of one run (s): a run past it is reported as failed.
const CAP_S: f64 = 20.0;
/// Unit roundoff.
const UROUND: f64 = f64::EPSILON;

#[derive(Clone, Copy, Debug, PartialEq)]
enum Family {
    /// Links released straight (y = ẏ = 0), modal damping ζ = 0.002 on every mode.
    Undeformed,
    /// The paper baseline: quasi-static start, no modal damping.
    QuasiStatic,
}

impl Family {
    fn label(self) -> &'static str {
        match self {
            Family::Undeformed => "undeformed start, ζ = 0.002",
            Family::QuasiStatic => "quasi-static start, ζ = 0",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Method {
    /// linkdyn's `simulate` (all outputs sampled, energies, quadratures).
    LinkdynSimulate,
    /// Radau5 + interpolate + current: the like-for-like loop.
    LinkdynRadau {
        max_step: bool,
    },
    DiffsolBdf {
        max_step: bool,
    },
    DiffsolTrBdf2 {
        max_step: bool,
    },
    DiffsolEsdirk34 {
        max_step: bool,
    },
}

impl Method {
    fn label(self) -> String {
        let cap = |b: bool| if b { ", h ≤ h_max" } else { "" };
        match self {
            Method::LinkdynSimulate => "linkdyn `simulate` (h ≤ h_max)".into(),
            Method::LinkdynRadau { max_step } => format!("linkdyn Radau5 loop{}", cap(max_step)),
            Method::DiffsolBdf { max_step } => format!("diffsol BDF{}", cap(max_step)),
            Method::DiffsolTrBdf2 { max_step } => format!("diffsol TR-BDF2{}", cap(max_step)),
            Method::DiffsolEsdirk34 { max_step } => format!("diffsol ESDIRK34{}", cap(max_step)),
        }
    }
}

const METHODS: [Method; 8] = [
    Method::LinkdynSimulate,
    Method::LinkdynRadau { max_step: true },
    Method::LinkdynRadau { max_step: false },
    Method::DiffsolBdf { max_step: false },
    Method::DiffsolTrBdf2 { max_step: false },
    Method::DiffsolTrBdf2 { max_step: true },
    Method::DiffsolEsdirk34 { max_step: false },
    Method::DiffsolEsdirk34 { max_step: true },
];

/// BDF's steps stay far below h_max (its stability, not accuracy, limits them); with
/// `--extra` it is run with the bound too, to show that.
const EXTRA_METHODS: [Method; 1] = [Method::DiffsolBdf { max_step: true }];

/// The scenario of a family at a flexural rigidity and tolerance.
fn scenario(family: Family, ei: f64, rtol: f64) -> Scenario {
    let mut s = Scenario::flexible(ei);
    if family == Family::Undeformed {
        s.initial.deflection = InitialDeflection::Undeformed;
        s.set_all_links(|l| l.modal_damping = 0.002);
    }
    // Two crank cycles (ω = 2π rad/s), outputs every 0.2 ms: set explicitly, not taken
    // from the library defaults.
    s.simulation.duration = Some(2.0);
    s.simulation.output_step = 2e-4;
    s.simulation.rtol = rtol;
    s.simulation.atol = Some(rtol);
    s
}

/// One integration problem: model, initial state, output times, state scale.
struct Problem {
    model: Model,
    x0: Vec<f64>,
    times: Vec<f64>,
    scale: Vec<f64>,
}

/// Result of one run.
#[derive(Clone, Debug)]
struct Measurement {
    current: Vec<f64>,
    /// Accepted steps.
    accepted: usize,
    /// Rejected attempts (error test and Newton failures).
    rejected: usize,
    rhs: usize,
    jacobians: usize,
    wall_s: f64,
    /// Steps taken at each order (diffsol: BDF's variable order; SDIRK fixed).
    orders: Option<[usize; 6]>,
}

/// Current at a state (A).
fn current_at(sys: &mut ConstantSpeed, model: &Model, t: f64, x: &[f64]) -> Result<f64, String> {
    let ny = x.len() / 2;
    sys.evaluate(t, &x[..ny], &x[ny..])
        .map_err(|e| format!("at t = {t}: {e}"))?;
    Ok(model
        .motor
        .current_for_torque(sys.torque(), model.drive.speed, 0.0))
}

// ---------------------------------------------------------------------------------------
// Initial state: linkdyn's own rule (`ConstantSpeed::initial_state`), as `simulate` uses it.
// ---------------------------------------------------------------------------------------

fn initial_state(model: &Model) -> Result<Vec<f64>, String> {
    let (y, ydot) = ConstantSpeed::new(model)
        .initial_state()
        .map_err(|e| e.to_string())?;
    Ok([y, ydot].concat())
}

// ---------------------------------------------------------------------------------------
// Runners
// ---------------------------------------------------------------------------------------

/// Payload of the panic that aborts a `simulate` past the cap.
struct Timeout;

fn run_simulate(model: &Model, cap: f64) -> Result<(Run, f64), String> {
    let start = Instant::now();
    let result = panic::catch_unwind(AssertUnwindSafe(|| {
        simulate(model, &mut |_| {
            if start.elapsed().as_secs_f64() > cap {
                panic::panic_any(Timeout);
            }
        })
    }));
    let wall = start.elapsed().as_secs_f64();
    match result {
        Ok(Ok(run)) => Ok((run, wall)),
        Ok(Err(e)) => Err(e.to_string()),
        Err(payload) if payload.is::<Timeout>() => Err(format!("> {cap} s")),
        Err(_) => Err("panicked".into()),
    }
}

fn measure_simulate(p: &Problem, rtol: f64) -> Result<Measurement, String> {
    let mut model = p.model.clone();
    model.simulation.rtol = rtol;
    model.simulation.atol = rtol;
    let (run, wall) = run_simulate(&model, CAP_S)?;
    let s = run.summary.solver;
    Ok(Measurement {
        current: run.series.current,
        accepted: s.accepted_steps,
        rejected: s.rejected_steps,
        rhs: s.rhs_evaluations,
        jacobians: s.jacobian_evaluations,
        wall_s: wall,
        orders: None,
    })
}

fn measure_radau(p: &Problem, rtol: f64, max_step: bool) -> Result<Measurement, String> {
    let model = &p.model;
    let start = Instant::now();
    let sys = ConstantSpeed::new(model);
    let nx = sys.dimension();
    let options = RadauOptions {
        rtol,
        atol: rtol,
        scale: Some(DVector::from_column_slice(&p.scale)),
        max_step: if max_step {
            dense_output_step_bound(rtol, model.drive.speed)
        } else {
            f64::INFINITY
        },
        ..RadauOptions::default()
    };
    let mut solver = Radau5::new(sys, 0.0, DVector::from_column_slice(&p.x0), options)
        .map_err(|e| e.to_string())?;
    let times = &p.times;
    let end = *times.last().unwrap();
    let mut current = Vec::with_capacity(times.len());
    current.push(current_at(solver.system_mut(), model, 0.0, &p.x0)?);
    let mut dense = DVector::zeros(nx);
    let mut next = 1;
    while next < times.len() {
        let t_new = solver.step(end).map_err(|e| e.to_string())?;
        while next < times.len() && times[next] <= t_new {
            solver.interpolate(times[next], &mut dense);
            let i = current_at(solver.system_mut(), model, times[next], dense.as_slice())?;
            current.push(i);
            next += 1;
        }
        if start.elapsed().as_secs_f64() > CAP_S {
            return Err(format!("> {CAP_S} s at t = {t_new:.3}"));
        }
    }
    let wall_s = start.elapsed().as_secs_f64();
    let s = solver.stats();
    Ok(Measurement {
        current,
        accepted: s.accepted,
        rejected: s.rejected,
        rhs: s.rhs_evaluations,
        jacobians: s.jacobian_evaluations,
        wall_s,
        orders: None,
    })
}

#[derive(Clone, Copy)]
enum DsKind {
    Bdf,
    TrBdf2,
    Esdirk34,
}

/// Steps a diffsol solver to the end, sampling the current at the output times. With a
/// step bound, whenever the proposed step exceeds it a stop time is set at t + h_max
/// (diffsol has no max-step option; a stop time shortens the step to land on it, and BDF
/// rescales its difference table, keeping its order).
macro_rules! drive {
    ($solver:expr, $p:expr, $sys:expr, $h_max:expr, $start:expr) => {{
        let mut solver = $solver.map_err(|e| e.to_string())?;
        let p: &Problem = $p;
        let times = &p.times;
        let end = *times.last().unwrap();
        let h_max: f64 = $h_max;
        let mut current = Vec::with_capacity(times.len());
        current.push(current_at(&mut $sys.borrow_mut(), &p.model, 0.0, &p.x0)?);
        solver.set_stop_time(end).map_err(|e| e.to_string())?;
        let mut y = solver.state().y.clone();
        let mut orders = [0usize; 6];
        let mut next = 1;
        loop {
            {
                let st = solver.state();
                let (t, h) = (st.t, st.h);
                if h > h_max && t + h_max < end * (1.0 - 1e-12) {
                    solver.set_stop_time(t + h_max).map_err(|e| e.to_string())?;
                }
            }
            let reason = solver.step().map_err(|e| e.to_string())?;
            orders[solver.order().min(5)] += 1;
            let t_new = solver.state().t;
            while next < times.len() && times[next] <= t_new {
                solver
                    .interpolate_inplace(times[next], &mut y)
                    .map_err(|e| e.to_string())?;
                let x = y.inner().as_slice();
                let i = current_at(&mut $sys.borrow_mut(), &p.model, times[next], x)?;
                current.push(i);
                next += 1;
            }
            if let OdeSolverStopReason::TstopReached = reason {
                if next >= times.len() {
                    break;
                }
                solver.set_stop_time(end).map_err(|e| e.to_string())?;
            }
            if $start.elapsed().as_secs_f64() > CAP_S {
                return Err(format!("> {CAP_S} s at t = {t_new:.3}"));
            }
        }
        let st = solver.get_statistics().clone();
        (current, st, orders)
    }};
}

fn measure_diffsol(
    p: &Problem,
    rtol: f64,
    kind: DsKind,
    max_step: bool,
) -> Result<Measurement, String> {
    let model = &p.model;
    let nx = p.x0.len();
    let ny = nx / 2;
    let sys = RefCell::new(ConstantSpeed::new(model));
    let probe = RefCell::new(ConstantSpeed::new(model));
    let rhs_count = Cell::new(0usize);
    let jvp_count = Cell::new(0usize);
    let eval = |x: &[f64], t: f64, out: &mut [f64]| {
        rhs_count.set(rhs_count.get() + 1);
        let mut s = sys.borrow_mut();
        match s.evaluate(t, &x[..ny], &x[ny..]) {
            Ok(()) => {
                out[..ny].copy_from_slice(&x[ny..]);
                out[ny..].copy_from_slice(s.accelerations());
            }
            Err(_) => out.fill(f64::NAN),
        }
    };
    // f(t, x) at the last Jacobian point, so that the n columns of a finite-difference
    // Jacobian cost n + 1 evaluations (as linkdyn's own).
    let cache = RefCell::new((f64::NAN, vec![f64::NAN; nx], vec![0.0; nx], vec![0.0; nx]));
    let scale = &p.scale;
    let jvp = |x: &[f64], _p: &[f64], t: f64, v: &[f64], out: &mut [f64]| {
        jvp_count.set(jvp_count.get() + 1);
        let mut c = cache.borrow_mut();
        let (ct, cx, f0, fp) = &mut *c;
        if *ct != t || cx.as_slice() != x {
            eval(x, t, f0);
            *ct = t;
            cx.copy_from_slice(x);
        }
        let nonzero: Vec<usize> = (0..nx).filter(|&i| v[i] != 0.0).collect();
        if nonzero.is_empty() {
            out.fill(0.0);
            return;
        }
        // linkdyn's perturbation for a unit column; a scaled sqrt(u) step otherwise.
        let eps = if nonzero.len() == 1 {
            let j = nonzero[0];
            let s = scale[j];
            let r = x[j].abs() / s;
            s * (UROUND * r.max(1e-5) * r.max(1.0)).sqrt() / v[j].abs()
        } else {
            let xn = (0..nx).map(|i| x[i].abs() / scale[i]).fold(1.0, f64::max);
            let vn = (0..nx).map(|i| v[i].abs() / scale[i]).fold(0.0, f64::max);
            UROUND.sqrt() * xn / vn
        };
        let xp: Vec<f64> = (0..nx).map(|i| x[i] + eps * v[i]).collect();
        eval(&xp, t, fp);
        for i in 0..nx {
            out[i] = (fp[i] - f0[i]) / eps;
        }
    };
    let atol: Vec<f64> = p.scale.iter().map(|s| rtol * s).collect();
    let x0 = p.x0.clone();
    let mut problem = OdeBuilder::<NalgebraMat<f64>>::new()
        .rtol(rtol)
        .atol(atol)
        .rhs_implicit(
            |x: &[f64], _p: &[f64], t: f64, y: &mut [f64]| eval(x, t, y),
            jvp,
        )
        .init(
            move |_p: &[f64], _t: f64, y: &mut [f64]| y.copy_from_slice(&x0),
            nx,
        )
        .build()
        .map_err(|e| e.to_string())?;
    problem.ode_options.max_number_timesteps = 100_000_000;
    let h_max = if max_step {
        dense_output_step_bound(rtol, model.drive.speed)
    } else {
        f64::INFINITY
    };
    let start = Instant::now();
    let outcome = panic::catch_unwind(AssertUnwindSafe(
        || -> Result<(Vec<f64>, diffsol::ode_solver::OdeSolverStatistics, [usize; 6]), String> {
            Ok(match kind {
                DsKind::Bdf => drive!(problem.bdf::<NalgebraLU<f64>>(), p, probe, h_max, start),
                DsKind::TrBdf2 => {
                    drive!(problem.tr_bdf2::<NalgebraLU<f64>>(), p, probe, h_max, start)
                }
                DsKind::Esdirk34 => {
                    drive!(problem.esdirk34::<NalgebraLU<f64>>(), p, probe, h_max, start)
                }
            })
        },
    ));
    let wall_s = start.elapsed().as_secs_f64();
    let (current, st, orders) = match outcome {
        Ok(r) => r?,
        Err(_) => return Err("panicked".into()),
    };
    if current.iter().any(|i| !i.is_finite()) {
        return Err("non-finite current".into());
    }
    Ok(Measurement {
        current,
        accepted: st.number_of_steps,
        rejected: st.number_of_error_test_failures + st.number_of_nonlinear_solver_fails,
        rhs: rhs_count.get(),
        jacobians: jvp_count.get() / nx,
        wall_s,
        orders: Some(orders),
    })
}

fn measure_once(p: &Problem, method: Method, rtol: f64) -> Result<Measurement, String> {
    match method {
        Method::LinkdynSimulate => measure_simulate(p, rtol),
        Method::LinkdynRadau { max_step } => measure_radau(p, rtol, max_step),
        Method::DiffsolBdf { max_step } => measure_diffsol(p, rtol, DsKind::Bdf, max_step),
        Method::DiffsolTrBdf2 { max_step } => measure_diffsol(p, rtol, DsKind::TrBdf2, max_step),
        Method::DiffsolEsdirk34 { max_step } => {
            measure_diffsol(p, rtol, DsKind::Esdirk34, max_step)
        }
    }
}

/// Median wall time of `repeats` runs (the first run's counters and current); runs of
/// more than 1 s are repeated 3 times, of more than 5 s once.
fn measure(
    p: &Problem,
    method: Method,
    rtol: f64,
    repeats: usize,
) -> Result<(Measurement, usize), String> {
    let first = measure_once(p, method, rtol)?;
    let repeats = if first.wall_s > 5.0 {
        1
    } else if first.wall_s > 1.0 {
        repeats.min(3)
    } else {
        repeats
    };
    let mut walls = vec![first.wall_s];
    for _ in 1..repeats {
        walls.push(measure_once(p, method, rtol)?.wall_s);
    }
    walls.sort_by(|a, b| a.partial_cmp(b).unwrap());
    Ok((
        Measurement {
            wall_s: walls[walls.len() / 2],
            ..first
        },
        repeats,
    ))
}

fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len(), "sample counts differ");
    a.iter()
        .zip(b)
        .fold(0.0, |m: f64, (x, y)| m.max((x - y).abs()))
}

// ---------------------------------------------------------------------------------------
// Main
// ---------------------------------------------------------------------------------------

struct Args {
    families: Vec<Family>,
    eis: Vec<f64>,
    rtols: Vec<f64>,
    repeats: usize,
    extra: bool,
}

fn parse_args() -> Args {
    let mut args = Args {
        families: vec![Family::Undeformed, Family::QuasiStatic],
        eis: EIS.to_vec(),
        rtols: RTOLS.to_vec(),
        repeats: 5,
        extra: false,
    };
    let mut it = std::env::args().skip(1);
    while let Some(a) = it.next() {
        match a.as_str() {
            "--quick" => args.repeats = 1,
            "--extra" => args.extra = true,
            "--repeats" => args.repeats = it.next().unwrap().parse().unwrap(),
            "--ei" => args.eis = vec![it.next().unwrap().parse().unwrap()],
            "--rtol" => args.rtols = vec![it.next().unwrap().parse().unwrap()],
            "--family" => {
                args.families = vec![match it.next().unwrap().as_str() {
                    "undeformed" => Family::Undeformed,
                    "quasi-static" => Family::QuasiStatic,
                    f => panic!("unknown family {f}"),
                }]
            }
            other => panic!("unknown argument {other}"),
        }
    }
    args
}

fn main() {
    let args = parse_args();
    // Keep the timeout panics quiet.
    let default_hook = panic::take_hook();
    panic::set_hook(Box::new(move |info| {
        if !info.payload().is::<Timeout>() {
            default_hook(info);
        }
    }));
    let mut methods = METHODS.to_vec();
    if args.extra {
        methods.extend_from_slice(&EXTRA_METHODS);
    }
    let mut md = String::new();
    for &family in &args.families {
        for &ei in &args.eis {
            let reference_model = Model::new(&scenario(family, ei, REF_RTOL)).unwrap();
            eprintln!(
                "[{}] EI = {ei:e}: reference at rtol {REF_RTOL:e}",
                family.label()
            );
            let (reference, ref_wall) = run_simulate(&reference_model, f64::INFINITY).unwrap();
            let i_ref = reference.series.current.clone();
            let x0 = initial_state(&reference_model).unwrap();
            let ny = x0.len() / 2;
            // y(0) against the q columns of linkdyn's own output at t = 0.
            let y0_check = reference
                .series
                .modal
                .iter()
                .zip(&x0[..ny])
                .fold(0.0, |m: f64, ((_, col), y)| m.max((col[0] - y).abs()));
            let scale = ConstantSpeed::new(&reference_model)
                .state_scale()
                .as_slice()
                .to_vec();
            let problem = Problem {
                model: reference_model,
                x0,
                times: reference.series.t.clone(),
                scale,
            };
            let rs = reference.summary.solver;
            let _ = writeln!(
                md,
                "\n### EI = {ei:.3e} N m² — {}\n\nReference: linkdyn `simulate`, rtol = atol = \
                 {REF_RTOL:e}: {} accepted steps, {} rhs evaluations, {:.2} s; current range \
                 [{:.4}, {:.4}] A; {} samples. Initial state rebuilt here: max |y(0) − q(0)| = \
                 {y0_check:.1e} against the reference's q columns.\n",
                family.label(),
                rs.accepted_steps,
                rs.rhs_evaluations,
                ref_wall,
                reference.summary.current.min,
                reference.summary.current.max,
                i_ref.len(),
            );
            // Cross-validation at tight tolerances.
            let mut checks = Vec::new();
            for (method, rtol) in [
                (Method::LinkdynRadau { max_step: true }, REF_RTOL),
                (Method::LinkdynRadau { max_step: true }, 1e-11),
                (Method::DiffsolBdf { max_step: false }, 1e-10),
                (Method::DiffsolBdf { max_step: false }, 1e-11),
                (Method::DiffsolEsdirk34 { max_step: false }, 1e-10),
                (Method::DiffsolTrBdf2 { max_step: false }, 1e-10),
            ] {
                eprintln!("  check {} at {rtol:e}", method.label());
                let text = match measure_once(&problem, method, rtol) {
                    Ok(m) => format!(
                        "{:.2e} A ({:.2} s, {} steps)",
                        max_abs_diff(&m.current, &i_ref),
                        m.wall_s,
                        m.accepted
                    ),
                    Err(e) => format!("failed: {e}"),
                };
                checks.push(format!("- {} at rtol {rtol:e}: {text}", method.label()));
            }
            let _ = writeln!(
                md,
                "Cross-validation, max |i − i_ref|:\n\n{}\n",
                checks.join("\n")
            );
            let _ = writeln!(
                md,
                "| solver | rtol | max \\|i − i_ref\\| (A) | wall (ms) | steps (rej.) | rhs evals | Jacobians |\n|---|---|---|---|---|---|---|"
            );
            let mut order_notes = Vec::new();
            for &method in &methods {
                for &rtol in &args.rtols {
                    eprintln!("  {} rtol {rtol:e}", method.label());
                    let row = match measure(&problem, method, rtol, args.repeats) {
                        Ok((m, runs)) => {
                            if let (Method::DiffsolBdf { max_step: false }, Some(o)) =
                                (method, m.orders)
                            {
                                let total: usize = o.iter().sum();
                                let shares: Vec<String> = (1..6)
                                    .map(|k| {
                                        format!("{k}: {:.0} %", 100.0 * o[k] as f64 / total as f64)
                                    })
                                    .collect();
                                order_notes.push(format!("rtol {rtol:.0e}: {}", shares.join(", ")));
                            }
                            format!(
                                "| {} | {rtol:.0e} | {:.2e} | {:.1}{} | {} ({}) | {} | {} |",
                                method.label(),
                                max_abs_diff(&m.current, &i_ref),
                                1e3 * m.wall_s,
                                if runs < args.repeats {
                                    format!(" ({runs}×)")
                                } else {
                                    String::new()
                                },
                                m.accepted,
                                m.rejected,
                                m.rhs,
                                m.jacobians
                            )
                        }
                        Err(e) => format!(
                            "| {} | {rtol:.0e} | **failed**: {e} | | | | |",
                            method.label()
                        ),
                    };
                    eprintln!("    {row}");
                    let _ = writeln!(md, "{row}");
                }
            }
            if !order_notes.is_empty() {
                let _ = writeln!(
                    md,
                    "\nBDF steps by order (share of accepted steps): {}.",
                    order_notes.join("; ")
                );
            }
            print!("{md}");
            md.clear();
        }
    }
}
