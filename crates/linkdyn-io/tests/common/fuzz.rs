//! Fuzzing the scenario parser, shared by the bounded test (`tests/fuzz.rs`) and the long
//! run (`examples/fuzz_scenario.rs`): seeded inputs of four kinds go through
//! [`linkdyn_io::parse_scenario`] and, when they parse, through the model's validation
//! ([`linkdyn::model::Model::new`]). Each must return (no panic, no hang) with either a
//! scenario, or an error whose message is non-empty, shorter than
//! the input plus 2 000 characters (an error never echoes a huge input), that names the
//! file, a scenario key or the mechanism.
//!
//! - random bytes (made valid UTF-8, as a file read as text would be refused otherwise);
//! - mutations of the commented baseline (`linkdyn scenario`): a range deleted, repeated
//!   or moved, random TOML punctuation inserted, a number replaced by an extreme one;
//! - generated documents: random keys (documented, misspelt, nested too deep) with random
//!   values (numbers at the edges of f64, strings, arrays, inline tables, dates);
//! - documented keys set to numbers of every scale (what reaches the validation).
#![allow(dead_code)]
use linkdyn::model::Model;
use linkdyn::scenario::fields;
use linkdyn_io::{commented_baseline, parse_scenario};

/// SplitMix64: a small seeded generator (the inputs must be reproducible from the seed).
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng(seed)
    }

    pub fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `0..n` (n > 0).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }

    pub fn pick<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        &items[self.below(items.len())]
    }
}

const PUNCTUATION: &[&str] = &[
    "[", "]", "[[", "]]", "=", ".", "\"", "'", "\"\"\"", "#", "\n", "{", "}", ",", " ", "\\", "\t",
    "\r\n", "+", "-", "_", "e", "0x", "inf", "nan", "é", "\u{0}", "\u{feff}",
];

const NUMBERS: &[&str] = &[
    "0",
    "-0.0",
    "1e-320",
    "5e-324",
    "1e308",
    "1.8e308",
    "1e400",
    "-1e400",
    "nan",
    "+inf",
    "-inf",
    "9223372036854775807",
    "9223372036854775808",
    "-9223372036854775809",
    "0x7f",
    "0o17",
    "0b101",
    "1_000",
    "1__0",
    "01",
    "1.",
    ".5",
    "1e",
    "-",
    "true",
    "\"7\"",
    "[]",
    "{}",
    "1979-05-27T07:32:00Z",
];

const FLOATS: &[&str] = &[
    "0.0", "-0.0", "-1.0", "1e-320", "1e-30", "1e-7", "0.5", "3.0", "1e7", "1e30", "1e300",
    "-1e300", "nan", "inf", "-inf", "2", "-3", "1000001",
];

/// Documented keys set to numbers of every scale (valid TOML, mostly well typed): what
/// reaches the model's validation.
fn numeric_overrides(rng: &mut Rng, keys: &[String]) -> String {
    (0..1 + rng.below(3))
        .map(|_| format!("{} = {}\n", rng.pick(keys), rng.pick(FLOATS)))
        .collect()
}

fn random_bytes(rng: &mut Rng) -> String {
    let len = rng.below(400);
    let bytes: Vec<u8> = (0..len).map(|_| rng.next() as u8).collect();
    String::from_utf8_lossy(&bytes).into_owned()
}

fn mutate_baseline(rng: &mut Rng, base: &str) -> String {
    let mut chars: Vec<char> = base.chars().collect();
    for _ in 0..1 + rng.below(4) {
        let n = chars.len().max(1);
        let (a, b) = {
            let a = rng.below(n);
            (a, (a + rng.below(200)).min(chars.len()))
        };
        match rng.below(5) {
            0 => {
                chars.drain(a..b);
            }
            1 => {
                let piece: Vec<char> = chars[a..b].to_vec();
                let at = rng.below(chars.len() + 1);
                chars.splice(at..at, piece);
            }
            2 => {
                let at = rng.below(chars.len() + 1);
                let p: Vec<char> = rng.pick(PUNCTUATION).chars().collect();
                chars.splice(at..at, p);
            }
            3 => {
                // Replace the number after the `=` of a random line.
                let text: String = chars.iter().collect();
                let lines: Vec<&str> = text.lines().collect();
                let k = rng.below(lines.len().max(1));
                let mut out: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
                if let Some(line) = out.get_mut(k) {
                    if let Some(eq) = line.find('=') {
                        *line = format!("{}= {}", &line[..eq], rng.pick(NUMBERS));
                    }
                }
                chars = out.join("\n").chars().collect();
            }
            _ => {
                chars.truncate(a);
            }
        }
    }
    chars.into_iter().collect()
}

fn generated_document(rng: &mut Rng, keys: &[String]) -> String {
    let mut out = String::new();
    for _ in 0..1 + rng.below(6) {
        let key = rng.pick(keys).clone();
        let key = match rng.below(6) {
            0 => format!("{key}x"),
            1 => format!("{key}.deeper"),
            2 => key.replace('.', ".\"") + "\"",
            _ => key,
        };
        let value = match rng.below(5) {
            0 => format!("[{}, {}]", rng.pick(NUMBERS), rng.pick(NUMBERS)),
            1 => format!("[[0, {}], [{}]]", rng.pick(NUMBERS), rng.pick(NUMBERS)),
            2 => format!("{{ a = {} }}", rng.pick(NUMBERS)),
            _ => rng.pick(NUMBERS).to_string(),
        };
        out.push_str(&format!("{key} = {value}\n"));
    }
    out
}

/// The `k`-th input of the seeded sequence.
pub fn input(rng: &mut Rng, base: &str, keys: &[String]) -> String {
    match rng.below(4) {
        0 => random_bytes(rng),
        1 => mutate_baseline(rng, base),
        2 => generated_document(rng, keys),
        _ => numeric_overrides(rng, keys),
    }
}

/// What became of an input that was handled properly.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outcome {
    /// Parsed and validated: a model.
    Valid,
    /// Refused by the parser (syntax, unknown key, wrong type).
    ParserError,
    /// Parsed, refused by the model's validation.
    ModelError,
}

/// Parse and validate one input: `Err` says what went wrong with the outcome (a panic,
/// an empty or overlong message).
pub fn check(text: &str) -> Result<Outcome, String> {
    let outcome = std::panic::catch_unwind(|| match parse_scenario(text, "fuzz.toml", &[]) {
        Ok(s) => match Model::new(&s) {
            Ok(_) => (Outcome::Valid, String::new()),
            Err(e) => (Outcome::ModelError, e.to_string()),
        },
        Err(e) => (Outcome::ParserError, e.to_string()),
    });
    match outcome {
        Err(_) => Err("panic".into()),
        Ok((Outcome::Valid, _)) => Ok(Outcome::Valid),
        Ok((_, message)) if message.trim().is_empty() => Err("empty message".into()),
        Ok((_, message)) if message.len() > text.len() + 2000 => {
            Err(format!("message of {} bytes", message.len()))
        }
        Ok((kind, message)) if !names_its_subject(&message) => Err(format!(
            "{kind:?} names neither the file, a key nor the mechanism: {message}"
        )),
        Ok((kind, _)) => Ok(kind),
    }
}

/// Whether an error message names the file, a documented key (or its table) or the
/// mechanism's geometry.
fn names_its_subject(message: &str) -> bool {
    message.contains("fuzz.toml")
        || message.starts_with("mechanism:")
        || fields().iter().any(|f| {
            let table = f.key.rsplit_once('.').map_or(f.key.as_str(), |(t, _)| t);
            message.contains(&f.key) || message.starts_with(table)
        })
}

/// The result of a fuzz run: the count of each outcome and the failures (input, why).
#[derive(Default)]
pub struct Report {
    pub valid: usize,
    pub parser_errors: usize,
    pub model_errors: usize,
    pub failures: Vec<(String, String)>,
}

impl Report {
    pub fn total(&self) -> usize {
        self.valid + self.parser_errors + self.model_errors + self.failures.len()
    }
}

/// Run `count` inputs from `seed`, printing nothing (the panic hook is silenced for the
/// run).
pub fn run(seed: u64, count: usize) -> Report {
    let base = commented_baseline();
    let keys: Vec<String> = fields().into_iter().map(|f| f.key).collect();
    let mut rng = Rng::new(seed);
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let mut report = Report::default();
    for _ in 0..count {
        let text = input(&mut rng, &base, &keys);
        match check(&text) {
            Ok(Outcome::Valid) => report.valid += 1,
            Ok(Outcome::ParserError) => report.parser_errors += 1,
            Ok(Outcome::ModelError) => report.model_errors += 1,
            Err(why) => report.failures.push((text, why)),
        }
    }
    std::panic::set_hook(hook);
    report
}
