//! A custom mechanism as a user runs it: the printed template (a Watt six-bar) is a
//! scenario file, `--set` reaches one body of `[[bodies]]` by name, a file's errors name the
//! table and the key, and the shipped example (`examples/six-bar.toml`) runs with its
//! energy balance closed and its viewer page written.
use std::path::{Path, PathBuf};

mod common;
use common::{linkdyn, Series};

fn temp_dir(name: &str) -> PathBuf {
    common::temp_dir("linkdyn-custom", name)
}

fn example() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/six-bar.toml")
}

fn run(args: &[&str], out: &Path) -> (Series, serde_json::Value) {
    common::run_into(args, out)
}

fn failure(args: &[&str]) -> String {
    let o = linkdyn(args);
    assert!(!o.status.success(), "{args:?} should fail");
    String::from_utf8_lossy(&o.stderr).to_string()
}

#[test]
fn the_printed_custom_template_is_a_scenario_file() {
    let o = linkdyn(&["scenario", "--mechanism", "custom"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8(o.stdout).unwrap();
    assert_eq!(
        text.lines().filter(|l| *l == "[[bodies]]").count(),
        5,
        "{text}"
    );
    assert_eq!(
        text.lines().filter(|l| *l == "[[joints]]").count(),
        7,
        "{text}"
    );
    assert!(!text.contains("[links."), "{text}");
    let dir = temp_dir("template");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("six-bar.toml");
    std::fs::write(&file, &text).unwrap();
    let cycles = "simulation.cycles=0.25";
    let (from_file, _) = run(&[file.to_str().unwrap(), "--set", cycles], &dir.join("a"));
    let (from_key, _) = run(
        &["--set", "mechanism.type=custom", "--set", cycles],
        &dir.join("b"),
    );
    assert_eq!(from_file.header, from_key.header);
    assert_eq!(from_file.rows, from_key.rows);
    for column in ["theta_output", "omega_link", "E_x", "O6_force_y", "torque"] {
        assert!(from_file.has(column), "no {column}: {:?}", from_file.header);
    }
    for four_bar in ["theta3", "theta4", "w_coupler_mid"] {
        assert!(
            !from_file.has(four_bar),
            "{four_bar} in {:?}",
            from_file.header
        );
    }
    // One body's key by name: a heavier output rocker needs more torque.
    let (heavier, _) = run(
        &[
            "--set",
            "mechanism.type=custom",
            "--set",
            cycles,
            "--set",
            "bodies.output.mass=16.0",
        ],
        &dir.join("c"),
    );
    let peak = |s: &Series| {
        s.column("torque")
            .iter()
            .fold(0.0f64, |m, t| m.max(t.abs()))
    };
    assert!(peak(&heavier) > 1.05 * peak(&from_key));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_custom_description_s_errors_name_the_key() {
    let custom = ["run", "--set", "mechanism.type=custom"];
    let with = |set: &str| {
        let mut a = custom.to_vec();
        a.extend(["--set", set]);
        failure(&a)
    };
    let e = with("bodies.output.mas=2.0");
    assert!(
        e.contains("bodies.output.mas") && e.contains("bodies.<body>.mass"),
        "{e}"
    );
    let e = with("bodies.nothing.mass=2.0");
    assert!(
        e.contains("\"nothing\"") && e.contains("crank, coupler"),
        "{e}"
    );
    let e = with("bodies.link.start=nan");
    assert!(e.contains("bodies.link.start"), "{e}");
    // A flexible bar joined off its chord's ends.
    let e = with("bodies.rocker.modes=2");
    assert!(e.contains("bodies.rocker.flexural_rigidity"), "{e}");
    let mut a = custom.to_vec();
    a.extend([
        "--set",
        "bodies.rocker.modes=2",
        "--set",
        "bodies.rocker.flexural_rigidity=1e4",
    ]);
    let e = failure(&a);
    assert!(
        e.contains("joints.D.journal.point") && e.contains("[0.093, 0.06]"),
        "{e}"
    );
    // A key of another mechanism.
    let e = with("links.crank.mass=1.0");
    assert!(
        e.contains("links.crank.mass") && e.contains("custom"),
        "{e}"
    );
    let e = with("mechanism.drive=\"X\"");
    assert!(
        e.contains("mechanism.drive") && e.contains("O2, A, C"),
        "{e}"
    );
}

/// The shipped example: a flexible link and a contact clearance at E. The energy balance
/// closes within the integrator's relative tolerance (rtol = 1e-8) of the throughput
/// (measured 1.7e-9 on the five stages that a resolved mode takes, 3.3e-11 on three), the
/// link vibrates (its ripple is far above the rigid six-bar's none) and the viewer draws
/// it.
#[test]
fn the_six_bar_example_runs_and_closes_its_energy_balance() {
    let dir = temp_dir("example");
    let (series, summary) = run(
        &[
            example().to_str().unwrap(),
            "--set",
            "simulation.cycles=0.5",
            "--view",
        ],
        &dir,
    );
    let relative = summary["summary"]["energy"]["relative_residual"]
        .as_f64()
        .unwrap();
    assert!(
        relative.abs() < 1e-8,
        "energy residual {relative:e} of the throughput"
    );
    let w = series.column("w_link_mid");
    assert!(
        w.iter().any(|v| v.abs() > 1e-6),
        "the flexible link does not bend"
    );
    assert!(series.has("contact_force") && series.has("q_link_3"));
    let page = std::fs::read_to_string(dir.join("view.html")).unwrap();
    assert!(page.contains("custom mechanism"), "the page's title");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A sweep varies one body's key by name; each row is the run of that mechanism.
#[test]
fn a_sweep_varies_a_custom_body_by_name() {
    let dir = temp_dir("sweep");
    let o = linkdyn(&[
        "sweep",
        "--set",
        "mechanism.type=custom",
        "--set",
        "simulation.cycles=0.5",
        "--vary",
        "bodies.output.mass=[1.6,16.0]",
        "--quiet",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(dir.join("sweep.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let at = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 2);
    assert!(rows.iter().all(|r| r[at("status")] == "ok"), "{csv}");
    let peak = |r: &Vec<&str>| r[at("torque.max")].parse::<f64>().unwrap();
    assert!(peak(&rows[1]) > 1.05 * peak(&rows[0]), "{csv}");
    let _ = std::fs::remove_dir_all(&dir);
}
