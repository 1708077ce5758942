//! The four-bar's outputs as the code computes them today, stored as the baseline that a
//! change of the core must reproduce (issue "mechanisms as data": the four-bar built
//! through a new core must give the same current to 1e-9 relative at the same settings).
//!
//! `cargo run --release -p linkdyn --example four_bar_baseline -- crates/linkdyn/tests/data/four_bar_baseline`
//!
//! writes `ideal.csv`, `clearance-link.csv` (the baseline scenario, two revolutions) and
//! `contact.csv` (first revolution: later, impacts amplify round-off), each with the
//! columns `t, current, torque, theta3, theta4`. Rerun it only when a change of the
//! numerics is deliberate, and say so in the commit.
use linkdyn::{
    model::Model,
    scenario::{JointKind, Scenario},
    simulation::simulate,
};
use std::io::Write;

/// The baseline cases: name, joint model, revolutions.
pub const CASES: [(&str, JointKind, f64); 3] = [
    ("ideal", JointKind::Ideal, 2.0),
    ("clearance-link", JointKind::ClearanceLink, 2.0),
    ("contact", JointKind::Contact, 1.0),
];

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::path::PathBuf::from(
        std::env::args()
            .nth(1)
            .ok_or("usage: four_bar_baseline DIR")?,
    );
    std::fs::create_dir_all(&dir)?;
    for (name, joint, cycles) in CASES {
        let mut s = Scenario::default();
        s.joint.model = joint;
        s.simulation.cycles = cycles;
        let run = simulate(&Model::new(&s)?, &mut |_| {})?;
        let r = &run.series;
        let mut out =
            std::io::BufWriter::new(std::fs::File::create(dir.join(format!("{name}.csv")))?);
        writeln!(out, "t,current,torque,theta3,theta4")?;
        let mut b = ryu::Buffer::new();
        for k in 0..r.len() {
            let row: Vec<String> = [r.t[k], r.current[k], r.torque[k], r.theta3[k], r.theta4[k]]
                .iter()
                .map(|v| b.format(*v).to_string())
                .collect();
            writeln!(out, "{}", row.join(","))?;
        }
        println!("{name}: {} samples", r.len());
    }
    Ok(())
}
