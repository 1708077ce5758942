//! The paper's Fig. 6 cases: rigid links and three flexural rigidities, ideal joint,
//! constant crank speed. Prints the current statistics and the ripple frequency.
//!
//! Run with `cargo run --release -p linkdyn --example fig6`.
use linkdyn::{model::Model, scenario::Scenario, simulation::simulate};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let cases = [
        ("rigid", Scenario::rigid()),
        ("EI = 2.37e3", Scenario::flexible(2.37e3)),
        ("EI = 47.4e3", Scenario::flexible(47.4e3)),
        ("EI = 47.4e6", Scenario::flexible(47.4e6)),
    ];
    println!(
        "{:<13} {:>9} {:>9} {:>9} {:>10} {:>11} {:>10} {:>9} {:>8}",
        "case",
        "i_min A",
        "i_max A",
        "i_mean A",
        "ripple A",
        "f_ripple Hz",
        "energy rel",
        "steps",
        "wall ms"
    );
    for (name, scenario) in cases {
        let model = Model::new(&scenario)?;
        let run = simulate(&model, &mut |_| {})?;
        let s = &run.summary;
        println!(
            "{:<13} {:>9.4} {:>9.4} {:>9.4} {:>10.3e} {:>11} {:>10.2e} {:>9} {:>8.1}",
            name,
            s.current.min,
            s.current.max,
            s.current.mean,
            s.current_ripple.max.abs().max(s.current_ripple.min.abs()),
            s.ripple_dominant_frequency_hz
                .map(|f| format!("{f:.1}"))
                .unwrap_or_else(|| "-".into()),
            s.energy.relative_residual,
            s.solver.accepted_steps,
            s.wall_time_s * 1e3
        );
    }
    Ok(())
}
