//! A measured current record: a time column and a current column, read from CSV or
//! Parquet and checked (finite values, increasing uniform time, at least 1 kHz, at least
//! three revolutions). Every refusal names the file, the column and the row.

use crate::FitError;
use std::path::Path;

/// The record: times (s) and currents (A), uniformly sampled.
#[derive(Clone, Debug, PartialEq)]
pub struct Record {
    pub t: Vec<f64>,
    pub current: Vec<f64>,
}

/// The lowest sampling rate of a record (Hz): a revolution's current spikes last a few
/// milliseconds.
pub const MIN_RATE_HZ: f64 = 1000.0;

/// The fewest crank revolutions a record must span.
pub const MIN_REVOLUTIONS: f64 = 3.0;

/// Largest step between two samples, as a multiple of the median step, before the
/// record counts as missing samples.
const MAX_GAP: f64 = 1.5;

impl Record {
    /// Read the columns `time` and `current` of the CSV or Parquet file `path`.
    pub fn read(path: &Path, time: &str, current: &str) -> Result<Record, FitError> {
        let shown = path.display().to_string();
        let columns: Vec<(String, Vec<f64>)> =
            if path.extension().and_then(|e| e.to_str()) == Some("parquet") {
                let table = linkdyn_io::read_table_parquet(path)
                    .map_err(|e| FitError::Record(e.to_string()))?;
                table
                    .columns
                    .into_iter()
                    .filter_map(|c| match c.cells {
                        linkdyn_io::Cells::Number(v) => Some((
                            c.name,
                            v.into_iter().map(|x| x.unwrap_or(f64::NAN)).collect(),
                        )),
                        linkdyn_io::Cells::Text(_) => None,
                    })
                    .collect()
            } else {
                linkdyn_io::read_columns_csv(path).map_err(|e| FitError::Record(e.to_string()))?
            };
        let take = |name: &str, flag: &str| {
            columns
                .iter()
                .find(|(n, _)| n == name)
                .map(|(_, v)| v.clone())
                .ok_or_else(|| {
                    let names: Vec<&str> = columns.iter().map(|(n, _)| n.as_str()).collect();
                    FitError::Record(format!(
                        "{shown}: no column `{name}` ({flag}); its numeric columns: {}",
                        names.join(", ")
                    ))
                })
        };
        let record = Record {
            t: take(time, "--time")?,
            current: take(current, "--current")?,
        };
        record.check(&shown, time, current)?;
        Ok(record)
    }

    /// Check the values: finite, the times increasing and evenly spaced, at least
    /// [`MIN_RATE_HZ`]. Rows count from 1 for the first sample (line 2 of a CSV).
    pub fn check(&self, origin: &str, time: &str, current: &str) -> Result<(), FitError> {
        let bad = |m: String| Err(FitError::Record(format!("{origin}: {m}")));
        if self.t.len() < 3 {
            return bad(format!(
                "{} samples; a record needs many more",
                self.t.len()
            ));
        }
        for (name, values) in [(time, &self.t), (current, &self.current)] {
            if let Some(k) = values.iter().position(|v| !v.is_finite()) {
                return bad(format!(
                    "row {}: `{name}` is {} (missing or not a finite number)",
                    k + 1,
                    values[k]
                ));
            }
        }
        if let Some(k) = self.t.windows(2).position(|w| w[1] <= w[0]) {
            return bad(format!(
                "row {}: `{time}` = {} does not follow row {}'s {} (times must increase)",
                k + 2,
                self.t[k + 1],
                k + 1,
                self.t[k]
            ));
        }
        let dt = self.step();
        // (1e-9 for the rounding of the times written in a file.)
        if 1.0 / dt < MIN_RATE_HZ * (1.0 - 1e-9) {
            return bad(format!(
                "sampled at {:.1} Hz; a fit needs at least {MIN_RATE_HZ} Hz (the current's spikes last milliseconds)",
                1.0 / dt
            ));
        }
        if let Some(k) = self.t.windows(2).position(|w| w[1] - w[0] > MAX_GAP * dt) {
            return bad(format!(
                "rows {} to {}: a gap of {:.3e} s in a record sampled every {dt:.3e} s (missing samples)",
                k + 1,
                k + 2,
                self.t[k + 1] - self.t[k]
            ));
        }
        Ok(())
    }

    /// The median sampling step (s).
    pub fn step(&self) -> f64 {
        let mut d: Vec<f64> = self.t.windows(2).map(|w| w[1] - w[0]).collect();
        d.sort_by(f64::total_cmp);
        d[d.len() / 2]
    }

    /// The record's span (s).
    pub fn span(&self) -> f64 {
        self.t[self.t.len() - 1] - self.t[0]
    }

    /// The sensor noise's standard deviation, estimated from the second differences of
    /// the samples (white noise of deviation σ gives differences of deviation √6 σ; the
    /// median absolute deviation keeps the current's own spikes out).
    pub fn noise(&self) -> f64 {
        let mut d: Vec<f64> = self
            .current
            .windows(3)
            .map(|w| (w[2] - 2.0 * w[1] + w[0]).abs())
            .collect();
        d.sort_by(f64::total_cmp);
        1.4826 * d[d.len() / 2] / 6f64.sqrt()
    }
}
