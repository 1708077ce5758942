//! # linkdyn-view
//!
//! See a run move: [`scene`] turns a run's outputs (its `timeseries.csv` and the scenario
//! of its `summary.json`) into joints and bodies with a position per frame; [`html`]
//! writes them as one self-contained page (animation with play, pause, speed, scrubber
//! and keyboard; an inset per clearance joint; plots of current, torque and
//! contact force linked to the animation); [`gif`] draws them as an animated GIF.

pub mod gif;
pub mod html;
pub mod scene;

use std::path::{Path, PathBuf};

pub use scene::{Scene, SceneError, MAX_FRAMES};

/// The scene of the run in `dir` (`timeseries.csv` and `summary.json`), with at most
/// `max_frames` frames.
pub fn load_run(dir: &Path, max_frames: usize) -> Result<Scene, SceneError> {
    let fail = |e: linkdyn_io::IoError| {
        SceneError(format!(
            "{e} (is {} a run folder of `linkdyn run`?)",
            dir.display()
        ))
    };
    let scenario = linkdyn_io::read_summary_scenario(&dir.join("summary.json")).map_err(fail)?;
    // The time series must be the one written with this summary (not a truncated one, nor
    // another run's).
    linkdyn_io::check_run_files(dir).map_err(fail)?;
    let columns = linkdyn_io::read_columns_csv(&dir.join("timeseries.csv")).map_err(fail)?;
    scene::of_run(&columns, &scenario, max_frames)
}

/// Write the page of the run in `dir` to `out` (default `dir/view.html`); returns the
/// path written.
pub fn write_view(dir: &Path, out: Option<&Path>) -> Result<PathBuf, SceneError> {
    let scene = load_run(dir, MAX_FRAMES)?;
    let path = out.map_or_else(|| dir.join("view.html"), Path::to_path_buf);
    write_page(&scene, &path)
}

/// Write the page of a run still in memory (`linkdyn run --view`: the series it has just
/// written, not read back; the same page, as the CSV holds the same numbers) to `path`.
pub fn write_view_of(
    series: &linkdyn::output::TimeSeries,
    scenario: &linkdyn::scenario::Scenario,
    path: &Path,
) -> Result<PathBuf, SceneError> {
    let columns: Vec<(String, &[f64])> = series
        .columns()
        .into_iter()
        .map(|c| (c.name.to_string(), c.values))
        .collect();
    write_page(&scene::of_run(&columns, scenario, MAX_FRAMES)?, path)
}

/// Write the page of `scene` to `path`, atomically.
fn write_page(scene: &Scene, path: &Path) -> Result<PathBuf, SceneError> {
    linkdyn_io::write_atomic(path, html::page(scene).as_bytes())
        .map_err(|e| SceneError(format!("{}: {e}", path.display())))?;
    Ok(path.to_path_buf())
}
