//! Which results of a long contact run are converged: the default contact scenario
//! (flexible links, EI = 47.4e3, ζ = 0) over N revolutions at the default tolerance and
//! at a tighter one, and the statistics users read from it, as a Markdown table. A third
//! run at the default tolerance with the clearance multiplied by 1 + 1e-9, far too small a
//! change to alter the physics, moves the impact sequence onto another trajectory: its
//! differences are the noise floor of an N-revolution window.
//!
//! `cargo run --release -p linkdyn --example contact_convergence -- [REVOLUTIONS] [RTOL]`
//! (defaults 100 and 1e-10).
use linkdyn::{
    model::Model,
    scenario::{JointKind, Scenario},
    simulation::simulate,
};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let revolutions: f64 = args.get(1).map_or(Ok(100.0), |a| a.parse())?;
    let tight: f64 = args.get(2).map_or(Ok(1e-10), |a| a.parse())?;
    let mut base = Scenario::default();
    base.joint.model = JointKind::Contact;
    base.simulation.cycles = revolutions;
    base.simulation.max_steps = Some(20_000_000);
    let mut runs = Vec::new();
    let default_rtol = base.simulation.rtol;
    for (rtol, clearance_factor) in [
        (default_rtol, 1.0),
        (tight, 1.0),
        (default_rtol, 1.0 + 1e-9),
    ] {
        let mut s = base.clone();
        s.simulation.rtol = rtol;
        s.joint.clearance *= clearance_factor;
        let run = simulate(&Model::new(&s)?, &mut |_| {})?;
        eprintln!(
            "rtol {rtol:e}: {} steps, {:.2} s, {} warnings",
            run.summary.solver.steps,
            run.summary.wall_time_s,
            run.summary.warnings.len()
        );
        runs.push((rtol, run.summary));
    }
    let row = |name: &str, f: &dyn Fn(&linkdyn::output::Summary) -> f64| {
        let (a, b, p) = (f(&runs[0].1), f(&runs[1].1), f(&runs[2].1));
        let relative = |x: f64| 100.0 * (x - b) / b.abs().max(f64::MIN_POSITIVE);
        println!(
            "| {name} | {a:.4} | {b:.4} | {:+.2} % | {:+.2} % |",
            relative(a),
            relative(p) - relative(a)
        );
    };
    println!(
        "| over {revolutions} revolutions | rtol {:e} | rtol {:e} | difference | noise floor: c × (1 + 1e-9), rtol {:e}, against the first run |",
        runs[0].0, runs[1].0, runs[2].0
    );
    println!("|---|---|---|---|---|");
    let contact = |s: &linkdyn::output::Summary| s.contact.expect("contact run");
    row("mean current (A)", &|s| s.current.mean);
    row("rms current (A)", &|s| s.current.rms);
    row("impacts per revolution", &|s| {
        contact(s).impacts_per_revolution
    });
    for (k, q) in ["50", "90", "99"].iter().enumerate() {
        row(&format!("{q} % quantile of abs(i) (A)"), &|s| {
            contact(s).current_abs_quantiles[k]
        });
    }
    for (k, q) in ["50", "90", "99"].iter().enumerate() {
        row(&format!("{q} % quantile of the contact force (N)"), &|s| {
            contact(s).contact_force_quantiles[k]
        });
    }
    row("largest abs(i) (A)", &|s| {
        s.current.min.abs().max(s.current.max.abs())
    });
    row("largest contact force (N)", &|s| {
        contact(s).max_contact_force
    });
    row("wall time (s)", &|s| s.wall_time_s);
    Ok(())
}
