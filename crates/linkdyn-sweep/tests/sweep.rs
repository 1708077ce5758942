//! Sweeps: rows equal single runs, shards merge into the unsharded table, a resumed sweep
//! reuses its rows and recomputes a corrupted one, a failed run is an error row.
use linkdyn::model::Model;
use linkdyn::simulation::simulate;
use linkdyn_io::{read_table_parquet, Cells, Table};
use linkdyn_sweep::{merge, parse_vary, plan, row, run_sweep, Outcome, Sampling, Sweep};
use std::path::PathBuf;

const RIGID: [&str; 4] = [
    "links.crank.modes=0",
    "links.coupler.modes=0",
    "links.rocker.modes=0",
    "simulation.cycles=0.25",
];

fn folder(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("linkdyn-sweep-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn sweep(out: PathBuf, varies: &[&str], shard: Option<(usize, usize)>) -> Sweep {
    let varies: Vec<_> = varies.iter().map(|v| parse_vary(v).unwrap()).collect();
    let mut sets: Vec<String> = RIGID.iter().map(|s| s.to_string()).collect();
    sets.push("joint.model=\"clearance-link\"".into());
    Sweep {
        scenario_text: String::new(),
        scenario_origin: String::new(),
        sets,
        plan: plan(&varies, Sampling::Grid, 0).unwrap(),
        out,
        shard,
        keep_series: false,
        observe: None,
    }
}

fn go(s: &Sweep) -> Outcome {
    run_sweep(s, &|_, _| {}).unwrap()
}

/// The table without the wall-time column (the only number that differs between two
/// computations of the same run).
fn without_wall_time(mut t: Table) -> Table {
    t.columns.retain(|c| c.name != "wall_time_s");
    t
}

fn numbers<'a>(t: &'a Table, name: &str) -> &'a [Option<f64>] {
    match &t
        .column(name)
        .unwrap_or_else(|| panic!("no column {name}"))
        .cells
    {
        Cells::Number(v) => v,
        Cells::Text(_) => panic!("{name} is text"),
    }
}

/// Every number of a row is bit for bit the summary of the same run made alone.
#[test]
fn rows_equal_single_runs() {
    let out = folder("single");
    let s = sweep(
        out.clone(),
        &["joint.clearance=[1e-4, 3e-4]", "drive.speed=6:12:2"],
        None,
    );
    let o = go(&s);
    assert_eq!((o.runs, o.reused, o.failed), (4, 0, 0));
    let table = read_table_parquet(&out.join("sweep.parquet")).unwrap();
    assert_eq!(table.rows(), 4);
    assert_eq!(
        numbers(&table, "joint.clearance"),
        [Some(1e-4), Some(1e-4), Some(3e-4), Some(3e-4)]
    );
    assert_eq!(
        numbers(&table, "drive.speed"),
        [Some(6.0), Some(12.0), Some(6.0), Some(12.0)]
    );
    for (k, (c, w)) in [(1e-4, 6.0), (1e-4, 12.0), (3e-4, 6.0), (3e-4, 12.0)]
        .into_iter()
        .enumerate()
    {
        let mut sets = s.sets.clone();
        sets.push(format!("joint.clearance={c:e}"));
        sets.push(format!("drive.speed={w}"));
        let scenario = linkdyn_io::load_scenario(None, &sets).unwrap();
        assert_eq!(scenario.joint.clearance, c);
        let stored: linkdyn_sweep::row::Row =
            serde_json::from_str(&std::fs::read_to_string(row::row_path(&out, k)).unwrap())
                .unwrap();
        assert_eq!(
            stored.scenario_hash,
            row::scenario_hash(&scenario),
            "run {k}: the same scenario"
        );
        let run = simulate(&Model::new(&scenario).unwrap(), &mut |_| {}).unwrap();
        let alone = row::flatten_summary(&serde_json::to_value(&run.summary).unwrap());
        assert!(alone.len() > 30, "{} numbers", alone.len());
        for (name, value) in alone.iter().filter(|(n, _)| n != "wall_time_s") {
            assert_eq!(
                numbers(&table, name)[k].map(f64::to_bits),
                Some(value.to_bits()),
                "run {k}, {name}"
            );
        }
    }
    std::fs::remove_dir_all(&out).ok();
}

/// The shards 1/3, 2/3 and 3/3 merged give the unsharded table (order and values), and a
/// resumed sweep reuses every stored row but a corrupted one, which it recomputes.
#[test]
fn shards_merge_into_the_full_table_and_a_sweep_resumes() {
    let varies = ["joint.clearance=1e-4:5e-4:5"];
    let full = folder("full");
    go(&sweep(full.clone(), &varies, None));
    let shards: Vec<PathBuf> = (1..=3)
        .map(|k| {
            let dir = folder(&format!("shard{k}"));
            let o = go(&sweep(dir.clone(), &varies, Some((k, 3))));
            assert_eq!(o.runs, [2, 2, 1][k - 1]);
            dir
        })
        .collect();
    let merged = folder("merged");
    merge(&shards, &merged, false).unwrap();
    let read =
        |dir: &PathBuf| without_wall_time(read_table_parquet(&dir.join("sweep.parquet")).unwrap());
    assert_eq!(read(&merged), read(&full));

    // Resume: everything is reused; a corrupted row is recomputed to the same numbers.
    let again = go(&sweep(full.clone(), &varies, None));
    assert_eq!((again.runs, again.reused), (5, 5));
    std::fs::write(row::row_path(&full, 3), "{\"run\": 3, \"scen").unwrap();
    let before = read(&full);
    let again = go(&sweep(full.clone(), &varies, None));
    assert_eq!((again.runs, again.reused), (5, 4));
    assert_eq!(read(&full), before);
    // A changed scenario is not reused.
    let mut changed = sweep(full.clone(), &varies, None);
    changed.sets.push("motor.resistance=0.5".into());
    assert_eq!(go(&changed).reused, 0);
    for dir in shards.iter().chain([&full, &merged]) {
        std::fs::remove_dir_all(dir).ok();
    }
}

/// A run that fails (here an invalid coupler length) is a row with status `error` and the
/// message naming the key; the other runs are unaffected.
#[test]
fn a_failed_run_is_an_error_row() {
    let out = folder("failed");
    let o = go(&sweep(
        out.clone(),
        &["links.coupler.length=[0.295, -1.0]"],
        None,
    ));
    assert_eq!((o.runs, o.failed), (2, 1));
    let table = read_table_parquet(&out.join("sweep.parquet")).unwrap();
    let text = |name: &str| match &table.column(name).unwrap().cells {
        Cells::Text(v) => v.clone(),
        Cells::Number(_) => unreachable!(),
    };
    assert_eq!(text("status"), [Some("ok".into()), Some("error".into())]);
    let error = text("error")[1].clone().unwrap();
    assert!(error.contains("links.coupler.length = -1"), "{error}");
    assert!(
        numbers(&table, "current.max")[0].is_some() && numbers(&table, "current.max")[1].is_none()
    );
    let csv = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    assert!(csv.lines().count() == 3 && csv.contains("error"), "{csv}");
    std::fs::remove_dir_all(&out).ok();
}

/// `--keep-series` writes each run's time series as `runs/<run>.parquet`, the columns of
/// `timeseries.csv`.
#[test]
fn kept_series_are_the_runs_time_series() {
    let out = folder("series");
    let mut s = sweep(out.clone(), &["joint.clearance=[1e-4, 2e-4]"], None);
    s.keep_series = true;
    go(&s);
    for run in 0..2 {
        let t = read_table_parquet(&out.join("runs").join(format!("{run}.parquet"))).unwrap();
        assert_eq!(t.columns[0].name, "t");
        assert!(t.column("current").is_some() && t.column("alpha2").is_some());
        assert!(t.rows() > 100, "{}", t.rows());
    }
    std::fs::remove_dir_all(&out).ok();
}

/// `run_rows` (the bindings' runner) gives the rows `run_sweep` stores, in the order asked,
/// and a set cancel flag makes every run a `cancelled` error row at once.
#[test]
fn run_rows_are_the_stored_rows_and_stop_when_cancelled() {
    use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
    let out = folder("run-rows");
    let s = sweep(out.clone(), &["joint.clearance=[1e-4, 2e-4, 3e-4]"], None);
    go(&s);
    let done = AtomicUsize::new(0);
    let count = || {
        done.fetch_add(1, Ordering::Relaxed);
    };
    let rows = linkdyn_sweep::run_rows(&s, &[2, 0], &AtomicBool::new(false), &count);
    assert_eq!(done.load(Ordering::Relaxed), 2);
    let stored = row::read_rows(&out).unwrap();
    for r in &rows {
        let same = stored.iter().find(|q| q.run == r.run).unwrap();
        let strip = |r: &row::Row| {
            let mut r = r.clone();
            r.numbers.retain(|(n, _)| n != "wall_time_s");
            // The checksum covers the wall time.
            r.checksum.clear();
            r
        };
        assert_eq!(strip(r), strip(same));
    }
    assert_eq!(rows.iter().map(|r| r.run).collect::<Vec<_>>(), [2, 0]);
    let cancelled = linkdyn_sweep::run_rows(&s, &[0, 1], &AtomicBool::new(true), &|| {});
    for r in cancelled {
        assert_eq!(r.status, "error");
        assert!(
            r.error.as_deref().unwrap().starts_with("cancelled at t = "),
            "{:?}",
            r.error
        );
    }
    std::fs::remove_dir_all(&out).ok();
}

/// `Sweep::build` refuses what would fail every run, before any runs.
#[test]
fn build_checks_the_shared_scenario_and_the_first_run() {
    let build = |sets: &[&str], varies: &[&str], sample: Option<&str>| {
        Sweep::build(
            String::new(),
            String::new(),
            sets.iter().map(|s| s.to_string()).collect(),
            &varies.iter().map(|s| s.to_string()).collect::<Vec<_>>(),
            sample,
            1,
        )
        .map(|s| s.plan.points.len())
        .map_err(|e| e.to_string())
    };
    assert_eq!(build(&[], &["joint.clearance=[1e-4, 2e-4]"], None), Ok(2));
    assert_eq!(
        build(&[], &["joint.clearance=1e-4:2e-4:5"], Some("lhs:3")),
        Ok(3)
    );
    let e = build(&[], &["joint.clearence=[1e-4]"], None).unwrap_err();
    assert!(e.contains("unknown key `joint.clearence`"), "{e}");
    let e = build(&["drive.sped=1"], &["joint.clearance=[1e-4]"], None).unwrap_err();
    assert!(e.contains("unknown key `drive.sped`"), "{e}");
    let e = build(&[], &["joint.clearance=[\"wide\"]"], None).unwrap_err();
    assert!(e.starts_with("joint.clearance:"), "{e}");
    assert!(build(&[], &[], None)
        .unwrap_err()
        .contains("at least one --vary"));
}

/// `merge` joins only the shards of one plan, names what is missing, and writes a
/// partial table only when asked (naming the runs it lacks).
#[test]
fn merge_refuses_shards_that_do_not_belong_together() {
    let varies = ["joint.clearance=1e-4:5e-4:4"];
    let shard = |name: &str, k: usize, n: usize, extra: Option<&str>, varies: &[&str]| {
        let dir = folder(name);
        let mut s = sweep(dir.clone(), varies, Some((k, n)));
        s.sets.extend(extra.map(str::to_string));
        go(&s);
        dir
    };
    let a1 = shard("m-a1", 1, 2, None, &varies);
    let a2 = shard("m-a2", 2, 2, None, &varies);
    let b1 = shard("m-b1", 1, 3, None, &varies);
    let extra = shard("m-extra", 2, 2, Some("motor.resistance=0.5"), &varies);
    let other = shard("m-other", 2, 2, None, &["joint.clearance=1e-4:5e-4:6"]);
    let out = folder("m-out");
    let err = |dirs: &[&PathBuf]| {
        let dirs: Vec<PathBuf> = dirs.iter().map(|d| (*d).clone()).collect();
        merge(&dirs, &out, false).unwrap_err().to_string()
    };
    let e = err(&[&a1]);
    assert!(e.contains("shard 2/2 of this sweep is missing"), "{e}");
    let e = err(&[&a1, &extra]);
    assert!(
        e.contains("not shards of one sweep") && e.contains("motor.resistance=0.5"),
        "{e}"
    );
    let e = err(&[&a1, &other]);
    assert!(e.contains("not shards of one sweep"), "{e}");
    let e = err(&[&a1, &b1]);
    assert!(e.contains("shard 1/2") && e.contains("shard 1/3"), "{e}");
    let e = err(&[&a1, &a1]);
    assert!(e.contains("both hold shard 1/2"), "{e}");
    let empty = folder("m-empty");
    let e = err(&[&empty]);
    assert!(e.contains("no such folder"), "{e}");
    std::fs::create_dir_all(&empty).unwrap();
    let e = err(&[&empty]);
    assert!(e.contains("not a sweep folder"), "{e}");

    // A partial merge writes the rows present and names the missing runs (1 and 3).
    let o = merge(std::slice::from_ref(&a1), &out, true).unwrap();
    assert_eq!((o.runs, o.missing.clone()), (2, vec![1, 3]));
    // The full merge into the same folder is the unsharded table.
    let o = merge(&[a1.clone(), a2.clone()], &out, false).unwrap();
    assert_eq!((o.runs, o.missing.len()), (4, 0));
    // An unfinished shard (a row removed) is named, not merged.
    std::fs::remove_file(row::row_path(&a2, 3)).unwrap();
    let e = err(&[&a1, &a2]);
    assert!(
        e.contains("1 of the sweep's 4 runs") && e.contains("runs 3"),
        "{e}"
    );
    // An edited row is refused by its checksum.
    let path = row::row_path(&a1, 0);
    let text = std::fs::read_to_string(&path).unwrap();
    std::fs::write(&path, text.replacen("\"ok\"", "\"error\"", 1)).unwrap();
    let e = merge(std::slice::from_ref(&a1), &out, true)
        .unwrap_err()
        .to_string();
    assert!(e.contains("does not match its checksum"), "{e}");
    for d in [a1, a2, b1, extra, other, out, empty] {
        std::fs::remove_dir_all(d).ok();
    }
}

/// A resumed sweep trusts a stored row only when its checksum matches (an edited number,
/// a faked status, a missing field) and a kept series only when its file's does (a
/// truncated parquet); a smaller plan removes the rows of the larger one; a shard may not
/// resume into another shard's folder.
#[test]
fn resume_checks_what_it_reuses() {
    let out = folder("tamper");
    let mut s = sweep(out.clone(), &["joint.clearance=[1e-4, 2e-4, 3e-4]"], None);
    s.keep_series = true;
    go(&s);
    let read = || without_wall_time(read_table_parquet(&out.join("sweep.parquet")).unwrap());
    let before = read();
    // Edit a number of row 0, fake the status of row 1, truncate the series of run 2.
    let p0 = row::row_path(&out, 0);
    let mut r0: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&p0).unwrap()).unwrap();
    r0["numbers"][0][1] = serde_json::json!(123.0);
    std::fs::write(&p0, r0.to_string()).unwrap();
    let p1 = row::row_path(&out, 1);
    let t1 = std::fs::read_to_string(&p1).unwrap();
    std::fs::write(&p1, t1.replacen("\"ok\"", "\"error\"", 1)).unwrap();
    let series = linkdyn_sweep::series_path(&out, 2);
    let bytes = std::fs::read(&series).unwrap();
    std::fs::write(&series, &bytes[..bytes.len() / 2]).unwrap();
    let o = go(&s);
    assert_eq!(
        (o.runs, o.reused),
        (3, 0),
        "every tampered run is recomputed"
    );
    assert_eq!(read(), before);
    read_table_parquet(&series).expect("the series is whole again");
    // Unchanged: everything is reused.
    assert_eq!(go(&s).reused, 3);

    // A smaller plan into the same folder: the third row goes, the first two are reused.
    let small = {
        let mut t = sweep(out.clone(), &["joint.clearance=[1e-4, 2e-4]"], None);
        t.keep_series = true;
        t
    };
    let o = go(&small);
    assert_eq!((o.runs, o.reused, o.removed), (2, 2, 1));
    assert!(!row::row_path(&out, 2).exists() && !series.exists());
    assert_eq!(read().rows(), 2);

    // A shard of a plan into the folder that holds the whole of it is refused.
    let mut shard = small.clone();
    shard.shard = Some((1, 2));
    let e = run_sweep(&shard, &|_, _| {}).unwrap_err().to_string();
    assert!(
        e.contains("holds the whole sweep of this sweep, not shard 1/2"),
        "{e}"
    );
    // While another writer holds the folder, a sweep is refused, naming the process.
    let lock = linkdyn_sweep::folder::lock(&out).unwrap();
    let e = run_sweep(&small, &|_, _| {}).unwrap_err().to_string();
    assert!(e.contains("another sweep is writing this folder"), "{e}");
    drop(lock);
    go(&small);
    std::fs::remove_dir_all(&out).ok();
}
