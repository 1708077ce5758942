//! Property test over the whole scenario key space: the joint model, the drive mode and one
//! to three documented keys drawn with valid, extreme and invalid values
//! (`common/overrides.rs`: 0, ±tiny, ±huge, NaN, ±inf, wrong types, empty tables, and
//! ordinary numbers over twelve decades) never panic, and either fail with a message that
//! names a scenario key or a physical cause, or run to the end with finite outputs.
//!
//! CI runs `PROPTEST_CASES` cases (default 96, a fraction of a second). A longer run:
//! `PROPTEST_CASES=100000 cargo test --release -p linkdyn-io --test property`.
#[path = "common/overrides.rs"]
mod overrides;

use linkdyn::scenario::fields;
use overrides::*;
use proptest::prelude::*;

fn value() -> impl Strategy<Value = String> {
    prop_oneof![
        prop::sample::select(SPECIAL_VALUES.to_vec()).prop_map(String::from),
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

proptest! {
    #![proptest_config(ProptestConfig {
        cases: std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(96),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn any_scenario_runs_finite_or_fails_naming_the_cause(
        joint in prop::sample::select(JOINTS.to_vec()),
        drive in prop::sample::select(DRIVES.to_vec()),
        sets in overrides(),
    ) {
        let all = case_sets(joint, drive, &sets);
        let outcome = check(&all);
        prop_assert!(outcome.is_ok(), "{all:?}: {}", outcome.unwrap_err());
    }
}
