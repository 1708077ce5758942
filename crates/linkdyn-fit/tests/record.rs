//! Bad records are refused naming the row: missing samples, NaN, times that do not
//! increase, too low a sampling rate, a missing column, too short a record.
use linkdyn_fit::record::Record;
use linkdyn_fit::{fit, Settings, Unknown};

fn csv(name: &str, rows: impl Iterator<Item = (f64, f64)>) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("linkdyn-fit-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    let mut text = String::from("t,current\n");
    for (t, i) in rows {
        text += &format!("{t},{i}\n");
    }
    std::fs::write(&path, text).unwrap();
    path
}

fn sine(n: usize, dt: f64) -> impl Iterator<Item = (f64, f64)> {
    (0..n).map(move |k| (k as f64 * dt, (k as f64 * dt * std::f64::consts::TAU).sin()))
}

fn error(path: &std::path::Path) -> String {
    Record::read(path, "t", "current").unwrap_err().to_string()
}

#[test]
fn bad_records_are_refused_naming_the_row() {
    let good = csv("good.csv", sine(5000, 1e-3));
    let r = Record::read(&good, "t", "current").unwrap();
    assert!(
        r.t.len() == 5000 && (r.step() - 1e-3).abs() < 1e-15,
        "{}",
        r.step()
    );

    let nan = csv(
        "nan.csv",
        sine(5000, 1e-3).map(|(t, i)| (t, if t == 0.5 { f64::NAN } else { i })),
    );
    let e = error(&nan);
    assert!(
        e.contains("row 501") && e.contains("`current` is NaN"),
        "{e}"
    );
    let back = csv(
        "back.csv",
        sine(5000, 1e-3).map(|(t, i)| (if (t - 0.3).abs() < 1e-9 { 0.1 } else { t }, i)),
    );
    let e = error(&back);
    assert!(
        e.contains("row 301") && e.contains("times must increase"),
        "{e}"
    );
    let gap = csv(
        "gap.csv",
        sine(5000, 1e-3).filter(|(t, _)| (t - 0.7).abs() > 1e-9),
    );
    let e = error(&gap);
    assert!(
        e.contains("rows 700 to 701") && e.contains("missing samples"),
        "{e}"
    );
    let slow = csv("slow.csv", sine(500, 2e-3));
    let e = error(&slow);
    assert!(
        e.contains("500.0 Hz") && e.contains("at least 1000 Hz"),
        "{e}"
    );
    let e = Record::read(&good, "time", "current")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("no column `time` (--time)") && e.contains("t, current"),
        "{e}"
    );

    // Two revolutions at 1 rev/s: too short for a fit.
    let short = Record::read(&csv("short.csv", sine(2000, 1e-3)), "t", "current").unwrap();
    let at =
        |_: &[(String, f64)]| linkdyn_io::parse_scenario("", "", &[]).map_err(|e| e.to_string());
    let unknown = Unknown::parse("joint.clearance=1e-4:1e-3").unwrap();
    let e = fit(&short, &at, &[unknown], &Settings::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("1.999 s, 2.00 revolutions") && e.contains("at least 3"),
        "{e}"
    );
    for bad in [
        "joint.clearance",
        "joint.clearance=1:",
        "joint.clearance=2e-4:1e-4",
        "k=a:b",
    ] {
        assert!(Unknown::parse(bad).is_err(), "{bad}");
    }
}
