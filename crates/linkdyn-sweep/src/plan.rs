//! What a sweep runs: the varied keys and their values (`--vary`), combined as a full grid
//! or sampled (`--sample random:N`, `--sample lhs:N`, seeded).
//!
//! VALUES is a TOML array (`[1e-4, 2e-4, 5e-4]`, `["ideal", "contact"]`) or a range
//! `START:STOP:COUNT` (COUNT values, evenly spaced, both ends included) or
//! `START:STOP:COUNTlog` (evenly spaced in log, START and STOP of one sign, non-zero).
//! A grid's runs are numbered with the last `--vary` fastest. Sampling draws N points:
//! `random` independently and uniformly over each range (in log for a log range; one of
//! the listed values for an array); `lhs` a Latin hypercube, each key's range cut in N
//! equal strata and each stratum used once, in an order shuffled per key.

use crate::SweepError;
use toml::Value;

/// One varied key and its values.
#[derive(Clone, Debug, PartialEq)]
pub struct Vary {
    /// Scenario key path.
    pub key: String,
    /// The values.
    pub values: Values,
}

/// The values of a varied key.
#[derive(Clone, Debug, PartialEq)]
pub enum Values {
    /// Listed values (a TOML array).
    List(Vec<Value>),
    /// `count` values from `start` to `stop`, linear or logarithmic.
    Range {
        start: f64,
        stop: f64,
        count: usize,
        log: bool,
    },
}

impl Values {
    /// How many values (a range's `count`), without building them.
    pub fn len(&self) -> usize {
        match self {
            Values::List(v) => v.len(),
            Values::Range { count, .. } => *count,
        }
    }

    /// Whether there are none (never, for a parsed `--vary`).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Whether every value is a number (a range's always are).
    pub fn all_numbers(&self) -> bool {
        match self {
            Values::List(v) => v.iter().all(|x| x.is_float() || x.is_integer()),
            Values::Range { .. } => true,
        }
    }

    /// Every value, in order (a range's `count` points).
    pub fn all(&self) -> Vec<Value> {
        match self {
            Values::List(v) => v.clone(),
            Values::Range {
                start,
                stop,
                count,
                log,
            } => (0..*count)
                .map(|k| {
                    let f = if *count == 1 {
                        0.0
                    } else {
                        k as f64 / (*count - 1) as f64
                    };
                    Value::Float(interpolate(*start, *stop, f, *log))
                })
                .collect(),
        }
    }

    /// The value at the fraction `f` ∈ [0, 1) of the range, or of the list.
    fn at_fraction(&self, f: f64) -> Value {
        match self {
            Values::List(v) => v[((f * v.len() as f64) as usize).min(v.len() - 1)].clone(),
            Values::Range {
                start, stop, log, ..
            } => Value::Float(interpolate(*start, *stop, f, *log)),
        }
    }
}

fn interpolate(start: f64, stop: f64, f: f64, log: bool) -> f64 {
    if f == 0.0 {
        return start;
    }
    if f == 1.0 {
        return stop;
    }
    if log {
        (start.abs().ln() + f * (stop.abs().ln() - start.abs().ln())).exp() * start.signum()
    } else {
        start * (1.0 - f) + stop * f
    }
}

/// Parse `KEY=VALUES`.
pub fn parse_vary(argument: &str) -> Result<Vary, SweepError> {
    let bad = |message: String| SweepError::Vary {
        argument: argument.chars().take(200).collect(),
        message,
    };
    let (key, text) = argument
        .split_once('=')
        .ok_or_else(|| bad("expected KEY=VALUES".into()))?;
    let key = key.trim().to_string();
    let text = text.trim();
    let values = if text.starts_with('[') {
        let doc: toml::Table = toml::from_str(&format!("v = {text}"))
            .map_err(|e| bad(format!("not a TOML array: {}", e.message())))?;
        match doc.get("v") {
            Some(Value::Array(items)) if !items.is_empty() => Values::List(items.clone()),
            _ => return Err(bad("the array is empty".into())),
        }
    } else {
        parse_range(text).map_err(bad)?
    };
    Ok(Vary { key, values })
}

fn parse_range(text: &str) -> Result<Values, String> {
    let parts: Vec<&str> = text.split(':').collect();
    let [start, stop, count] = parts.as_slice() else {
        return Err(
            "expected a TOML array ([a, b, …]) or a range START:STOP:COUNT (or COUNTlog)".into(),
        );
    };
    let number = |s: &str, what: &str| {
        s.trim()
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| format!("{what} `{s}` is not a finite number"))
    };
    let start = number(start, "START")?;
    let stop = number(stop, "STOP")?;
    let (count, log) = match count.trim().strip_suffix("log") {
        Some(c) => (c, true),
        None => (count.trim(), false),
    };
    let count: usize = count
        .parse()
        .ok()
        .filter(|c| *c >= 1)
        .ok_or_else(|| format!("COUNT `{count}` is not a whole number ≥ 1"))?;
    if log && (start == 0.0 || stop == 0.0 || start.signum() != stop.signum()) {
        return Err(format!(
            "a log range needs START and STOP of one sign and non-zero (got {start} and {stop})"
        ));
    }
    Ok(Values::Range {
        start,
        stop,
        count,
        log,
    })
}

/// How the varied values are combined.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sampling {
    /// Every combination.
    Grid,
    /// N independent uniform draws.
    Random(usize),
    /// An N-point Latin hypercube.
    LatinHypercube(usize),
}

/// Parse `random:N` or `lhs:N`.
pub fn parse_sampling(text: &str) -> Result<Sampling, SweepError> {
    let bad = |message: &str| SweepError::Sample {
        argument: text.chars().take(200).collect(),
        message: message.to_string(),
    };
    let (kind, n) = text
        .split_once(':')
        .ok_or_else(|| bad("expected random:N or lhs:N"))?;
    let n: usize = n
        .trim()
        .parse()
        .ok()
        .filter(|n| *n >= 1)
        .ok_or_else(|| bad("N must be a whole number ≥ 1"))?;
    match kind.trim() {
        "random" => Ok(Sampling::Random(n)),
        "lhs" => Ok(Sampling::LatinHypercube(n)),
        _ => Err(bad("expected random:N or lhs:N")),
    }
}

/// The runs of a sweep: for each, the value of every varied key (in `--vary` order).
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    pub keys: Vec<String>,
    pub points: Vec<Vec<Value>>,
}

/// The largest number of runs a sweep plans (a grid's product is checked before it is
/// built).
pub const MAX_RUNS: usize = 10_000_000;

/// Combine the varied keys into runs.
pub fn plan(varies: &[Vary], sampling: Sampling, seed: u64) -> Result<Plan, SweepError> {
    if varies.is_empty() {
        return Err(SweepError::Plan(
            "give at least one --vary KEY=VALUES".into(),
        ));
    }
    for (k, v) in varies.iter().enumerate() {
        if varies[..k].iter().any(|w| w.key == v.key) {
            return Err(SweepError::Plan(format!("--vary {} is given twice", v.key)));
        }
    }
    let keys = varies.iter().map(|v| v.key.clone()).collect();
    let points = match sampling {
        Sampling::Grid => {
            // Count before building anything: a range of 1e9 values is refused, not built.
            let total = varies
                .iter()
                .try_fold(1usize, |n, v| n.checked_mul(v.values.len()))
                .filter(|n| *n <= MAX_RUNS)
                .ok_or_else(|| {
                    let sizes: Vec<String> = varies
                        .iter()
                        .map(|v| format!("{} × {}", v.values.len(), v.key))
                        .collect();
                    SweepError::Plan(format!(
                        "the grid ({}) has more than {MAX_RUNS} runs",
                        sizes.join(", ")
                    ))
                })?;
            let lists: Vec<Vec<Value>> = varies.iter().map(|v| v.values.all()).collect();
            (0..total)
                .map(|mut r| {
                    let mut point = vec![Value::Boolean(false); lists.len()];
                    for (d, list) in lists.iter().enumerate().rev() {
                        point[d] = list[r % list.len()].clone();
                        r /= list.len();
                    }
                    point
                })
                .collect()
        }
        Sampling::Random(n) | Sampling::LatinHypercube(n) => {
            if n > MAX_RUNS {
                return Err(SweepError::Plan(format!(
                    "--sample asks for {n} runs; at most {MAX_RUNS}"
                )));
            }
            let mut rng = SplitMix(seed);
            let lhs = matches!(sampling, Sampling::LatinHypercube(_));
            let strata: Vec<Vec<usize>> = varies
                .iter()
                .map(|_| {
                    let mut order: Vec<usize> = (0..n).collect();
                    if lhs {
                        for i in (1..n).rev() {
                            order.swap(i, rng.below(i + 1));
                        }
                    }
                    order
                })
                .collect();
            (0..n)
                .map(|r| {
                    varies
                        .iter()
                        .zip(&strata)
                        .map(|(v, order)| {
                            let u = rng.unit();
                            let f = if lhs {
                                (order[r] as f64 + u) / n as f64
                            } else {
                                u
                            };
                            v.values.at_fraction(f)
                        })
                        .collect()
                })
                .collect()
        }
    };
    Ok(Plan { keys, points })
}

/// SplitMix64: the seeded generator of the samples (reproducible from `--seed`).
struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn floats(v: &Vary) -> Vec<f64> {
        v.values
            .all()
            .iter()
            .map(|x| x.as_float().unwrap())
            .collect()
    }

    #[test]
    fn ranges_and_arrays_parse() {
        let v = parse_vary("joint.clearance=1e-4:5e-4:3").unwrap();
        assert_eq!(v.key, "joint.clearance");
        let values = floats(&v);
        assert_eq!((values[0], values[2]), (1e-4, 5e-4), "the ends are exact");
        assert!((values[1] - 3e-4).abs() < 1e-19, "{values:?}");
        let v = parse_vary("drive.speed=1:100:3log").unwrap();
        let values = floats(&v);
        assert_eq!(values[0], 1.0);
        assert!(
            (values[1] - 10.0).abs() < 1e-12 && values[2] == 100.0,
            "{values:?}"
        );
        let v = parse_vary("joint.model=[\"ideal\", \"contact\"]").unwrap();
        assert_eq!(v.values.all().len(), 2);
        for bad in ["x", "k=1:2", "k=1:2:0", "k=0:1:3log", "k=[]", "k=[1,"] {
            assert!(parse_vary(bad).is_err(), "{bad}");
        }
    }

    /// A grid runs every combination, the last key fastest.
    #[test]
    fn a_grid_is_the_full_product() {
        let a = parse_vary("a=[1, 2]").unwrap();
        let b = parse_vary("b=[10, 20, 30]").unwrap();
        let p = plan(&[a, b], Sampling::Grid, 0).unwrap();
        let as_int = |v: &Value| v.as_integer().unwrap();
        let pairs: Vec<(i64, i64)> = p
            .points
            .iter()
            .map(|q| (as_int(&q[0]), as_int(&q[1])))
            .collect();
        assert_eq!(
            pairs,
            [(1, 10), (1, 20), (1, 30), (2, 10), (2, 20), (2, 30)]
        );
    }

    /// A Latin hypercube puts exactly one point in each of the N strata of every key, and
    /// the same seed gives the same points.
    #[test]
    fn a_latin_hypercube_fills_every_stratum_once() {
        let a = parse_vary("a=0:1:2").unwrap();
        let b = parse_vary("b=10:1000:2log").unwrap();
        let n = 50;
        let p = plan(&[a.clone(), b.clone()], Sampling::LatinHypercube(n), 7).unwrap();
        assert_eq!(
            p,
            plan(&[a.clone(), b.clone()], Sampling::LatinHypercube(n), 7).unwrap()
        );
        assert_ne!(p, plan(&[a, b], Sampling::LatinHypercube(n), 8).unwrap());
        let mut seen_a = vec![0; n];
        let mut seen_b = vec![0; n];
        for q in &p.points {
            let x = q[0].as_float().unwrap();
            let y = q[1].as_float().unwrap();
            seen_a[(x * n as f64) as usize] += 1;
            seen_b[((y / 10.0).log10() / 2.0 * n as f64) as usize] += 1;
        }
        assert!(seen_a.iter().all(|c| *c == 1), "{seen_a:?}");
        assert!(seen_b.iter().all(|c| *c == 1), "{seen_b:?}");
    }

    #[test]
    fn samplings_parse_and_plans_are_checked() {
        assert_eq!(
            parse_sampling("lhs:20").unwrap(),
            Sampling::LatinHypercube(20)
        );
        assert_eq!(parse_sampling("random:3").unwrap(), Sampling::Random(3));
        assert!(parse_sampling("lhs:0").is_err() && parse_sampling("sobol:4").is_err());
        assert!(plan(&[], Sampling::Grid, 0).is_err());
        let a = parse_vary("a=[1]").unwrap();
        assert!(plan(&[a.clone(), a], Sampling::Grid, 0).is_err());
        let huge = parse_vary("a=0:1:100000").unwrap();
        let huge2 = parse_vary("b=0:1:100000").unwrap();
        assert!(plan(&[huge, huge2], Sampling::Grid, 0).is_err());
        // A range of a billion values is counted, not built (it would take 32 GB).
        let billion = parse_vary("drive.speed=1:2:1000000000").unwrap();
        let e = plan(&[billion], Sampling::Grid, 0).unwrap_err().to_string();
        assert!(e.contains("1000000000 × drive.speed"), "{e}");
    }
}
