//! What a scenario built from `--set` overrides must do, shared by the property test
//! (`tests/property.rs`) and the exhaustive scan (`examples/override_scan.rs`): never
//! panic, and either fail with a message that names a scenario key or a physical cause
//! (a time, a crank angle), or run to the end with every output finite and no `null`
//! (a non-finite number) in the summary.
#![allow(dead_code)]
use linkdyn::model::Model;
use linkdyn::scenario::fields;
use linkdyn::simulation::simulate;

/// Valid, extreme and invalid values: 0, ±tiny, ±huge, NaN, ±inf, wrong types, empty
/// tables, malformed and valid voltage tables, and every keyword.
pub const SPECIAL_VALUES: &[&str] = &[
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
];

/// Joint models and drive modes, to reach every integrator.
pub const JOINTS: [&str; 3] = ["ideal", "clearance-link", "contact"];
pub const DRIVES: [&str; 3] = ["constant-speed", "closed-loop", "voltage"];

/// The overrides of a case: the joint and the drive, a short run (0.01 s, at most 20 000
/// steps), then the drawn `(key, value)` pairs, which may override those.
pub fn case_sets(joint: &str, drive: &str, sets: &[(String, String)]) -> Vec<String> {
    let mut all = vec![
        format!("joint.model=\"{joint}\""),
        format!("drive.mode=\"{drive}\""),
        "simulation.duration=0.01".to_string(),
        "simulation.output_step=1e-3".to_string(),
        "simulation.max_steps=20000".to_string(),
    ];
    all.extend(sets.iter().map(|(k, v)| format!("{k}={v}")));
    all
}

/// Whether an error message names a documented key or a physical cause.
pub fn explains(message: &str) -> bool {
    fields().iter().any(|f| message.contains(f.key.as_str()))
        || message.contains("t = ")
        || message.contains("θ2 = ")
}

/// The summary entries that may be absent (`null`).
const OPTIONAL: [&str; 8] = [
    "response",
    "clearance_link",
    "contact",
    "drive",
    "settling_time_s",
    "ripple_dominant_frequency_hz",
    "mode_cutoff_hz",
    "condensation_cutoff_hz",
];

/// Paths of the `null` values of `v` outside the optional entries.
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

/// Load, validate and run the overrides `sets`; `Err` says how the outcome breaks the rule
/// (a panic propagates).
pub fn check(sets: &[String]) -> Result<(), String> {
    let explained = |m: String| {
        if explains(&m) {
            Ok(())
        } else {
            Err(format!("unexplained error: {m}"))
        }
    };
    let scenario = match linkdyn_io::load_scenario(None, sets) {
        Ok(s) => s,
        Err(e) => return explained(e.to_string()),
    };
    let model = match Model::new(&scenario) {
        Ok(m) => m,
        Err(e) => return explained(e.to_string()),
    };
    let run = match simulate(&model, &mut |_| {}) {
        Ok(r) => r,
        Err(e) => return explained(e.to_string()),
    };
    if let Some(c) = run
        .series
        .columns()
        .iter()
        .find(|c| c.values.iter().any(|v| !v.is_finite()))
    {
        return Err(format!("the output {} is not finite", c.name));
    }
    let json = serde_json::to_value(&run.summary).map_err(|e| e.to_string())?;
    let nulls = unexpected_nulls(&json, "summary");
    if nulls.is_empty() {
        Ok(())
    } else {
        Err(format!("null at {nulls:?}"))
    }
}
