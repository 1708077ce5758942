//! The scenario parser's fuzz loop, long: `cargo run --release -p linkdyn-io --example
//! fuzz_scenario -- [COUNT] [SEED]` (default 100 000 inputs, seed 1). Prints each input
//! that panicked or failed without a proper message, then the counts; the same generator
//! and rule as the bounded test `tests/fuzz.rs` (`tests/common/fuzz.rs`).
#[path = "../tests/common/fuzz.rs"]
mod fuzz;

fn main() {
    let mut args = std::env::args().skip(1);
    let count = args.next().and_then(|a| a.parse().ok()).unwrap_or(100_000);
    let seed = args.next().and_then(|a| a.parse().ok()).unwrap_or(1);
    let start = std::time::Instant::now();
    let r = fuzz::run(seed, count);
    for (text, why) in &r.failures {
        let shown: String = text.chars().take(200).collect();
        println!("BAD ({why}): {shown:?}");
    }
    println!(
        "{} inputs (seed {seed}) in {:.1} s: {} valid, {} parser errors, {} validation errors, bad {}",
        r.total(),
        start.elapsed().as_secs_f64(),
        r.valid,
        r.parser_errors,
        r.model_errors,
        r.failures.len()
    );
}
