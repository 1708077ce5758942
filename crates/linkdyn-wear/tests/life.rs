//! A joint's life against what it must hold: the extrapolation converges as the updates
//! are halved, its cost is linear in the updates, it keeps the worn volume, the energy
//! balance closes on every changing profile, and a life cut short resumes to the same
//! rows.

use linkdyn::scenario::{JointKind, JournalStart, Scenario};
use linkdyn_wear::{run_life, Life, Settings};
use std::sync::atomic::{AtomicBool, Ordering};

/// The rigid four-bar with a worn contact joint at A (k = 1e-4, H = 6 GPa, L = 20 mm).
const SCENARIO: &str = r#"
[joint]
model = "contact"
initial = "centred"
[joint.wear]
coefficient = 1e-4
hardness = 6e9
length = 0.02
[links.crank]
modes = 0
[links.coupler]
modes = 0
[links.rocker]
modes = 0
"#;

fn settings(updates: usize) -> Settings {
    Settings {
        hours: 8.0,
        updates,
        max_change: 1.0,
        transient: 0.5,
        revolutions: 3.0,
        smooth: 60.0,
        ..Settings::default()
    }
}

fn life(updates: usize) -> Life {
    let scenario = linkdyn_io::parse_scenario(SCENARIO, "", &[]).unwrap();
    let mut life = Life::start(&scenario).unwrap();
    linkdyn_wear::simulate(
        &scenario,
        &settings(updates),
        &mut life,
        &AtomicBool::new(false),
        &mut |_| Ok(()),
    )
    .unwrap();
    life
}

fn gap(life: &Life, hours: f64) -> f64 {
    let rows = &life.rows;
    let k = rows.iter().position(|r| r.hours >= hours - 1e-9).unwrap();
    if k == 0 {
        return rows[0].block.joints[0].largest_gap;
    }
    let (a, b) = (&rows[k - 1], &rows[k]);
    let (ga, gb) = (a.block.joints[0].largest_gap, b.block.joints[0].largest_gap);
    ga + (hours - a.hours) / (b.hours - a.hours) * (gb - ga)
}

/// Halving every interval changes the gap against hours by under 2 % (the issue's bound;
/// measured 0.03 % of the gap, 0.8 % of its growth), the growth itself by under 10 %;
/// the cost is linear in the updates (the steps a block takes grow with the wear, so the
/// ratio is that of the blocks within 25 %); the extrapolated volume is the one the depth
/// increments hold; and every block's energy balance closes.
#[test]
fn the_extrapolation_converges_and_keeps_the_volume() {
    let (coarse, fine) = (life(2), life(4));
    assert!(
        coarse.stopped.is_none() && fine.stopped.is_none(),
        "{:?} {:?}",
        coarse.stopped,
        fine.stopped
    );
    assert_eq!((coarse.rows.len(), fine.rows.len()), (3, 5));
    let c = coarse.joints[0].clearance;
    for r in &coarse.rows {
        let (a, b) = (gap(&coarse, r.hours), gap(&fine, r.hours));
        println!(
            "at {} h: gap {a:.6e} against {b:.6e} ({:.2e}), growth {:.2e}",
            r.hours,
            (a - b).abs() / b,
            ((a - b) / (b - c)).abs()
        );
        assert!(
            (a - b).abs() < 0.02 * b,
            "at {} h: {a} against {b}",
            r.hours
        );
        if r.hours > 0.0 {
            let growth = ((a - c) - (b - c)).abs() / (b - c);
            assert!(
                growth < 0.10,
                "at {} h the growth differs by {growth}",
                r.hours
            );
        }
    }
    assert!(
        gap(&fine, 8.0) > c * 1.01,
        "the joint wears: {}",
        gap(&fine, 8.0)
    );
    let steps = |l: &Life| l.rows.iter().map(|r| r.block.steps).sum::<usize>() as f64;
    let ratio = steps(&fine) / steps(&coarse) / (5.0 / 3.0);
    println!(
        "steps: {} against {} (ratio over the blocks' {ratio:.3})",
        steps(&fine),
        steps(&coarse)
    );
    assert!(
        (ratio - 1.0).abs() < 0.25,
        "steps ratio over blocks ratio {ratio}"
    );
    // The volume the rows hold is the depth the profiles gained over the bins' area.
    let j = &fine.joints[0];
    let area = 0.02 * (j.journal_radius + j.clearance) * 2.0 * std::f64::consts::PI / j.bins as f64;
    let last = fine.rows.len() - 1;
    let gained: f64 = fine.profiles[last][0]
        .iter()
        .zip(&fine.profiles[0][0])
        .map(|(a, b)| a - b)
        .sum::<f64>()
        * area;
    let volume = fine.rows[last].volume[0];
    assert!(
        ((gained - volume) / volume).abs() < 1e-9,
        "{gained} against {volume}"
    );
    for r in fine.rows.iter().chain(&coarse.rows) {
        assert!(
            r.block.energy_residual < 1e-6,
            "update {}: {}",
            r.update,
            r.block.energy_residual
        );
    }
}

/// A life cancelled after its first update resumes from its folder to the rows of a
/// life run at once (wall times aside), and a folder of another life is refused.
#[test]
fn a_cut_life_resumes_to_the_same_rows() {
    let dir = std::env::temp_dir().join(format!("linkdyn-wear-resume-{}", std::process::id()));
    let whole = std::env::temp_dir().join(format!("linkdyn-wear-whole-{}", std::process::id()));
    for d in [&dir, &whole] {
        std::fs::remove_dir_all(d).ok();
    }
    let s = settings(2);
    let cancel = AtomicBool::new(false);
    let cut = run_life((SCENARIO, "", &[]), &s, None, &dir, &cancel, &mut |life| {
        if life.rows.len() == 1 {
            cancel.store(true, Ordering::Relaxed);
        }
    });
    assert!(
        matches!(cut, Err(linkdyn_wear::WearError::Cancelled { update: 1 })),
        "{cut:?}"
    );
    cancel.store(false, Ordering::Relaxed);
    run_life(
        (SCENARIO, "", &[]),
        &s,
        Some(2.02e-4),
        &dir,
        &cancel,
        &mut |_| {},
    )
    .unwrap();
    run_life(
        (SCENARIO, "", &[]),
        &s,
        Some(2.02e-4),
        &whole,
        &cancel,
        &mut |_| {},
    )
    .unwrap();
    let rows = |d: &std::path::Path| -> Vec<linkdyn_wear::Row> {
        let mut r: Vec<linkdyn_wear::Row> =
            serde_json::from_str(&std::fs::read_to_string(d.join("rows.json")).unwrap()).unwrap();
        for row in &mut r {
            row.block.wall_s = 0.0;
        }
        r
    };
    assert_eq!(rows(&dir), rows(&whole));
    for f in [
        "wear.csv",
        "wear.md",
        "wear.html",
        "wear.svg",
        "profiles.svg",
        "worn.toml",
        "profile_A.csv",
    ] {
        assert!(dir.join(f).is_file(), "{f}");
    }
    // The worn scenario runs, on the profile at the end.
    let worn = linkdyn_io::load_scenario(Some(&dir.join("worn.toml")), &[]).unwrap();
    let points = worn.joint.wear.profile_points.as_ref().unwrap();
    let last = serde_json::from_str::<Vec<linkdyn_wear::Row>>(
        &std::fs::read_to_string(dir.join("rows.json")).unwrap(),
    )
    .unwrap();
    let deepest = points.iter().map(|p| p.1).fold(0.0, f64::max);
    assert!(
        (deepest + worn.joint.clearance - last[2].block.joints[0].largest_gap).abs()
            < 1e-12 * deepest.max(1e-12) + 1e-18
    );
    assert_eq!(
        (worn.joint.model, worn.joint.initial),
        (JointKind::Contact, JournalStart::Centred)
    );
    // Another life into the same folder is refused, naming what differs.
    let other = Settings {
        revolutions: 4.0,
        ..s.clone()
    };
    let e = run_life(
        (SCENARIO, "", &[]),
        &other,
        None,
        &dir,
        &cancel,
        &mut |_| {},
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("holds another life") && e.contains("revolutions"),
        "{e}"
    );
    for d in [&dir, &whole] {
        std::fs::remove_dir_all(d).ok();
    }
}

/// Bad settings and a scenario that does not wear are refused with what was expected.
#[test]
fn a_life_needs_a_wearing_joint_and_good_settings() {
    let e = Life::start(&Scenario::default()).unwrap_err().to_string();
    assert!(e.contains("joint.wear.coefficient"), "{e}");
    for (bad, word) in [
        (
            Settings {
                hours: -1.0,
                ..Settings::default()
            },
            "--hours",
        ),
        (
            Settings {
                updates: 0,
                ..Settings::default()
            },
            "--update",
        ),
        (
            Settings {
                max_change: 0.0,
                ..Settings::default()
            },
            "--max-change",
        ),
        (
            Settings {
                revolutions: f64::NAN,
                ..Settings::default()
            },
            "--revolutions",
        ),
        (
            Settings {
                smooth: 400.0,
                ..Settings::default()
            },
            "--smooth",
        ),
    ] {
        let e = bad.check().unwrap_err().to_string();
        assert!(e.contains(word) && e.contains("expected"), "{e}");
    }
    // The moving average keeps the sum, and a round bearing is convex (1).
    let v: Vec<f64> = (0..36).map(|k| if k < 4 { 1.0 } else { 0.0 }).collect();
    let s = linkdyn_wear::smoothed(&v, 50.0);
    assert!((s.iter().sum::<f64>() - 4.0).abs() < 1e-12);
    assert!((linkdyn_wear::convexity(2e-4, &vec![0.0; 36]).0 - 1.0).abs() < 1e-12);
}

/// An extrapolated profile is worn only within the model's bounds: a depth below 0 (a
/// negative rate's bin, named) or beyond 10 × the clearance stops the life with its
/// reason, and nothing is clipped.
#[test]
fn a_profile_out_of_its_bounds_stops_the_life_naming_it() {
    let scenario = linkdyn_io::parse_scenario(SCENARIO, "", &[]).unwrap();
    let (joints, profiles) = linkdyn_wear::worn_joints(&scenario).unwrap();
    assert_eq!(linkdyn_wear::unfit_profile(&joints, &profiles), None);
    let c = joints[0].clearance;
    let mut negative = profiles.clone();
    negative[0][90] = -1e-9;
    let why = linkdyn_wear::unfit_profile(&joints, &negative).unwrap();
    assert!(
        why.contains("negative depth") && why.contains("bin 90") && why.contains("joint A"),
        "{why}"
    );
    let mut deep = profiles.clone();
    deep[0][3] = 10.0 * c * (1.0 + 1e-9);
    let why = linkdyn_wear::unfit_profile(&joints, &deep).unwrap();
    assert!(why.contains("worn out"), "{why}");
    deep[0][3] = 10.0 * c;
    assert_eq!(linkdyn_wear::unfit_profile(&joints, &deep), None);
}
