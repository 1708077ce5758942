//! Result files: `timeseries.csv` (one row per sample) and `summary.json`.

use crate::IoError;
use linkdyn::output::{Summary, TimeSeries};
use linkdyn::scenario::Scenario;
use linkdyn::simulation::Run;
use serde::Serialize;
use std::path::Path;

/// What `summary.json` holds: the summary and the scenario that produced it.
#[derive(Serialize)]
pub struct SummaryFile<'a> {
    /// linkdyn version.
    pub linkdyn_version: &'static str,
    /// Summary of the run.
    pub summary: &'a Summary,
    /// The full scenario (every key), for reproducibility.
    pub scenario: &'a Scenario,
}

fn file_error(path: &Path, e: impl std::fmt::Display) -> IoError {
    IoError::File {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// Write the time series as CSV with a header row of column names.
pub fn write_timeseries_csv(path: &Path, series: &TimeSeries) -> Result<(), IoError> {
    let mut w = csv::Writer::from_path(path).map_err(|e| file_error(path, e))?;
    let cols = series.columns();
    w.write_record(cols.iter().map(|c| c.name))
        .map_err(|e| file_error(path, e))?;
    // ryu gives the shortest representation that parses back to the same f64.
    let mut buffer = ryu::Buffer::new();
    for k in 0..series.len() {
        for c in &cols {
            w.write_field(buffer.format(c.values[k]))
                .map_err(|e| file_error(path, e))?;
        }
        w.write_record(None::<&[u8]>)
            .map_err(|e| file_error(path, e))?;
    }
    w.flush().map_err(|e| file_error(path, e))
}

/// Read a CSV of numbers with a header row (`timeseries.csv`, `poincare.csv`) as named
/// columns, in file order. A field that is not a number is an error naming the file, the
/// line and the column.
pub fn read_columns_csv(path: &Path) -> Result<Vec<(String, Vec<f64>)>, IoError> {
    let mut r = csv::Reader::from_path(path).map_err(|e| file_error(path, e))?;
    let names: Vec<String> = r
        .headers()
        .map_err(|e| file_error(path, e))?
        .iter()
        .map(str::to_string)
        .collect();
    let mut columns: Vec<Vec<f64>> = vec![Vec::new(); names.len()];
    for (line, record) in r.records().enumerate() {
        let record = record.map_err(|e| file_error(path, e))?;
        for ((name, column), field) in names.iter().zip(&mut columns).zip(record.iter()) {
            let value = field.trim().parse::<f64>().map_err(|_| {
                file_error(
                    path,
                    format!(
                        "line {}, column `{name}`: `{field}` is not a number",
                        line + 2
                    ),
                )
            })?;
            column.push(value);
        }
    }
    Ok(names.into_iter().zip(columns).collect())
}

/// Read the `summary.json` of a run: the scenario that produced it.
pub fn read_summary_scenario(path: &Path) -> Result<Scenario, IoError> {
    let text = std::fs::read_to_string(path).map_err(|e| file_error(path, e))?;
    let value: serde_json::Value = serde_json::from_str(&text).map_err(|e| file_error(path, e))?;
    let scenario = value
        .get("scenario")
        .ok_or_else(|| file_error(path, "no `scenario` in this summary"))?;
    serde_json::from_value(scenario.clone()).map_err(|e| file_error(path, e))
}

/// Write the summary (with the scenario) as pretty JSON.
pub fn write_summary_json(
    path: &Path,
    summary: &Summary,
    scenario: &Scenario,
) -> Result<(), IoError> {
    let file = SummaryFile {
        linkdyn_version: env!("CARGO_PKG_VERSION"),
        summary,
        scenario,
    };
    let text = serde_json::to_string_pretty(&file).map_err(|e| file_error(path, e))?;
    std::fs::write(path, text + "\n").map_err(|e| file_error(path, e))
}

/// Create `dir` (and its parents) and check that a file can be written in it: run before
/// a simulation, so that an unwritable output folder fails before the work, not after.
pub fn prepare_output_dir(dir: &Path) -> Result<(), IoError> {
    let fail = |e: std::io::Error| IoError::File {
        path: dir.display().to_string(),
        message: format!("cannot write the output folder: {e}"),
    };
    std::fs::create_dir_all(dir).map_err(fail)?;
    let probe = dir.join(".linkdyn-write-check");
    std::fs::write(&probe, b"").map_err(fail)?;
    std::fs::remove_file(&probe).map_err(fail)
}

/// Write `timeseries.csv`, `summary.json` and, when the run crossed its section, the
/// Poincaré section as `poincare.csv` and `poincare.parquet` into `dir` (created if
/// needed).
pub fn write_run(dir: &Path, run: &Run, scenario: &Scenario) -> Result<(), IoError> {
    std::fs::create_dir_all(dir).map_err(|e| file_error(dir, e))?;
    write_timeseries_csv(&dir.join("timeseries.csv"), &run.series)?;
    if !run.poincare.is_empty() {
        write_timeseries_csv(&dir.join("poincare.csv"), &run.poincare)?;
        crate::write_table_parquet(
            &dir.join("poincare.parquet"),
            &crate::Table::of_series(&run.poincare),
        )?;
    }
    write_summary_json(&dir.join("summary.json"), &run.summary, scenario)
}
