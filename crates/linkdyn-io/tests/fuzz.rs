//! The scenario parser under seeded random input (`tests/common/fuzz.rs`): random bytes,
//! mutations of the baseline file and generated documents. 3 000 inputs here (a few
//! seconds); `cargo run --release -p linkdyn-io --example fuzz_scenario -- 1000000` runs
//! a million.
#[path = "common/fuzz.rs"]
mod fuzz;

/// Every input returns with a scenario or a proper error, and the three kinds of input
/// reach every outcome: valid scenarios, parser errors and validation errors (a fuzzer
/// that only produced syntax errors would test nothing past the TOML reader).
#[test]
fn the_parser_never_panics_and_every_error_has_a_message() {
    let r = fuzz::run(0x1edd_2026, 3000);
    assert_eq!(r.total(), 3000);
    assert!(
        r.failures.is_empty(),
        "{} of 3000 inputs failed; first: {:?}",
        r.failures.len(),
        r.failures.first()
    );
    for (what, n) in [
        ("valid", r.valid),
        ("parser errors", r.parser_errors),
        ("model errors", r.model_errors),
    ] {
        assert!(n >= 100, "only {n} {what} in 3000 inputs");
    }
}
