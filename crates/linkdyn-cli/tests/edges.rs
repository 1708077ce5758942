//! The edges a demanding user reaches: inline tables and line breaks in `--set`, words
//! given as numbers, control characters and huge values quoted back, a transient longer
//! than the run, an output step too coarse for the statistics, samples beyond the step
//! limit, a duration that would override `--cycles`, and files `view` must refuse.
use std::path::Path;

mod common;
use common::{linkdyn, temp_dir};

fn error_of(args: &[&str]) -> String {
    let o = linkdyn(args);
    assert!(!o.status.success(), "{args:?} succeeded");
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn run_ok(args: &[&str], out: &Path) -> (String, serde_json::Value) {
    let mut all = vec!["run", "--quiet", "--out", out.to_str().unwrap()];
    all.extend_from_slice(args);
    let o = linkdyn(&all);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    (String::from_utf8_lossy(&o.stderr).into_owned(), summary)
}

/// An inline table in `--set` stands for the keys below it, as in a file: the same run
/// as the dotted keys. A value with a line break, or two values, is refused.
#[test]
fn set_takes_inline_tables_and_one_line() {
    let a = temp_dir("linkdyn-edges", "inline");
    let b = temp_dir("linkdyn-edges", "dotted");
    let (_, inline) = run_ok(
        &[
            "--set",
            "simulation={cycles=0.05, output_step=1e-3}",
            "--set",
            "links.coupler={modes=2, flexural_rigidity=2.37e3}",
        ],
        &a,
    );
    let (_, dotted) = run_ok(
        &[
            "--set",
            "simulation.cycles=0.05",
            "--set",
            "simulation.output_step=1e-3",
            "--set",
            "links.coupler.modes=2",
            "--set",
            "links.coupler.flexural_rigidity=2.37e3",
        ],
        &b,
    );
    assert_eq!(inline["scenario"], dotted["scenario"]);
    assert_eq!(
        std::fs::read(a.join("timeseries.csv")).unwrap(),
        std::fs::read(b.join("timeseries.csv")).unwrap()
    );
    let e = error_of(&["run", "--set", "drive.speed=3\nmotor.resistance=9"]);
    assert!(
        e.contains("drive.speed=3\\u{a}motor.resistance=9") && e.contains("line break"),
        "{e}"
    );
    let e = error_of(&["run", "--set", "links.coupler={modez=2}"]);
    assert!(e.contains("unknown key `links.coupler.modez`"), "{e}");
    for d in [a, b] {
        std::fs::remove_dir_all(d).ok();
    }
}

/// A number where a word is expected names the value and the words; control characters
/// reach the terminal escaped; a huge value is cut.
#[test]
fn messages_name_the_value_escaped_and_short() {
    let e = error_of(&["run", "--set", "joint.model=3"]);
    assert!(
        e.contains(
            "joint.model: 3 is not one of the words \"ideal\" | \"clearance-link\" | \"contact\""
        ),
        "{e}"
    );
    let e = error_of(&[
        "run",
        "--set",
        "mechanism.assembly=\"\u{1b}[31mred\u{202e}\"",
    ]);
    assert!(!e.contains('\u{1b}') && !e.contains('\u{202e}'), "{e:?}");
    assert!(e.contains("\\u{1b}[31mred\\u{202e}"), "{e}");
    let dir = temp_dir("linkdyn-edges", "huge");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("huge.toml");
    let huge = vec!["1.0"; 1_000_000].join(",");
    std::fs::write(&file, format!("[drive]\nspeed = \"{huge}\"\n")).unwrap();
    let e = error_of(&["run", file.to_str().unwrap()]);
    assert!(e.len() < 5_000, "{} bytes", e.len());
    std::fs::remove_dir_all(&dir).ok();
}

/// A transient longer than the run: an undetermined response and a warning, not a null;
/// an output step of a revolution: a warning that the statistics are the samples'.
#[test]
fn a_run_too_short_or_too_coarse_for_its_statistics_says_so() {
    let out = temp_dir("linkdyn-edges", "short");
    let (stderr, s) = run_ok(
        &[
            "--set",
            "simulation.cycles=3",
            "--set",
            "analysis.discard_cycles=5",
        ],
        &out,
    );
    assert_eq!(s["summary"]["response"]["class"], "undetermined");
    assert_eq!(s["summary"]["response"]["points"], 0);
    assert!(
        stderr.contains("analysis.discard_cycles = 5 discards all 4 Poincaré section crossings"),
        "{stderr}"
    );
    assert!(!out.join("poincare.csv").exists());
    let (stderr, _) = run_ok(
        &[
            "--set",
            "simulation.cycles=20",
            "--set",
            "simulation.output_step=0.37",
            "--set",
            "links.coupler.modes=0",
            "--set",
            "links.rocker.modes=0",
            "--set",
            "links.crank.modes=0",
        ],
        &out,
    );
    assert!(
        stderr.contains("simulation.output_step = 0.37 s gives 2.703 samples per revolution"),
        "{stderr}"
    );
    // One sample a revolution, all at one crank angle: the response is still read from
    // the section, periodic-1 (the rigid ideal mechanism repeats every revolution).
    let (stderr, s) = run_ok(
        &[
            "--set",
            "simulation.cycles=100",
            "--set",
            "simulation.output_step=1",
            "--set",
            "links.coupler.modes=0",
            "--set",
            "links.rocker.modes=0",
            "--set",
            "links.crank.modes=0",
        ],
        &out,
    );
    assert!(stderr.contains("1.000 samples per revolution"), "{stderr}");
    assert_eq!(s["summary"]["response"]["class"], "periodic-1");
    std::fs::remove_dir_all(&out).ok();
}

/// The step limit counts a step per output sample, and says so.
#[test]
fn the_step_limit_counts_the_samples() {
    let e = error_of(&[
        "run",
        "--set",
        "simulation.cycles=0.1",
        "--set",
        "simulation.output_step=2e-5",
        "--set",
        "simulation.max_steps=1000",
    ]);
    assert!(
        e.contains("(5001 samples at simulation.output_step), need 5000 steps"),
        "{e}"
    );
}

/// `bifurcation --cycles` is the run's length: a duration that would override it is an
/// error.
#[test]
fn bifurcation_refuses_a_duration_that_overrides_its_cycles() {
    let e = error_of(&[
        "bifurcation",
        "--cycles",
        "10",
        "--set",
        "simulation.duration=1",
        "--vary",
        "joint.clearance=1e-4:2e-4:2",
        "--out",
        temp_dir("linkdyn-edges", "bif").to_str().unwrap(),
    ]);
    assert!(
        e.contains("simulation.duration = 1 s would override --cycles 10"),
        "{e}"
    );
}

/// `view` draws only a run it can: at least two samples of finite values at increasing
/// times, of a valid scenario; `sweep merge` of an empty folder says it is not a sweep's.
#[test]
fn view_refuses_what_it_cannot_draw() {
    let out = temp_dir("linkdyn-edges", "view");
    run_ok(&["--set", "simulation.cycles=0.05"], &out);
    let csv = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
    // Hand-made files: a summary without the checksums (as older versions wrote).
    let mut value: serde_json::Value = serde_json::from_str(&summary).unwrap();
    value.as_object_mut().unwrap().remove("files");
    std::fs::write(out.join("summary.json"), value.to_string()).unwrap();
    let view = || error_of(&["view", out.to_str().unwrap()]);
    let header = csv.lines().next().unwrap();
    std::fs::write(out.join("timeseries.csv"), format!("{header}\n")).unwrap();
    let e = view();
    assert!(
        e.contains("the run has 0 samples; a viewer needs at least 2"),
        "{e}"
    );
    let mut lines: Vec<String> = csv.lines().map(str::to_string).collect();
    let cells: Vec<&str> = lines[5].split(',').collect();
    let mut bad = cells.clone();
    bad[2] = "NaN";
    let nan = bad.join(",");
    let saved = std::mem::replace(&mut lines[5], nan);
    std::fs::write(out.join("timeseries.csv"), lines.join("\n")).unwrap();
    let e = view();
    assert!(
        e.contains("at sample 4") && e.contains("not a finite number"),
        "{e}"
    );
    lines[5] = saved;
    lines.swap(3, 4);
    std::fs::write(out.join("timeseries.csv"), lines.join("\n")).unwrap();
    let e = view();
    assert!(e.contains("the times do not increase"), "{e}");
    lines.swap(3, 4);
    std::fs::write(out.join("timeseries.csv"), lines.join("\n")).unwrap();
    value["scenario"]["links"]["coupler"]["length"] = serde_json::json!(-0.3);
    std::fs::write(out.join("summary.json"), value.to_string()).unwrap();
    let e = view();
    assert!(
        e.contains("not valid") && e.contains("links.coupler.length = -0.3"),
        "{e}"
    );
    // With the checksums, an edited time series is refused before it is read.
    run_ok(&["--set", "simulation.cycles=0.05"], &out);
    std::fs::write(out.join("timeseries.csv"), &csv[..csv.len() / 2]).unwrap();
    let e = view();
    assert!(e.contains("not the file written with summary.json"), "{e}");
    std::fs::remove_dir_all(&out).ok();
    let empty = temp_dir("linkdyn-edges", "empty");
    std::fs::create_dir_all(&empty).unwrap();
    let e = error_of(&[
        "sweep",
        "merge",
        empty.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(e.contains("not a sweep folder"), "{e}");
    std::fs::remove_dir_all(&empty).ok();
}

/// `--jobs` beyond the cores or the runs is capped, and the command says so (ten
/// thousand threads took over a minute to start for two runs); a billion-run range is
/// counted and refused before it is built.
#[test]
fn sweeps_cap_their_threads_and_count_their_runs_first() {
    let out = temp_dir("linkdyn-edges", "jobs");
    let o = linkdyn(&[
        "sweep",
        "--set",
        "simulation.cycles=0.05",
        "--vary",
        "joint.clearance=[1e-4, 2e-4]",
        "--jobs",
        "10000",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("note: --jobs 10000: ") && e.contains(", 2 runs)"),
        "{e}"
    );
    let e = error_of(&[
        "sweep",
        "--vary",
        "drive.speed=1:2:1000000000",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        e.contains("1000000000 × drive.speed") && e.contains("more than 10000000 runs"),
        "{e}"
    );
    std::fs::remove_dir_all(&out).ok();
}
