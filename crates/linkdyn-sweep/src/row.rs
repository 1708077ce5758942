//! One row of a sweep: the run index, the varied values, the status, and every number of
//! the run's summary (`summary.json`'s `summary`), flattened to dotted column names.
//!
//! Flattening: an object's fields are `parent.field`; an array of per-link or per-mode
//! objects is named by them (`link_first_modes.coupler.first_mode_hz`,
//! `numerical_damping.coupler_1.amplitude_retained`); the quantile triples are `.p50`,
//! `.p90`, `.p99`; other short numeric arrays (≤ 8) are indexed from 0. Strings, booleans,
//! nulls and longer arrays (the steps of each revolution) are not columns. Each row is
//! kept as `rows/<run>.json` in the sweep's folder, written atomically, so that a sweep
//! that stops can resume and shards can be merged.

use serde::{Deserialize, Serialize};
use serde_json::Value as Json;
use std::path::Path;

/// A finished run (or its failure) as stored in `rows/<run>.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// Index of the run in the plan.
    pub run: usize,
    /// Hash of the run's resolved scenario ([`scenario_hash`]).
    pub scenario_hash: String,
    /// The varied keys and their values, in `--vary` order.
    pub varied: Vec<(String, Json)>,
    /// `ok` or `error`.
    pub status: String,
    /// The error message of a failed run.
    pub error: Option<String>,
    /// Every number of the summary, flattened, in the summary's order.
    pub numbers: Vec<(String, f64)>,
    /// The summary's words that classify a run: [`TEXT_FIELDS`].
    #[serde(default)]
    pub texts: Vec<(String, String)>,
    /// The observed quantity at each Poincaré section point (bifurcation diagrams).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub section: Option<Vec<f64>>,
    /// The hash of the sweep's plan ([`crate::folder::plan_hash`]).
    #[serde(default)]
    pub plan_hash: String,
    /// The checksum of the kept series file `runs/<run>.parquet`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub series_checksum: Option<String>,
    /// The checksum of this row's content (every field but this one): [`Row::seal`].
    #[serde(default)]
    pub checksum: String,
}

impl Row {
    fn content_digest(&self) -> String {
        let mut bare = self.clone();
        bare.checksum.clear();
        crate::folder::digest(serde_json::to_string(&bare).unwrap_or_default().as_bytes())
    }

    /// Set the checksum to the row's content.
    pub fn seal(&mut self) {
        self.checksum = self.content_digest();
    }

    /// Whether the checksum is that of the row's content (not edited, not truncated).
    pub fn is_sealed(&self) -> bool {
        !self.checksum.is_empty() && self.checksum == self.content_digest()
    }
}

/// The summary's text fields kept as columns: the integrator and the response class.
pub const TEXT_FIELDS: [&str; 2] = ["solver.method", "response.class"];

/// The [`TEXT_FIELDS`] of a summary that it has.
pub fn summary_texts(summary: &Json) -> Vec<(String, String)> {
    TEXT_FIELDS
        .iter()
        .filter_map(|path| {
            let v = path.split('.').try_fold(summary, |v, k| v.get(k))?;
            Some((path.to_string(), v.as_str()?.to_string()))
        })
        .collect()
}

/// Longest numeric array flattened into columns.
const MAX_ARRAY: usize = 8;

/// Every number of a summary, as `(dotted name, value)` in the summary's order.
pub fn flatten_summary(summary: &Json) -> Vec<(String, f64)> {
    let mut out = Vec::new();
    flatten("", summary, &mut out);
    out
}

fn join(prefix: &str, name: &str) -> String {
    if prefix.is_empty() {
        name.to_string()
    } else {
        format!("{prefix}.{name}")
    }
}

fn flatten(prefix: &str, value: &Json, out: &mut Vec<(String, f64)>) {
    match value {
        Json::Number(n) => {
            if let Some(x) = n.as_f64() {
                out.push((prefix.to_string(), x));
            }
        }
        Json::Object(fields) => {
            for (k, v) in fields {
                flatten(&join(prefix, k), v, out);
            }
        }
        Json::Array(items) if items.iter().all(Json::is_object) => {
            for (k, item) in items.iter().enumerate() {
                let name = element_name(item).unwrap_or_else(|| k.to_string());
                let mut rest = item.clone();
                if let Json::Object(fields) = &mut rest {
                    fields.remove("link");
                    fields.remove("mode");
                }
                flatten(&join(prefix, &name), &rest, out);
            }
        }
        Json::Array(items) if items.len() <= MAX_ARRAY => {
            let quantiles = prefix.ends_with("_quantiles") && items.len() == 3;
            for (k, item) in items.iter().enumerate() {
                let name = if quantiles {
                    ["p50", "p90", "p99"][k].to_string()
                } else {
                    k.to_string()
                };
                flatten(&join(prefix, &name), item, out);
            }
        }
        _ => {}
    }
}

/// `coupler` or `coupler_1` for an object with a `link` (and a `mode`) field.
fn element_name(item: &Json) -> Option<String> {
    let link = item.get("link")?.as_str()?;
    Some(match item.get("mode").and_then(Json::as_u64) {
        Some(m) => format!("{link}_{m}"),
        None => link.to_string(),
    })
}

/// A stable 64-bit FNV-1a hash of the scenario's JSON, as 16 hex digits: a stored row is
/// reused only for the same resolved scenario.
pub fn scenario_hash(scenario: &linkdyn::scenario::Scenario) -> String {
    crate::folder::digest(
        serde_json::to_string(scenario)
            .unwrap_or_default()
            .as_bytes(),
    )
}

/// The file of row `run` under the sweep folder `dir`.
pub fn row_path(dir: &Path, run: usize) -> std::path::PathBuf {
    dir.join("rows").join(format!("{run}.json"))
}

/// Write a row atomically (a temporary file, synced, renamed into place).
pub fn write_row(dir: &Path, row: &Row) -> std::io::Result<()> {
    let text = serde_json::to_string(row).map_err(std::io::Error::other)?;
    crate::folder::write_atomic(&row_path(dir, row.run), text.as_bytes())
}

/// The stored row `run`, if it exists, parses, is sealed (its checksum matches its
/// content) and belongs to the scenario `hash`.
pub fn read_row(dir: &Path, run: usize, hash: &str) -> Option<Row> {
    let text = std::fs::read_to_string(row_path(dir, run)).ok()?;
    let row: Row = serde_json::from_str(&text).ok()?;
    (row.run == run && row.scenario_hash == hash && row.is_sealed()).then_some(row)
}

/// The index of a row file `rows/<run>.json`.
pub fn row_index(path: &Path) -> Option<usize> {
    if path.extension().and_then(|e| e.to_str()) != Some("json") {
        return None;
    }
    path.file_stem()?.to_str()?.parse().ok()
}

/// Every row stored under `dir`, for merges: a file that is not a sealed row (it does not
/// parse, or its checksum does not match) is an error naming it.
pub fn read_rows(dir: &Path) -> std::io::Result<Vec<Row>> {
    let mut rows = Vec::new();
    for entry in std::fs::read_dir(dir.join("rows"))? {
        let path = entry?.path();
        let Some(index) = row_index(&path) else {
            continue;
        };
        let text = std::fs::read_to_string(&path)?;
        let row: Row = serde_json::from_str(&text).map_err(|e| {
            std::io::Error::other(format!("{}: not a sweep row ({e})", path.display()))
        })?;
        if row.run != index || !row.is_sealed() {
            return Err(std::io::Error::other(format!(
                "{}: its content does not match its checksum (edited, truncated or from another run); rerun its sweep into that folder to recompute it",
                path.display()
            )));
        }
        rows.push(row);
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summaries_flatten_to_named_numbers() {
        let s: Json = serde_json::json!({
            "current": {"max": 1.5, "min": -2.0},
            "ripple_dominant_frequency_hz": null,
            "link_first_modes": [{"link": "coupler", "first_mode_hz": 906.8}],
            "numerical_damping": [{"link": "rocker", "mode": 2, "frequency_hz": 9.0, "treatment": "exact"}],
            "solver": {"method": "radau", "steps": 7, "steps_per_revolution": [1, 2, 3, 4, 5, 6, 7, 8, 9]},
            "contact": {"current_abs_quantiles": [1.0, 2.0, 3.0]},
            "warnings": []
        });
        let names: Vec<String> = flatten_summary(&s).into_iter().map(|(n, _)| n).collect();
        assert_eq!(
            names,
            [
                "current.max",
                "current.min",
                "link_first_modes.coupler.first_mode_hz",
                "numerical_damping.rocker_2.frequency_hz",
                "solver.steps",
                "contact.current_abs_quantiles.p50",
                "contact.current_abs_quantiles.p90",
                "contact.current_abs_quantiles.p99",
            ]
        );
    }
}
