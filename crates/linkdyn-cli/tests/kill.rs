//! Results are whole or refused: `linkdyn run` and `linkdyn sweep` killed (SIGKILL) at
//! random instants leave a folder whose result is complete and consistent, or one that
//! `linkdyn view` and `linkdyn sweep merge` refuse with a clear message; never a page of
//! mismatched files or a row that is not what was computed. Two sweeps into one folder at
//! once: one is refused, naming the other process.
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

mod common;
use common::{linkdyn, temp_dir};

/// Trials per command.
const TRIALS: usize = 50;

fn spawn(args: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_linkdyn"))
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start linkdyn")
}

/// The k-th of a fixed sequence of fractions in [0, 1) (a Weyl sequence: evenly spread,
/// reproducible).
fn fraction(k: usize) -> f64 {
    (k as f64 * 0.618_033_988_749_895).fract()
}

/// Run `args` to the end; its wall time.
fn timed(args: &[&str]) -> Duration {
    let start = Instant::now();
    let o = linkdyn(args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    start.elapsed()
}

/// Start `args`, SIGKILL it after `delay` (or let it end first).
fn kill_after(args: &[&str], delay: Duration) {
    let mut child = spawn(args);
    std::thread::sleep(delay);
    let _ = child.kill();
    child.wait().expect("wait for linkdyn");
}

#[test]
fn a_killed_run_leaves_a_whole_result_or_none() {
    let out = temp_dir("linkdyn-kill", "run");
    let dir = out.to_str().unwrap();
    // A run with a large time series, so that many instants fall in its writing.
    let args = |cycles: &str| {
        vec![
            "run".to_string(),
            "--set".into(),
            format!("simulation.cycles={cycles}"),
            "--set".into(),
            "simulation.output_step=2e-5".into(),
            "--quiet".into(),
            "--out".into(),
            dir.to_string(),
        ]
    };
    let new = args("0.5");
    let new: Vec<&str> = new.iter().map(String::as_str).collect();
    let old = args("0.3");
    let mut old: Vec<&str> = old.iter().map(String::as_str).collect();
    old.push("--view");
    let span = timed(&new);
    let (mut whole_new, mut whole_old, mut refused) = (0, 0, 0);
    for k in 0..TRIALS {
        // The folder holds a complete earlier run, with its viewer.
        timed(&old);
        kill_after(&new, span.mul_f64(1.2 * fraction(k)));
        let summary = out.join("summary.json");
        let view = linkdyn(&[
            "view",
            dir,
            "--out",
            out.join("page.html").to_str().unwrap(),
        ]);
        if !summary.exists() {
            let e = String::from_utf8_lossy(&view.stderr);
            assert!(!view.status.success() && e.contains("summary.json"), "{e}");
            refused += 1;
            continue;
        }
        // A summary is there: its files are the ones written with it, and the viewer
        // builds a page of them.
        linkdyn_io::check_run_files(&out).expect("the files beside summary.json are its own");
        assert!(
            view.status.success(),
            "{}",
            String::from_utf8_lossy(&view.stderr)
        );
        let scenario = linkdyn_io::read_summary_scenario(&summary).unwrap();
        if scenario.simulation.cycles == 0.5 {
            assert!(
                !out.join("view.html").exists(),
                "the earlier run's viewer is left"
            );
            whole_new += 1;
        } else {
            assert!(out.join("view.html").exists());
            whole_old += 1;
        }
    }
    eprintln!(
        "{TRIALS} kills of `linkdyn run` ({:.0} ms a run): {whole_new} left the new run whole, {whole_old} the earlier one, {refused} no summary (refused by view)",
        span.as_secs_f64() * 1e3
    );
    assert_eq!(whole_new + whole_old + refused, TRIALS);
    std::fs::remove_dir_all(&out).ok();
}

/// The sweep's table without its wall-time column.
fn table_without_wall_time(dir: &Path) -> String {
    let text = std::fs::read_to_string(dir.join("sweep.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let skip = header.iter().position(|h| *h == "wall_time_s");
    let keep = |line: &str| {
        line.split(',')
            .enumerate()
            .filter(|(i, _)| Some(*i) != skip)
            .map(|(_, f)| f)
            .collect::<Vec<_>>()
            .join(",")
    };
    std::iter::once(header.join(","))
        .map(|h| keep(&h))
        .chain(lines.map(keep))
        .collect::<Vec<_>>()
        .join("\n")
}

const SWEEP: [&str; 8] = [
    "sweep",
    "--set",
    "simulation.cycles=0.5",
    "--set",
    "joint.model=\"clearance-link\"",
    "--vary",
    "joint.clearance=1e-4:5e-4:8",
    "--keep-series",
];

#[test]
fn a_killed_sweep_resumes_to_the_table_of_an_uninterrupted_one() {
    let reference = temp_dir("linkdyn-kill", "sweep-ref");
    let out = temp_dir("linkdyn-kill", "sweep");
    let merged = temp_dir("linkdyn-kill", "sweep-merged");
    let with_out = |dir: &Path| {
        let mut a: Vec<String> = SWEEP.iter().map(|s| s.to_string()).collect();
        a.extend(["--quiet".into(), "--out".into(), dir.display().to_string()]);
        a
    };
    let reference_args = with_out(&reference);
    let reference_args: Vec<&str> = reference_args.iter().map(String::as_str).collect();
    let span = timed(&reference_args);
    let args = with_out(&out);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let (mut consistent, mut refused) = (0, 0);
    for k in 0..TRIALS {
        kill_after(&args, span.mul_f64(1.2 * fraction(k)));
        // Every row present is sealed and of this plan: a partial merge takes them all, or
        // refuses a folder that has no plan yet.
        let o = linkdyn(&[
            "sweep",
            "merge",
            out.to_str().unwrap(),
            "--partial",
            "--out",
            merged.to_str().unwrap(),
        ]);
        let e = String::from_utf8_lossy(&o.stderr);
        if o.status.success() {
            consistent += 1;
        } else {
            assert!(
                e.contains("not a sweep folder") || e.contains("no such folder"),
                "{e}"
            );
            refused += 1;
        }
    }
    eprintln!(
        "{TRIALS} kills of `linkdyn sweep` ({:.0} ms a sweep): {consistent} left sealed rows of its plan, {refused} no plan yet",
        span.as_secs_f64() * 1e3
    );
    // Resumed, the sweep ends with the uninterrupted table, and every kept series reads.
    timed(&args);
    assert_eq!(
        table_without_wall_time(&out),
        table_without_wall_time(&reference)
    );
    for run in 0..8 {
        let path = out.join("runs").join(format!("{run}.parquet"));
        linkdyn_io::read_table_parquet(&path).expect("a whole series");
    }
    for d in [reference, out, merged] {
        std::fs::remove_dir_all(d).ok();
    }
}

/// Two sweeps of the same grid with other overrides, into one folder at once: one runs,
/// the other is refused naming the first's process; the table is the winner's alone.
#[test]
fn two_sweeps_into_one_folder_do_not_mix() {
    let out = temp_dir("linkdyn-kill", "concurrent");
    let with = |cycles: &str| {
        let mut a: Vec<String> = SWEEP.iter().map(|s| s.to_string()).collect();
        a[2] = format!("simulation.cycles={cycles}");
        a.extend(["--quiet".into(), "--out".into(), out.display().to_string()]);
        a
    };
    let (a, b) = (with("2"), with("1.5"));
    let mut first = spawn(&a.iter().map(String::as_str).collect::<Vec<_>>());
    let mut second = spawn(&b.iter().map(String::as_str).collect::<Vec<_>>());
    let outcome = |child: &mut Child| {
        let status = child.wait().unwrap();
        let mut e = String::new();
        use std::io::Read;
        child.stderr.take().unwrap().read_to_string(&mut e).unwrap();
        (status.success(), e)
    };
    let (ok_a, e_a) = outcome(&mut first);
    let (ok_b, e_b) = outcome(&mut second);
    assert!(ok_a != ok_b, "exactly one runs: {e_a} / {e_b}");
    let (refused, winner_cycles) = if ok_a { (e_b, 2.0) } else { (e_a, 1.5) };
    assert!(
        refused.contains("another sweep is writing this folder (process "),
        "{refused}"
    );
    // Every row is the winner's: its plan, its revolutions.
    let manifest = linkdyn_sweep::folder::read_manifest(&out).unwrap();
    let rows = linkdyn_sweep::row::read_rows(&out).unwrap();
    assert_eq!(rows.len(), 8);
    for r in &rows {
        assert_eq!(r.plan_hash, manifest.plan_hash);
        // The baseline turns at 1 rev/s: the simulated time is the winner's revolutions.
        let duration = r.numbers.iter().find(|(n, _)| n == "duration").unwrap().1;
        assert!((duration - winner_cycles).abs() < 1e-9, "{duration}");
    }
    assert!(manifest
        .sets
        .iter()
        .any(|s| s == &format!("simulation.cycles={winner_cycles}")));
    std::fs::remove_dir_all(&out).ok();
}
