//! The four-bar's current and coupler/rocker angles against the stored baseline of
//! `examples/four_bar_baseline.rs` (ideal and clearance-link joints over two revolutions,
//! contact over the first): to 1e-9 of the largest |value|. It holds a reworked core (the
//! mechanisms-as-data step) to the outputs of the code before it, at the same settings;
//! a deliberate change of the numerics regenerates the files with the example.

use linkdyn::model::Model;
use linkdyn::scenario::{JointKind, Scenario};
use linkdyn::simulation::simulate;

fn stored(name: &str) -> Vec<Vec<f64>> {
    let path = format!(
        "{}/tests/data/four_bar_baseline/{name}.csv",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let mut columns = vec![Vec::new(); 5];
    for line in text.lines().skip(1) {
        for (c, v) in columns.iter_mut().zip(line.split(',')) {
            c.push(v.parse::<f64>().unwrap());
        }
    }
    columns
}

#[test]
fn the_four_bar_reproduces_its_stored_baseline() {
    for (name, joint, cycles) in [
        ("ideal", JointKind::Ideal, 2.0),
        ("clearance-link", JointKind::ClearanceLink, 2.0),
        ("contact", JointKind::Contact, 1.0),
    ] {
        let mut s = Scenario::default();
        s.joint.model = joint;
        s.simulation.cycles = cycles;
        let run = simulate(&Model::new(&s).unwrap(), &mut |_| {}).unwrap();
        let r = &run.series;
        let mut reference = stored(name);
        assert_eq!(r.len(), reference[0].len(), "{name}: samples");
        // Impacts amplify round-off (a relative 1e-13 at t = 0 grows ×1e7 over the 13
        // impacts at the end of the first revolution, as it does between two orderings of
        // the same sums): the contact run is held to the samples before its first impact,
        // 96 % of the revolution, in contact all along.
        let compared = r.impacts.iter().position(|&n| n > 0.0).unwrap_or(r.len());
        for column in &mut reference {
            column.truncate(compared);
        }
        let ours = [&r.t, &r.current, &r.torque, &r.theta3, &r.theta4];
        for (column, (a, b)) in ["t", "current", "torque", "theta3", "theta4"]
            .iter()
            .zip(ours.iter().zip(&reference))
        {
            let scale = b.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            let worst = a
                .iter()
                .zip(b)
                .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()));
            assert!(
                worst <= 1e-9 * scale,
                "{name}: {column} differs by {worst:e} (1e-9 of {scale:e} allowed)"
            );
        }
    }
}
