//! The figures of a sweep: the bifurcation diagram (the Poincaré section's observed
//! values against the varied key) and the response map (a statistic over a two-key grid
//! as a heat map).

use crate::row::Row;
use crate::SweepError;
use linkdyn_io::{Cells, Table};
use linkdyn_plot::{padded_range, Axis, Cell, Figure, Panel, Series};
use std::path::{Path, PathBuf};

fn plot_error(e: linkdyn_plot::PlotError) -> SweepError {
    SweepError::File {
        path: e.path.display().to_string(),
        message: e.message,
    }
}

/// A log axis when every value is positive and they span a factor of 20 or more.
fn axis(label: &str, values: &[f64]) -> Axis {
    let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if lo > 0.0 && hi / lo >= 20.0 {
        Axis::log(label, (lo / 1.1, hi * 1.1))
    } else {
        Axis::linear(label, padded_range(values.iter().copied(), 0.03))
    }
}

/// The bifurcation diagram of `rows` (each with its section of `observable`) against the
/// varied `key`, saved as `stem.png` and `stem.svg`.
pub fn bifurcation(
    rows: &[Row],
    key: &str,
    observable: &str,
    stem: &Path,
) -> Result<[PathBuf; 2], SweepError> {
    let mut points = Vec::new();
    for r in rows {
        let Some(x) = r
            .varied
            .iter()
            .find(|(k, _)| k == key)
            .and_then(|(_, v)| v.as_f64())
        else {
            continue;
        };
        for y in r.section.iter().flatten() {
            points.push((x, *y));
        }
    }
    let xs: Vec<f64> = points.iter().map(|p| p.0).collect();
    let ys: Vec<f64> = points.iter().map(|p| p.1).collect();
    let panel = Panel::new(
        &format!("{observable} at the Poincaré section"),
        axis(key, &xs),
        Axis::linear(observable, padded_range(ys.iter().copied(), 0.05)),
    )
    .with_series(vec![Series::dots("section", points, 0).unlabelled()]);
    let mut figure = Figure::new(
        &format!("Bifurcation diagram: {observable} against {key}"),
        1,
        vec![panel],
    );
    figure.panel_size = (1000, 620);
    figure.save(stem).map_err(plot_error)
}

/// Cell edges around sorted distinct values: midpoints inside (geometric on a log axis),
/// half a spacing beyond the ends.
fn edges(values: &[f64], log: bool) -> Vec<(f64, f64)> {
    let mid = |a: f64, b: f64| if log { (a * b).sqrt() } else { 0.5 * (a + b) };
    let n = values.len();
    (0..n)
        .map(|i| {
            let lo = if i > 0 {
                mid(values[i - 1], values[i])
            } else if n > 1 {
                if log {
                    values[0] * (values[0] / values[1]).sqrt()
                } else {
                    values[0] - 0.5 * (values[1] - values[0])
                }
            } else if log {
                values[0] / 1.1
            } else {
                values[0] - 0.5
            };
            let hi = if i + 1 < n {
                mid(values[i], values[i + 1])
            } else if n > 1 {
                if log {
                    values[n - 1] * (values[n - 1] / values[n - 2]).sqrt()
                } else {
                    values[n - 1] + 0.5 * (values[n - 1] - values[n - 2])
                }
            } else if log {
                values[0] * 1.1
            } else {
                values[0] + 0.5
            };
            (lo, hi)
        })
        .collect()
}

fn numbers<'a>(table: &'a Table, name: &str) -> Result<&'a [Option<f64>], SweepError> {
    match table.column(name).map(|c| &c.cells) {
        Some(Cells::Number(v)) => Ok(v),
        Some(Cells::Text(_)) => Err(SweepError::Plan(format!(
            "--plot: column {name} is not numeric"
        ))),
        None => Err(SweepError::Plan(format!(
            "--plot: no column {name} in the sweep table (columns: {})",
            table
                .columns
                .iter()
                .map(|c| c.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        ))),
    }
}

/// The heat map of `stat` over the grid of the columns `x` and `y` of `table`, saved as
/// `stem.png` and `stem.svg`. Missing runs (failed) are left blank.
pub fn response_map(
    table: &Table,
    x: &str,
    y: &str,
    stat: &str,
    stem: &Path,
) -> Result<[PathBuf; 2], SweepError> {
    let (xs, ys, zs) = (
        numbers(table, x)?,
        numbers(table, y)?,
        numbers(table, stat)?,
    );
    let distinct = |v: &[Option<f64>]| {
        let mut d: Vec<f64> = v.iter().flatten().copied().collect();
        d.sort_by(f64::total_cmp);
        d.dedup();
        d
    };
    let (dx, dy) = (distinct(xs), distinct(ys));
    let (ax, ay) = (axis(x, &dx), axis(y, &dy));
    let log = |a: &Axis| a.scale == linkdyn_plot::Scale::Log;
    let (ex, ey) = (edges(&dx, log(&ax)), edges(&dy, log(&ay)));
    let range = |e: &[(f64, f64)]| {
        (
            e.first().map_or(0.0, |p| p.0),
            e.last().map_or(1.0, |p| p.1),
        )
    };
    let (ax, ay) = (
        Axis {
            range: range(&ex),
            ..ax
        },
        Axis {
            range: range(&ey),
            ..ay
        },
    );
    let cells = (0..table.rows())
        .filter_map(|r| {
            let (vx, vy) = (xs[r]?, ys[r]?);
            let i = dx.iter().position(|v| *v == vx)?;
            let j = dy.iter().position(|v| *v == vy)?;
            Some(Cell {
                x: ex[i],
                y: ey[j],
                value: zs[r].unwrap_or(f64::NAN),
            })
        })
        .collect();
    let panel = Panel::new(&format!("{stat} over {x} × {y}"), ax, ay).with_cells(cells, stat);
    let mut figure = Figure::new(&format!("Response map: {stat}"), 1, vec![panel]);
    figure.panel_size = (1000, 640);
    figure.save(stem).map_err(plot_error)
}

/// A run's Poincaré section: the journal's (e_x/c, e_y/c) for the contact joint, and
/// (current, crank rate), saved as `stem.png` and `stem.svg`.
pub fn poincare(
    section: &linkdyn::output::TimeSeries,
    scenario: &linkdyn::scenario::Scenario,
    stem: &Path,
) -> Result<[PathBuf; 2], SweepError> {
    let mut panels = Vec::new();
    if !section.ex.is_empty() {
        let c = scenario.joint.clearance;
        let points: Vec<(f64, f64)> = section
            .ex
            .iter()
            .zip(&section.ey)
            .map(|(x, y)| (x / c, y / c))
            .collect();
        panels.push(
            Panel::new(
                "journal in the bearing",
                Axis::linear("e_x / c", (-1.1, 1.1)),
                Axis::linear("e_y / c", (-1.1, 1.1)),
            )
            .with_series(vec![Series::dots("section", points, 0).unlabelled()]),
        );
    }
    let points: Vec<(f64, f64)> = section
        .current
        .iter()
        .zip(&section.omega2)
        .map(|(i, w)| (*i, *w))
        .collect();
    panels.push(
        Panel::new(
            "current and crank rate",
            Axis::linear(
                "current (A)",
                padded_range(section.current.iter().copied(), 0.05),
            ),
            Axis::linear(
                "crank rate (rad/s)",
                padded_range(section.omega2.iter().copied(), 0.05),
            ),
        )
        .with_series(vec![Series::dots("section", points, 1).unlabelled()]),
    );
    let columns = panels.len();
    Figure::new(
        &format!("Poincaré section ({} points)", section.len()),
        columns,
        panels,
    )
    .save(stem)
    .map_err(plot_error)
}
