//! Clearance at several joints from the command line: the shipped example
//! (`examples/four-bar-two-clearances.toml`, contact at A and at C) runs with both joints'
//! columns and its energy balance closed; `--set clearances.C.<key>` makes the same run
//! from a file without the table (each key left out at the template's default); an unknown
//! key of the table is an error that names it.
use std::path::{Path, PathBuf};

mod common;
use common::linkdyn;

fn example() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/four-bar-two-clearances.toml")
}

#[test]
fn the_two_clearance_example_runs_and_set_reaches_the_table() {
    let example = example();
    let file = example.to_str().unwrap();
    let one = "--set=simulation.cycles=1";
    let out = common::temp_dir("linkdyn-clearances", "example");
    let (series, summary) = common::run_into(&[file, one], &out);
    let residual = summary["summary"]["energy"]["relative_residual"]
        .as_f64()
        .unwrap();
    assert!(
        residual < 1e-6,
        "energy residual {residual} of the throughput"
    );
    for name in [
        "ex",
        "contact_force",
        "C_ex",
        "C_contact_force",
        "C_force_x",
    ] {
        assert!(series.has(name), "no column {name}");
    }
    let peak = |name: &str| series.column(name).into_iter().fold(0.0, f64::max);
    assert!(peak("C_contact_force") > 10.0 && peak("contact_force") > 10.0);
    assert!(peak("C_impacts") >= 1.0);

    // The same run with C's table given by --set over the baseline's joint keys.
    let sets = [
        "--set=links.crank.modes=0",
        "--set=links.coupler.modes=0",
        "--set=links.rocker.modes=0",
        "--set=joint.model=contact",
        "--set=joint.clearance=0.2e-3",
        "--set=clearances.C.model=contact",
        "--set=clearances.C.clearance=0.1e-3",
        "--set=simulation.output_step=1e-4",
        one,
    ];
    let out_set = common::temp_dir("linkdyn-clearances", "set");
    let (by_set, _) = common::run_into(&sets, &out_set);
    for name in ["current", "C_ex", "ey"] {
        assert_eq!(series.column(name), by_set.column(name), "{name}");
    }

    let o = linkdyn(&["run", "--set", "clearances.C.clearence=1e-4"]);
    assert!(!o.status.success());
    let message = String::from_utf8_lossy(&o.stderr);
    assert!(
        message.contains("unknown key `clearances.C.clearence`")
            && message.contains("`clearances.<joint>.clearance`"),
        "{message}"
    );
}
