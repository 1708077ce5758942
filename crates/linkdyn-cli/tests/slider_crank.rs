//! The slider-crank as a user runs it: the printed template, and the shipped clearance
//! example (`examples/slider-crank-clearance.toml`) against the ideal joint.
use std::path::{Path, PathBuf};

mod common;
use common::{linkdyn, Series};

fn temp_dir(name: &str) -> PathBuf {
    common::temp_dir("linkdyn-sc", name)
}

fn example() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/slider-crank-clearance.toml")
}

fn run(args: &[&str], out: &Path) -> (Series, serde_json::Value) {
    common::run_into(args, out)
}

fn range(v: &[f64]) -> (f64, f64) {
    v.iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        })
}

#[test]
fn the_printed_slider_crank_template_is_a_scenario_file() {
    let o = linkdyn(&["scenario", "--mechanism", "slider-crank"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(text.contains("[links.rod]") && text.contains("[links.slider]"));
    assert!(!text.contains("[links.coupler]"), "{text}");
    let dir = temp_dir("template");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("slider-crank.toml");
    std::fs::write(&file, &text).unwrap();
    // The file and the bare key give the same run: the file states the template's defaults.
    let cycles = "simulation.cycles=0.25";
    let (from_file, _) = run(&[file.to_str().unwrap(), "--set", cycles], &dir.join("a"));
    let (from_key, _) = run(
        &["--set", "mechanism.type=\"slider-crank\"", "--set", cycles],
        &dir.join("b"),
    );
    assert_eq!(from_file.header, from_key.header);
    assert_eq!(from_file.rows, from_key.rows);
    let _ = std::fs::remove_dir_all(&dir);
}

/// The ideal joint's slider acceleration at the head end (θ2 = 0, the first sample) is
/// the closed form −rω²(1 + r/l); with the clearance the impacts raise its peaks by an
/// order of magnitude and the contact force exceeds the ideal joint's largest force at B
/// (m_s times the slider's largest acceleration, no gravity) tenfold, and the energy
/// balance closes.
#[test]
fn the_clearance_example_runs_and_its_impacts_exceed_the_ideal_joint() {
    let dir = temp_dir("example");
    let file = example();
    let file = file.to_str().unwrap();
    let (ideal, _) = run(
        &[file, "--set", "joint.model=\"ideal\""],
        &dir.join("ideal"),
    );
    let (clear, summary) = run(&[file], &dir.join("contact"));

    for s in [&ideal, &clear] {
        for c in [
            "slider_position",
            "slider_velocity",
            "slider_acceleration",
            "guide_force",
            "w_rod_mid",
        ] {
            assert!(s.has(c), "missing {c}");
        }
        assert!(!s.has("theta4") && !s.has("w_coupler_mid"));
        assert!(s.rows.iter().flatten().all(|v| v.is_finite()));
    }
    assert!(clear.has("contact_force") && clear.has("penetration"));

    let (r, l, omega) = (0.05, 0.12, 5000.0 * std::f64::consts::PI / 30.0);
    let head = -r * omega * omega * (1.0 + r / l);
    let a_ideal = ideal.column("slider_acceleration");
    assert!(
        (a_ideal[0] - head).abs() < 1e-9 * head.abs(),
        "{}",
        a_ideal[0]
    );
    // The slider's position at the head end is r + l along the guide.
    let x0 = ideal.column("slider_position")[0];
    assert!((x0 - (r + l)).abs() < 1e-12, "{x0}");

    let (lo, hi) = range(&a_ideal);
    let (clo, chi) = range(&clear.column("slider_acceleration"));
    assert!(
        clo < 5.0 * lo && chi > 5.0 * hi,
        "{clo} {chi} against {lo} {hi}"
    );

    let contact = &summary["summary"]["contact"];
    let impacts = contact["impacts"].as_u64().unwrap();
    assert!(impacts >= 10, "{impacts} impacts in two revolutions");
    let peak = contact["max_contact_force"].as_f64().unwrap();
    let ideal_force = 0.14 * lo.abs().max(hi);
    assert!(
        peak > 10.0 * ideal_force,
        "{peak} N against {ideal_force} N"
    );
    // Penetrations of Hertzian steel contact: a fraction of the clearance.
    let pen = contact["max_penetration"].as_f64().unwrap();
    assert!(pen > 0.0 && pen < 0.5e-3, "{pen}");
    let residual = summary["summary"]["energy"]["relative_residual"]
        .as_f64()
        .unwrap();
    assert!(residual.abs() < 1e-6, "{residual}");
    let _ = std::fs::remove_dir_all(&dir);
}
