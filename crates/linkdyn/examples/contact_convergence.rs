//! Which results of a long contact run are converged, against the model the scenario
//! describes: the default contact scenario (flexible links, EI = 47.4e3, ζ as given) over N
//! revolutions at the default settings, and the full model (every mode resolved by
//! five-stage Radau IIA, none condensed), each an ensemble of runs whose clearances differ
//! by k × 1e-9 of it (k = 0, 1, …): far too small a change to alter the physics, it moves
//! the impact sequence onto another trajectory of the same attractor, so the spread of an
//! ensemble is the noise floor of one N-revolution window. Prints the statistics users read
//! from a contact run as a Markdown table: each ensemble's mean and spread, and the
//! difference of the means with its standard error.
//!
//! The full model leaves out the crank's modes (`links.crank.modes = 0`): no joint law
//! reaches them, they change the current by 5e-10 of its peak (the test
//! `the_automatic_condensation_takes_only_the_unreached_bodies`), and resolving the
//! third (57 kHz) would double the reference's cost.
//!
//! `cargo run --release -p linkdyn --example contact_convergence -- [REVOLUTIONS] [ZETA] [FULL RUNS] [DEFAULT RUNS]`
//! (defaults 100, 0, 4 and 6; the full model takes 1–2.5 minutes for 100 revolutions, the
//! default about a minute).
use linkdyn::{
    model::Model,
    output::Summary,
    scenario::{JointKind, Scenario},
    simulation::simulate,
};

/// The statistics of the table: name and how to read it from a summary.
type Statistic = (&'static str, fn(&Summary) -> f64);

fn contact(s: &Summary) -> linkdyn::output::ContactSummary {
    s.contact.expect("a contact run")
}

const STATISTICS: [Statistic; 9] = [
    ("mean current (A)", |s| s.current.mean),
    ("rms current (A)", |s| s.current.rms),
    ("impacts per revolution", |s| {
        contact(s).impacts_per_revolution
    }),
    ("50 % quantile of abs(i) (A)", |s| {
        contact(s).current_abs_quantiles[0]
    }),
    ("90 % quantile of abs(i) (A)", |s| {
        contact(s).current_abs_quantiles[1]
    }),
    ("99 % quantile of abs(i) (A)", |s| {
        contact(s).current_abs_quantiles[2]
    }),
    ("50 % quantile of the contact force (N)", |s| {
        contact(s).contact_force_quantiles[0]
    }),
    ("90 % quantile of the contact force (N)", |s| {
        contact(s).contact_force_quantiles[1]
    }),
    ("99 % quantile of the contact force (N)", |s| {
        contact(s).contact_force_quantiles[2]
    }),
];

/// Mean and sample standard deviation.
fn mean_sd(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
    (mean, var.sqrt())
}

fn ensemble(
    base: &Scenario,
    runs: usize,
    label: &str,
) -> Result<Vec<Summary>, Box<dyn std::error::Error>> {
    let mut out = Vec::new();
    for k in 0..runs {
        let mut s = base.clone();
        s.joint.clearance *= 1.0 + k as f64 * 1e-9;
        let run = simulate(&Model::new(&s)?, &mut |_| {})?;
        eprintln!(
            "{label} k = {k}: {} steps, {:.1} s, {} warnings",
            run.summary.solver.steps,
            run.summary.wall_time_s,
            run.summary.warnings.len()
        );
        out.push(run.summary);
    }
    Ok(out)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let revolutions: f64 = args.get(1).map_or(Ok(100.0), |a| a.parse())?;
    let zeta: f64 = args.get(2).map_or(Ok(0.0), |a| a.parse())?;
    let full_runs: usize = args.get(3).map_or(Ok(4), |a| a.parse())?;
    let default_runs: usize = args.get(4).map_or(Ok(6), |a| a.parse())?;
    let mut base = Scenario::default();
    base.joint.model = JointKind::Contact;
    base.simulation.cycles = revolutions;
    base.simulation.output_thread = false;
    for link in [
        &mut base.links.crank,
        &mut base.links.coupler,
        &mut base.links.rocker,
    ] {
        link.modal_damping = zeta;
    }
    let mut full = base.clone();
    full.links.crank.modes = 0;
    full.simulation.mode_cutoff = Some(1e6);
    full.simulation.condensation_cutoff = Some(1e9);
    full.simulation.max_steps = Some(1_000_000_000);
    let full = ensemble(&full, full_runs, "full model")?;
    let default = ensemble(&base, default_runs, "default")?;
    println!(
        "| over {revolutions} revolutions, ζ = {zeta} | full model: mean of {full_runs} | spread of one run (sd) | default: mean of {default_runs} | spread (sd) | default − full | its standard error |"
    );
    println!("|---|---|---|---|---|---|---|");
    for (name, f) in STATISTICS {
        let a: Vec<f64> = full.iter().map(f).collect();
        let b: Vec<f64> = default.iter().map(f).collect();
        let ((ma, sa), (mb, sb)) = (mean_sd(&a), mean_sd(&b));
        let se = ((sa * sa / a.len() as f64) + (sb * sb / b.len() as f64)).sqrt();
        println!(
            "| {name} | {ma:.4} | {:.2} % | {mb:.4} | {:.2} % | {:+.2} % | {:.2} % |",
            100.0 * sa / ma,
            100.0 * sb / mb,
            100.0 * (mb - ma) / ma,
            100.0 * se / ma
        );
    }
    let steps =
        |v: &[Summary]| v.iter().map(|s| s.solver.steps as f64).sum::<f64>() / v.len() as f64;
    println!(
        "\n(full model: {:.0} steps a run on average; default: {:.0})",
        steps(&full),
        steps(&default)
    );
    Ok(())
}
