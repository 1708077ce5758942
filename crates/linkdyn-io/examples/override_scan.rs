//! Every documented scenario key overridden alone with each value of the property test's
//! special set and a few ordinary extremes, for every joint model and drive mode (a 0.01 s
//! span, at most 20 000 steps): prints each case that panics, fails without naming a key or
//! a physical cause, or runs with a non-finite output, and the count. The exhaustive
//! companion of the property test `tests/property.rs`, with the same rule
//! (`tests/common/overrides.rs`).
//!
//! `cargo run --release -p linkdyn-io --example override_scan` (about 15 s; prints `bad 0`).
#[path = "../tests/common/overrides.rs"]
mod overrides;

use linkdyn::scenario::fields;
use overrides::*;

fn main() {
    let extra = ["1e-6", "1e6", "-1", "1e-12", "1e12"];
    let (mut cases, mut bad) = (0, 0);
    for joint in JOINTS {
        for drive in DRIVES {
            for f in fields() {
                for v in SPECIAL_VALUES.iter().chain(&extra) {
                    cases += 1;
                    let all = case_sets(joint, drive, &[(f.key.clone(), v.to_string())]);
                    let outcome = std::panic::catch_unwind(|| check(&all))
                        .unwrap_or_else(|_| Err("panic".to_string()));
                    if let Err(why) = outcome {
                        bad += 1;
                        let why: String = why.chars().take(160).collect();
                        println!("BAD {joint} {drive} {}={v}: {why}", f.key);
                    }
                }
            }
        }
    }
    println!("{cases} cases, bad {bad}");
}
