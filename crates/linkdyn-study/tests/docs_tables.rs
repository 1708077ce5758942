//! The generated tables of the docs are the code's numbers: each block between
//! `<!-- generated: NAME … -->` and `<!-- end generated -->` is rendered here from fresh
//! runs and must equal the page's. When the numbers change (a change of the numerics, of
//! the model), rewrite the pages with
//!
//! ```sh
//! LINKDYN_BLESS=1 cargo test --release -p linkdyn-study --test docs_tables
//! ```
//!
//! and read the diff: the prose around a table must still say what the table shows.
//! The runs are deterministic (the same binary gives the same bits), so the check is exact.
use linkdyn::model::Model;
use linkdyn::scenario::{JointKind, Scenario};
use linkdyn::simulation::{simulate, Run};
use linkdyn_study::cases::{Case, Links};
use rayon::prelude::*;
use std::path::PathBuf;

fn page(name: &str) -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs")).join(name)
}

fn run(s: &Scenario) -> Run {
    let mut model = Model::new(s).unwrap();
    model.simulation.output_thread = false;
    simulate(&model, &mut |_| {}).unwrap()
}

/// `x` with four significant digits and a Unicode minus.
fn sig4(x: f64) -> String {
    let digits = 3 - x.abs().log10().floor().clamp(-6.0, 3.0) as i32;
    let text = format!("{:.*}", digits.max(0) as usize, x);
    text.replace('-', "−")
}

/// `x` rounded to a whole number, thousands apart by a space, with a Unicode minus.
fn whole(x: f64) -> String {
    let digits = format!("{}", x.abs().round() as u64);
    let mut grouped = String::new();
    for (k, c) in digits.chars().enumerate() {
        if k > 0 && (digits.len() - k) % 3 == 0 {
            grouped.push(' ');
        }
        grouped.push(c);
    }
    if x.round() < 0.0 {
        format!("−{grouped}")
    } else {
        grouped
    }
}

/// Replace (bless) or check the generated block `name` of `file`.
fn check_block(file: &str, name: &str, table: &str) {
    let path = page(file);
    let text = std::fs::read_to_string(&path).unwrap();
    let open = format!("<!-- generated: {name} ");
    let start = text
        .find(&open)
        .unwrap_or_else(|| panic!("{file}: no block `{open}`"));
    let body = start + text[start..].find("-->").unwrap() + 3;
    let end = body
        + text[body..]
            .find("<!-- end generated -->")
            .unwrap_or_else(|| panic!("{file}: block {name} has no end"));
    let fresh = format!("\n{}\n", table.trim_end());
    if std::env::var_os("LINKDYN_BLESS").is_some() {
        let updated = format!("{}{fresh}{}", &text[..body], &text[end..]);
        std::fs::write(&path, updated).unwrap();
    } else {
        assert_eq!(
            text[body..end].trim(),
            fresh.trim(),
            "docs/{file}, table {name}, is not what the code gives: rerun it with \
             LINKDYN_BLESS=1 cargo test --release -p linkdyn-study --test docs_tables"
        );
    }
}

/// The paper's Fig. 10 cases (the study's own scenarios: `linkdyn paper`'s numbers):
/// current min / max / mean with the clearance link and with the contact joint.
#[test]
fn the_fig10_table_of_results_md_is_the_studys() {
    let cells: Vec<(String, String)> = Links::all()
        .par_iter()
        .map(|&links| {
            let stats = |joint| {
                let r = run(&Case::paper(links, joint).scenario(false));
                let c = &r.summary.current;
                let mut cell = format!("{} / {} / {}", sig4(c.min), sig4(c.max), sig4(c.mean));
                if let Some(contact) = &r.summary.contact {
                    cell.push_str(&format!(" ({})", contact.impacts));
                }
                cell
            };
            (stats(JointKind::ClearanceLink), stats(JointKind::Contact))
        })
        .collect();
    let mut table = String::from("| case | clearance link | contact (impacts) |\n|---|---|---|\n");
    for (links, (link, contact)) in Links::all().iter().zip(&cells) {
        let name = match links {
            Links::Rigid => "rigid".to_string(),
            Links::Flexible(_, ei) => format!("EI = {ei}"),
        };
        table.push_str(&format!("| {name} | {link} | {contact} |\n"));
    }
    check_block("results.md", "fig10", &table);
}

/// The slider-crank clearance benchmark of mechanisms.md: the example file with an ideal
/// joint, and with its contact joint without and with friction.
#[test]
fn the_slider_crank_table_of_mechanisms_md_is_the_examples() {
    let file = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/slider-crank-clearance.toml"
    );
    let sets: [&[&str]; 3] = [&["joint.model=\"ideal\""], &[], &["joint.friction=0.01"]];
    let scenario = |sets: &[&str]| {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        linkdyn_io::load_scenario(Some(std::path::Path::new(file)), &sets).unwrap()
    };
    let runs: Vec<Run> = sets.par_iter().map(|sets| run(&scenario(sets))).collect();
    let revolutions = scenario(&[]).simulation.cycles;
    let range = |r: &Run, name: &str, f: &dyn Fn(f64) -> String| {
        let v = r.series.column(name).unwrap();
        let (lo, hi) = v
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), x| {
                (l.min(*x), h.max(*x))
            });
        format!("{} … {}", f(lo), f(hi))
    };
    let contact = |r: &Run, f: &dyn Fn(&linkdyn::output::ContactSummary) -> String| {
        r.summary.contact.as_ref().map_or("—".to_string(), f)
    };
    let row = |label: &str, cell: &dyn Fn(&Run) -> String| {
        let cells: Vec<String> = runs.iter().map(cell).collect();
        format!("| {label} | {} |\n", cells.join(" | "))
    };
    let mut table = String::from(
        "| | ideal joint | clearance, μ = 0 | clearance, μ = 0.01 |\n|---|---|---|---|\n",
    );
    table += &row("slider acceleration (m/s²)", &|r| {
        range(r, "slider_acceleration", &whole)
    });
    table += &row("crank torque (N m)", &|r| {
        format!(
            "{} … {}",
            sig4(r.summary.torque.min),
            sig4(r.summary.torque.max)
        )
    });
    table += &row("peak contact force (N)", &|r| {
        contact(r, &|c| whole(c.max_contact_force))
    });
    table += &row("impacts (per revolution)", &|r| {
        contact(r, &|c| {
            format!("{} ({:.1})", c.impacts, c.impacts as f64 / revolutions)
        })
    });
    table += &row("samples in contact", &|r| {
        contact(r, &|c| format!("{:.0} %", 100.0 * c.contact_fraction))
    });
    table += &row("largest penetration", &|r| {
        contact(r, &|c| format!("{:.0} µm", 1e6 * c.max_penetration))
    });
    table += &row("energy balance (of the throughput)", &|r| {
        format!("{:.1e}", r.summary.energy.relative_residual)
    });
    check_block("mechanisms.md", "slider-crank", &table);
}

/// The declared columns of the scenario of `sets` (over the baseline).
fn declared(sets: &[&str]) -> Vec<linkdyn::output::Declared> {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let s = linkdyn_io::parse_scenario("", "", &sets).unwrap();
    Model::new(&s).unwrap().output_columns()
}

/// The column tables of usage.md are the models' declarations
/// (`Model::output_columns`): the four-bar's with each joint law, a further clearance and
/// the closed loop; what the slider-crank and a custom mechanism (the six-bar template)
/// add.
#[test]
fn the_column_tables_of_usage_md_are_the_declarations() {
    use linkdyn_io::columns::union;
    let four_bar = union([
        declared(&[
            "joint.model=\"contact\"",
            "drive.mode=\"closed-loop\"",
            "clearances.C={model=\"contact\"}",
        ]),
        declared(&["joint.model=\"clearance-link\""]),
    ]);
    // What the other mechanisms add to the baseline four-bar's columns.
    let names: Vec<String> = declared(&[]).into_iter().map(|c| c.name).collect();
    let added = |columns: Vec<linkdyn::output::Declared>| -> Vec<_> {
        columns
            .into_iter()
            .filter(|c| !names.contains(&c.name))
            .collect()
    };
    let slider = added(declared(&["mechanism.type=\"slider-crank\""]));
    let six_bar = added(declared(&["mechanism.type=\"custom\""]));
    let markdown = linkdyn_io::columns_markdown;
    check_block("usage.md", "four_bar_columns", &markdown(&four_bar));
    check_block("usage.md", "slider_crank_columns", &markdown(&slider));
    check_block("usage.md", "custom_columns", &markdown(&six_bar));
}

/// The study's case count, as README.md and docs/study.md state it.
#[test]
fn the_case_count_of_readme_and_study_md_is_the_studys() {
    let n = linkdyn_study::cases::study_cases().len();
    // Whitespace (a line break) counts as one space.
    let words = |file: &str| {
        let text = std::fs::read_to_string(page(file)).unwrap();
        text.split_whitespace().collect::<Vec<_>>().join(" ")
    };
    let (readme, study) = (words("../README.md"), words("study.md"));
    assert!(
        readme.contains(&format!("runs the study's {n} cases")),
        "README.md must say the study runs its {n} cases"
    );
    assert!(
        study.contains(&format!("## Cases ({n})")),
        "docs/study.md must head its cases `## Cases ({n})`"
    );
}

/// The four-bar with two contact clearances of mechanisms.md (`examples/`), against the
/// same four-bar with the clearance at A alone.
#[test]
fn the_two_clearances_table_of_mechanisms_md_is_the_examples() {
    let file = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/four-bar-two-clearances.toml"
    );
    let both = linkdyn_io::load_scenario(Some(std::path::Path::new(file)), &[]).unwrap();
    // The example without its `[clearances.C]` table.
    let alone: Vec<String> = [
        "links.crank.modes=0",
        "links.coupler.modes=0",
        "links.rocker.modes=0",
        "joint.model=\"contact\"",
        "joint.clearance=0.2e-3",
        "simulation.cycles=2",
        "simulation.output_step=1e-4",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let alone = linkdyn_io::parse_scenario("", "", &alone).unwrap();
    let runs: Vec<Run> = [both, alone].par_iter().map(run).collect();
    let (both, alone) = (&runs[0], &runs[1]);
    let at = |r: &Run, f: &dyn Fn(&linkdyn::output::ContactSummary) -> String| {
        let a = f(r.summary.contact.as_ref().unwrap());
        let c = r
            .summary
            .other_contacts
            .iter()
            .find(|c| c.joint == "C")
            .map_or("—".to_string(), |c| f(&c.contact));
        format!("{a} / {c}")
    };
    let row = |label: &str, cell: &dyn Fn(&Run) -> String| {
        format!("| {label} | {} | {} |\n", cell(both), cell(alone))
    };
    let mut table =
        String::from("| | contact at A and C (the example) | at A alone |\n|---|---|---|\n");
    table += &row("impacts at A / C", &|r| at(r, &|c| c.impacts.to_string()));
    table += &row("samples in contact at A / C", &|r| {
        at(r, &|c| format!("{:.1} %", 100.0 * c.contact_fraction))
    });
    table += &row("peak contact force at A / C (kN)", &|r| {
        at(r, &|c| format!("{:.2}", c.max_contact_force / 1e3))
    });
    table += &row("largest penetration at A / C (µm)", &|r| {
        at(r, &|c| format!("{:.1}", 1e6 * c.max_penetration))
    });
    table += &row("crank torque (N m)", &|r| {
        format!(
            "{} … {}",
            whole(r.summary.torque.min),
            whole(r.summary.torque.max)
        )
    });
    table += &row("energy balance (of the throughput)", &|r| {
        let e = &r.summary.energy;
        format!("{:.1e} of {:.1} J", e.relative_residual, e.throughput)
    });
    check_block("mechanisms.md", "two-clearances", &table);
}
