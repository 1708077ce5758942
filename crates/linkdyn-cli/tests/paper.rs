//! `linkdyn paper --quick`: every file of the study is written, every figure decodes, and
//! every number of `report.md` is what the case's CSV gives.

use linkdyn::analysis::dominant_frequency;
use linkdyn::model::Model;
use linkdyn_study::cases::{study_cases, Case};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;

const FIGURES: [&str; 6] = [
    "fig6_current",
    "fig10_current",
    "speed_effect",
    "journal_orbit",
    "current_spectrum",
    "closed_loop",
];

fn run_quick_study() -> PathBuf {
    let out = std::env::temp_dir().join(format!("linkdyn-paper-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let o = Command::new(env!("CARGO_BIN_EXE_linkdyn"))
        .args(["paper", "--quick", "--quiet", "--out"])
        .arg(&out)
        .output()
        .expect("run linkdyn");
    assert!(
        o.status.success(),
        "linkdyn paper failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    out
}

fn non_empty(path: &Path) {
    let len = std::fs::metadata(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .len();
    assert!(len > 0, "{} is empty", path.display());
}

/// Width and height declared on the SVG root element.
fn svg_size(path: &Path) -> (u32, u32) {
    let text = std::fs::read_to_string(path).unwrap();
    let root = &text[..text.find('>').unwrap()];
    let attr = |name: &str| -> u32 {
        let key = format!(" {name}=\"");
        let start = root.find(&key).unwrap() + key.len();
        root[start..start + root[start..].find('"').unwrap()]
            .parse()
            .unwrap()
    };
    (attr("width"), attr("height"))
}

/// The CSV as named columns.
fn read_csv(path: &Path) -> HashMap<String, Vec<f64>> {
    let mut reader = csv::Reader::from_path(path).unwrap();
    let names: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
    let mut columns: Vec<Vec<f64>> = vec![Vec::new(); names.len()];
    for record in reader.records() {
        for (c, field) in columns.iter_mut().zip(record.unwrap().iter()) {
            c.push(field.parse().unwrap());
        }
    }
    names.into_iter().zip(columns).collect()
}

/// The numbers of a report row, by column title.
fn report_rows(report: &str) -> HashMap<String, HashMap<String, String>> {
    let header: Vec<String> = linkdyn_study::report::TABLE_HEADER
        .trim_matches('|')
        .split('|')
        .map(|s| s.trim().to_string())
        .collect();
    report
        .lines()
        .filter(|l| l.starts_with("| `"))
        .map(|l| {
            let cells: Vec<String> = l
                .trim_matches('|')
                .split('|')
                .map(|s| s.trim().to_string())
                .collect();
            assert_eq!(cells.len(), header.len(), "row {l}");
            let id = cells[0].trim_matches('`').to_string();
            (id, header.iter().cloned().zip(cells).collect())
        })
        .collect()
}

/// `printed` is `value` to the printed precision (half a unit of its last digit).
fn assert_printed(printed: &str, value: f64, what: &str) {
    let p: f64 = printed
        .parse()
        .unwrap_or_else(|_| panic!("{what}: cannot parse {printed:?}"));
    let (mantissa, exponent) = match printed.split_once('e') {
        Some((m, e)) => (m, e.parse::<i32>().unwrap()),
        None => (printed, 0),
    };
    let decimals = mantissa.split_once('.').map_or(0, |(_, d)| d.len()) as i32;
    let half_unit = 0.5 * 10f64.powi(exponent - decimals);
    assert!(
        (p - value).abs() <= 1.001 * half_unit + 1e-12 * value.abs(),
        "{what}: report says {printed}, the CSV gives {value}"
    );
}

fn trapezoid(t: &[f64], f: &[f64]) -> f64 {
    (1..t.len())
        .map(|k| 0.5 * (t[k] - t[k - 1]) * (f[k] + f[k - 1]))
        .sum()
}

fn check_row(case: &Case, row: &HashMap<String, String>, csv: &HashMap<String, Vec<f64>>) {
    let id = case.id();
    let col = |name: &str| &csv[name];
    let (t, i) = (col("t"), col("current"));
    let span = t[t.len() - 1] - t[0];
    let min = i.iter().copied().fold(f64::INFINITY, f64::min);
    let max = i.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let mean = trapezoid(t, i) / span;
    let squares: Vec<f64> = i.iter().map(|x| x * x).collect();
    let rms = (trapezoid(t, &squares) / span).sqrt();
    let abs_max = |v: &[f64]| v.iter().fold(0.0, |m: f64, x| m.max(x.abs()));
    let deviation: Vec<f64> = i
        .iter()
        .zip(col("current_rigid"))
        .map(|(a, b)| a - b)
        .collect();
    let power: Vec<f64> = col("torque")
        .iter()
        .zip(col("omega2"))
        .map(|(tau, w)| (tau * w).abs())
        .collect();
    let residual = abs_max(col("energy_residual"));
    let cell = |name: &str| row[name].as_str();
    assert_printed(cell("i min (A)"), min, &format!("{id} i min"));
    assert_printed(cell("i max (A)"), max, &format!("{id} i max"));
    assert_printed(cell("i mean (A)"), mean, &format!("{id} i mean"));
    assert_printed(cell("i rms (A)"), rms, &format!("{id} i rms"));
    assert_printed(
        cell("peak torque (N m)"),
        abs_max(col("torque")),
        &format!("{id} torque"),
    );
    assert_printed(
        cell("peak deviation from rigid (A)"),
        abs_max(&deviation),
        &format!("{id} deviation"),
    );
    assert_printed(
        cell("energy residual (J)"),
        residual,
        &format!("{id} residual"),
    );
    assert_printed(
        cell("residual / throughput"),
        residual / trapezoid(t, &power),
        &format!("{id} relative residual"),
    );
    match csv.get("impacts") {
        Some(impacts) => assert_eq!(
            cell("impacts"),
            (*impacts.last().unwrap() as usize).to_string(),
            "{id} impacts"
        ),
        None => assert_eq!(cell("impacts"), "—", "{id} impacts"),
    }
    let model = Model::new(&case.scenario(true)).unwrap();
    let dominant = model
        .structural_band_start_hz()
        .and_then(|band| dominant_frequency(t[1] - t[0], &deviation, band));
    match dominant {
        Some(f) => assert_printed(
            cell("dominant frequency (Hz)"),
            f,
            &format!("{id} frequency"),
        ),
        None => assert_eq!(cell("dominant frequency (Hz)"), "—", "{id} frequency"),
    }
}

#[test]
fn quick_study_writes_every_file_and_a_report_that_matches_the_csvs() {
    let out = run_quick_study();
    for name in FIGURES {
        let (png, svg) = (
            out.join(format!("{name}.png")),
            out.join(format!("{name}.svg")),
        );
        non_empty(&png);
        non_empty(&svg);
        let decoder =
            png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&png).unwrap()));
        let reader = decoder
            .read_info()
            .unwrap_or_else(|e| panic!("{name}.png: {e}"));
        let info = reader.info();
        assert_eq!(
            (info.width, info.height),
            svg_size(&svg),
            "{name}: PNG and SVG sizes"
        );
        // Print quality: at least 7 inches wide at 150 dpi, and the resolution recorded.
        assert!(info.width >= 1050, "{name}.png is {} px wide", info.width);
        let dpi = info.pixel_dims.unwrap().xppu as f64 * 0.0254;
        assert!((dpi - 150.0).abs() < 0.1, "{name}.png at {dpi} dpi");
    }
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.contains("## Assumptions the paper does not state"));
    // report.html: the same report, self-contained: each figure inline once as SVG (no
    // image file referred to), the tables as tables, the viewer of the Fig. 10 contact case.
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains("<h2>Assumptions the paper does not state</h2>"));
    assert_eq!(
        html.matches("<figure class=\"figure\"><svg").count(),
        FIGURES.len()
    );
    assert!(html.contains("<table>") && html.contains("<iframe class=\"viewer\""));
    assert!(html.contains(&linkdyn_study::report_html::viewer_case().id()));
    for banned in ["<img", "src=\"http", "href=\"http", "<link", "<script src"] {
        assert!(!html.contains(banned), "report.html has `{banned}`");
    }
    let rows = report_rows(&report);
    let cases = study_cases();
    assert_eq!(rows.len(), cases.len(), "one report row per case");
    for case in &cases {
        let (csv, json) = (
            out.join("cases").join(format!("{}.csv", case.id())),
            out.join("cases").join(format!("{}.json", case.id())),
        );
        non_empty(&csv);
        non_empty(&json);
        let row = rows
            .get(&case.id())
            .unwrap_or_else(|| panic!("no report row for {}", case.id()));
        check_row(case, row, &read_csv(&csv));
    }
    std::fs::remove_dir_all(&out).ok();
}
