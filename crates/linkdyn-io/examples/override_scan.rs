//! Every documented scenario key overridden alone with each of 19 valid, extreme and
//! invalid values, for every joint model and drive mode (a 0.01 s span, at most 20 000
//! steps): prints each case that panics, fails without naming a key or a physical cause,
//! or runs with a non-finite output, and the count. The exhaustive companion of the
//! property test `tests/property.rs` (which draws one to three keys at random).
//!
//! `cargo run --release -p linkdyn-io --example override_scan` (about 13 s; prints `bad 0`).
use linkdyn::model::Model;
use linkdyn::scenario::fields;
use linkdyn::simulation::simulate;
/// Whether an error message names a documented key or a physical cause.
fn explains(message: &str) -> bool {
    fields().iter().any(|f| message.contains(f.key.as_str()))
        || message.contains("t = ")
        || message.contains("θ2 = ")
}
fn main() {
    let values = [
        "0",
        "-0.0",
        "1e-300",
        "-1e-300",
        "5e-324",
        "1e300",
        "-1e300",
        "nan",
        "inf",
        "-inf",
        "\"bogus\"",
        "[]",
        "{}",
        "true",
        "1e-6",
        "1e6",
        "-1",
        "1e-12",
        "1e12",
    ];
    let mut bad = 0;
    for joint in ["ideal", "clearance-link", "contact"] {
        for drive in ["constant-speed", "closed-loop", "voltage"] {
            for f in fields() {
                for v in values {
                    let all = vec![
                        format!("joint.model=\"{joint}\""),
                        format!("drive.mode=\"{drive}\""),
                        "simulation.duration=0.01".into(),
                        "simulation.output_step=1e-3".into(),
                        "simulation.max_steps=20000".into(),
                        format!("{}={v}", f.key),
                    ];
                    let r = std::panic::catch_unwind(|| {
                        let s = match linkdyn_io::load_scenario(None, &all) {
                            Ok(s) => s,
                            Err(e) => return (explains(&e.to_string()), e.to_string()),
                        };
                        let m = match Model::new(&s) {
                            Ok(m) => m,
                            Err(e) => return (explains(&e.to_string()), e.to_string()),
                        };
                        match simulate(&m, &mut |_| {}) {
                            Err(e) => (explains(&e.to_string()), e.to_string()),
                            Ok(run) => {
                                let ok = run
                                    .series
                                    .columns()
                                    .iter()
                                    .all(|c| c.values.iter().all(|x| x.is_finite()));
                                let j = serde_json::to_string(&run.summary).unwrap();
                                let nulls = j.matches("null").count()
                                    - j.matches("\"clearance_link\":null").count()
                                    - j.matches("\"contact\":null").count()
                                    - j.matches("\"drive\":null").count()
                                    - j.matches("\"settling_time_s\":null").count()
                                    - j.matches("_hz\":null").count();
                                (ok && nulls == 0, format!("ran; nulls {nulls}"))
                            }
                        }
                    });
                    match r {
                        Ok((true, _)) => {}
                        Ok((false, m)) => {
                            bad += 1;
                            println!(
                                "BAD {joint} {drive} {}={v}: {}",
                                f.key,
                                m.chars().take(160).collect::<String>()
                            );
                        }
                        Err(_) => {
                            bad += 1;
                            println!("PANIC {joint} {drive} {}={v}", f.key);
                        }
                    }
                }
            }
        }
    }
    println!("bad {bad}");
}
