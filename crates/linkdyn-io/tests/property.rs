//! Property test over the whole scenario key space: scenarios from `--set` overrides of
//! one to three documented keys with valid, extreme and invalid values (0, ±tiny, ±huge,
//! NaN, ±inf, wrong types, empty arrays and tables) never panic, and either fail with a
//! message that names a scenario key or a physical cause (a time, a crank angle), or run
//! to the end with finite outputs.
//!
//! Each run is short (a span of 0.01 s, at most 20 000 steps) unless a drawn key overrides
//! that; CI runs `PROPTEST_CASES` cases (default 96, about a minute in the test profile).
//! A longer run: `PROPTEST_CASES=100000 cargo test --release -p linkdyn-io --test property`.
use linkdyn::model::Model;
use linkdyn::scenario::fields;
use linkdyn::simulation::simulate;
use proptest::prelude::*;

fn value() -> impl Strategy<Value = String> {
    prop_oneof![
        prop::sample::select(vec![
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
            "[[0, 24], [1]]",
            "[[0, 24], [1, 12]]",
            "\"contact\"",
            "\"clearance-link\"",
            "\"closed-loop\"",
            "\"voltage\"",
            "\"undeformed\"",
            "\"rest\"",
            "\"radau\"",
            "\"crossed\"",
            "\"flores\"",
            "\"centred\"",
        ])
        .prop_map(String::from),
        // Ordinary numbers over twelve decades, either sign.
        (-6i32..=6, any::<bool>(), 1u32..10)
            .prop_map(|(e, neg, m)| format!("{}{m}e{e}", if neg { "-" } else { "" })),
        // Small integers (mode counts, step limits).
        (0u32..6).prop_map(|k| k.to_string()),
    ]
}

fn overrides() -> impl Strategy<Value = Vec<(String, String)>> {
    let keys: Vec<String> = fields().into_iter().map(|f| f.key).collect();
    prop::collection::vec((prop::sample::select(keys), value()), 1..=3)
}

/// The summary entries that may be absent (`null`).
const OPTIONAL: [&str; 6] = [
    "clearance_link",
    "contact",
    "drive",
    "settling_time_s",
    "ripple_dominant_frequency_hz",
    "mode_cutoff_hz",
];

/// Paths of the `null` values of `v` outside [`OPTIONAL`] entries.
fn unexpected_nulls(v: &serde_json::Value, path: &str) -> Vec<String> {
    match v {
        serde_json::Value::Null => vec![path.to_string()],
        serde_json::Value::Array(a) => a
            .iter()
            .enumerate()
            .flat_map(|(k, x)| unexpected_nulls(x, &format!("{path}[{k}]")))
            .collect(),
        serde_json::Value::Object(o) => o
            .iter()
            .filter(|(k, x)| !(x.is_null() && OPTIONAL.contains(&k.as_str())))
            .flat_map(|(k, x)| unexpected_nulls(x, &format!("{path}.{k}")))
            .collect(),
        _ => Vec::new(),
    }
}

/// Whether an error message names a documented key or a physical cause.
fn explains(message: &str) -> bool {
    fields().iter().any(|f| message.contains(f.key.as_str()))
        || message.contains("t = ")
        || message.contains("θ2 = ")
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(96),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn any_scenario_runs_finite_or_fails_naming_the_cause(
        joint in prop::sample::select(vec!["ideal", "clearance-link", "contact"]),
        drive in prop::sample::select(vec!["constant-speed", "closed-loop", "voltage"]),
        sets in overrides(),
    ) {
        // Every joint and drive (so every integrator), then the drawn overrides.
        let mut all = vec![
            format!("joint.model=\"{joint}\""),
            format!("drive.mode=\"{drive}\""),
            "simulation.duration=0.01".to_string(),
            "simulation.output_step=1e-3".to_string(),
            "simulation.max_steps=20000".to_string(),
        ];
        all.extend(sets.iter().map(|(k, v)| format!("{k}={v}")));
        let scenario = match linkdyn_io::load_scenario(None, &all) {
            Ok(s) => s,
            Err(e) => {
                let m = e.to_string();
                prop_assert!(explains(&m), "{all:?}: {m}");
                return Ok(());
            }
        };
        let model = match Model::new(&scenario) {
            Ok(m) => m,
            Err(e) => {
                let m = e.to_string();
                prop_assert!(explains(&m), "{all:?}: {m}");
                return Ok(());
            }
        };
        match simulate(&model, &mut |_| {}) {
            Err(e) => {
                let m = e.to_string();
                prop_assert!(explains(&m), "{all:?}: {m}");
            }
            Ok(run) => {
                for c in run.series.columns() {
                    prop_assert!(c.values.iter().all(|v| v.is_finite()), "{all:?}: {}", c.name);
                }
                // serde_json writes a non-finite f64 as null: only the optional entries may be.
                let json = serde_json::to_value(&run.summary).unwrap();
                let nulls = unexpected_nulls(&json, "summary");
                prop_assert!(nulls.is_empty(), "{all:?}: null at {nulls:?}");
            }
        }
    }
}
