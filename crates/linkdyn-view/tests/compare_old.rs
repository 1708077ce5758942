//! TEMPORARY: the generic scene against the old template-specific builders (removed in the
//! next commit). Prints the largest joint-position difference per scenario.

use linkdyn::model::Model;
use linkdyn::scenario::Scenario;
use linkdyn::simulation::simulate;
use linkdyn_view::scene::{of_run, Scene};
use linkdyn_view::scene_old;

fn scenario(text: &str, sets: &[&str]) -> Scenario {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    linkdyn_io::parse_scenario(text, "test", &sets).unwrap()
}

fn columns(s: &Scenario) -> Vec<(String, Vec<f64>)> {
    let run = simulate(&Model::new(s).unwrap(), &mut |_| {}).unwrap();
    run.series
        .columns()
        .iter()
        .map(|c| (c.name.to_string(), c.values.to_vec()))
        .collect()
}

/// The old scene's joint that stands for the new scene's joint `name`.
fn old_name(kind: &str, name: &str, old: &Scene) -> Option<String> {
    let has = |n: &str| old.joints.iter().any(|j| j.name == n);
    let mapped = match (kind, name) {
        ("four-bar", "A'") => "B",
        ("slider-crank", "B'") => "S",
        ("slider-crank", "guide") => {
            if has("S") {
                "S"
            } else {
                "B"
            }
        }
        ("slider-crank", "guide-" | "guide+") => return None,
        (_, n) => n,
    };
    Some(mapped.to_string())
}

fn compare(label: &str, kind: &str, s: &Scenario, old: Scene) {
    let c = columns(s);
    let new = of_run(&c, s, 20_000).unwrap();
    let size = s
        .links
        .crank
        .length
        .max(s.links.coupler.length)
        .max(s.links.rocker.length)
        .max(s.links.rod.as_ref().map_or(0.0, |r| r.length));
    let mut worst: f64 = 0.0;
    let mut matched = Vec::new();
    let mut unmatched_new = Vec::new();
    for j in &new.joints {
        let Some(o) = old_name(kind, &j.name, &old) else {
            unmatched_new.push(j.name.clone());
            continue;
        };
        let oj = old
            .joints
            .iter()
            .find(|q| q.name == o)
            .unwrap_or_else(|| panic!("{label}: no old joint {o} for {}", j.name));
        assert_eq!(j.ground, oj.ground, "{label}: {}", j.name);
        let d = (0..j.x.len())
            .map(|f| (j.x[f] - oj.x[f]).hypot(j.y[f] - oj.y[f]))
            .fold(0.0, f64::max);
        worst = worst.max(d);
        matched.push(format!("{}←{}: {d:.2e}", j.name, o));
    }
    let unmatched_old: Vec<&str> = old
        .joints
        .iter()
        .filter(|o| {
            !new.joints
                .iter()
                .any(|j| old_name(kind, &j.name, &old).as_deref() == Some(&o.name))
        })
        .map(|o| o.name.as_str())
        .collect();
    println!(
        "{label}: largest joint difference {worst:.3e} m ({:.3e} of the size {size} m); {}; new only {:?}; old only {:?}",
        worst / size,
        matched.join(", "),
        unmatched_new,
        unmatched_old
    );
    if worst > 1e-12 * size {
        println!("  DIFFERS: {label}: {worst:e}");
    }
    assert_eq!(new.title, old.title, "{label}");
    assert_eq!((&new.t, &new.samples), (&old.t, &old.samples), "{label}");
    assert_eq!(new.plots, old.plots, "{label}");
    for b in &new.bodies {
        if let Some(ob) = old.bodies.iter().find(|o| o.name == b.name) {
            assert_eq!(
                (&b.shapes, &b.modal),
                (&ob.shapes, &ob.modal),
                "{label}: {}",
                b.name
            );
        }
    }
    let old_bodies: Vec<&str> = old.bodies.iter().map(|b| b.name.as_str()).collect();
    let new_bodies: Vec<&str> = new.bodies.iter().map(|b| b.name.as_str()).collect();
    println!(
        "  bodies old {old_bodies:?} new {new_bodies:?}; magnification old {} new {}",
        old.magnification, new.magnification
    );
    assert_eq!(new.clearances.len(), old.clearances.len(), "{label}");
    for (n, o) in new.clearances.iter().zip(&old.clearances) {
        assert_eq!(
            (&n.name, &n.model, n.clearance),
            (&o.name, &o.model, o.clearance)
        );
        assert_eq!(
            (&n.x, &n.y, &n.force),
            (&o.x, &o.y, &o.force),
            "{label}: inset {}",
            n.name
        );
        let drawn = &new.joints[n.joint].name;
        assert_eq!(
            old_name(kind, drawn, &old).as_deref(),
            Some(old.joints[o.joint].name.as_str()),
            "{label}: inset {} drawn at",
            n.name
        );
    }
}

#[test]
fn four_bar_scenes_match_the_old_builder() {
    let cases: &[(&str, &[&str])] = &[
        ("ideal", &["joint.model=\"ideal\""]),
        (
            "contact at A, flexible coupler",
            &[
                "joint.model=\"contact\"",
                "links.coupler.flexural_rigidity=2.37e3",
            ],
        ),
        ("clearance link at A", &["joint.model=\"clearance-link\""]),
        (
            "flexible links, contact",
            &[
                "joint.model=\"contact\"",
                "links.crank.modes=2",
                "links.coupler.modes=3",
                "links.coupler.flexural_rigidity=2.37e3",
                "links.rocker.modes=2",
            ],
        ),
        (
            "contact at A + clearance link at C",
            &[
                "joint.model=\"contact\"",
                "clearances.C.model=\"clearance-link\"",
                "clearances.C.clearance=1e-4",
            ],
        ),
        (
            "contact at A + contact at C",
            &[
                "joint.model=\"contact\"",
                "clearances.C.model=\"contact\"",
                "clearances.C.clearance=1e-4",
            ],
        ),
    ];
    for (label, sets) in cases {
        let mut sets = sets.to_vec();
        sets.push("simulation.cycles=0.3");
        let s = scenario("", &sets);
        let old = scene_old::four_bar(&columns(&s), &s, 20_000).unwrap();
        compare(&format!("four-bar, {label}"), "four-bar", &s, old);
    }
}

#[test]
fn slider_crank_scenes_match_the_old_builder() {
    let text = "[mechanism]\ntype = \"slider-crank\"\n";
    let cases: &[(&str, &[&str])] = &[
        ("ideal", &["joint.model=\"ideal\""]),
        (
            "contact at B",
            &["joint.model=\"contact\"", "joint.at=\"B\""],
        ),
        (
            "clearance link at B",
            &["joint.model=\"clearance-link\"", "joint.at=\"B\""],
        ),
        (
            "contact at A",
            &["joint.model=\"contact\"", "joint.at=\"A\""],
        ),
        (
            "clearance link at A",
            &["joint.model=\"clearance-link\"", "joint.at=\"A\""],
        ),
        (
            "contact at B, guide angle 0.3, offset 0.02",
            &[
                "joint.model=\"contact\"",
                "mechanism.guide_angle=0.3",
                "mechanism.offset=0.02",
            ],
        ),
        (
            "contact at A, guide angle -0.2, offset -0.03",
            &[
                "joint.model=\"contact\"",
                "joint.at=\"A\"",
                "mechanism.guide_angle=-0.2",
                "mechanism.offset=-0.03",
            ],
        ),
        (
            "crossed, contact at B, guide 0.3, offset 0.02",
            &[
                "joint.model=\"contact\"",
                "mechanism.assembly=\"crossed\"",
                "mechanism.guide_angle=0.3",
                "mechanism.offset=0.02",
            ],
        ),
        (
            "crossed, clearance link at A",
            &[
                "joint.model=\"clearance-link\"",
                "joint.at=\"A\"",
                "mechanism.assembly=\"crossed\"",
            ],
        ),
        (
            "contact at B + clearance link at A, flexible rod",
            &[
                "joint.model=\"contact\"",
                "clearances.A.model=\"clearance-link\"",
                "clearances.A.clearance=1e-4",
                "links.rod.modes=2",
            ],
        ),
    ];
    for (label, sets) in cases {
        let mut sets = sets.to_vec();
        sets.push("simulation.cycles=0.3");
        let s = scenario(text, &sets);
        let old = scene_old::slider_crank(&columns(&s), &s, 20_000).unwrap();
        compare(&format!("slider-crank, {label}"), "slider-crank", &s, old);
    }
}

#[test]
fn custom_scenes_are_identical() {
    let six_bar = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/six-bar.toml"
    ))
    .unwrap();
    let cases: &[(&str, &[&str])] = &[
        ("six-bar example", &[]),
        (
            "six-bar, clearance link at C too",
            &[
                "clearances.C.model=\"clearance-link\"",
                "clearances.C.clearance=1e-4",
            ],
        ),
        ("six-bar, ideal", &["joint.model=\"ideal\""]),
    ];
    for (label, sets) in cases {
        let mut sets = sets.to_vec();
        sets.push("simulation.cycles=0.3");
        let s = scenario(&six_bar, &sets);
        let c = columns(&s);
        let old = scene_old::of_run(&c, &s, 20_000).unwrap();
        let new = of_run(&c, &s, 20_000).unwrap();
        assert!(old == new, "{label}: the scenes differ");
        println!(
            "custom {label}: identical ({} joints, {} bodies, {} frames)",
            new.joints.len(),
            new.bodies.len(),
            new.t.len()
        );
    }
    // A custom slider-crank: the slider-crank's own description as [[bodies]], [[joints]].
    for at in ["A", "B"] {
        let mut s = scenario(
            "[mechanism]\ntype = \"slider-crank\"\n",
            &[
                "joint.model=\"contact\"",
                &format!("joint.at=\"{at}\""),
                "mechanism.guide_angle=0.3",
                "mechanism.offset=0.02",
                "simulation.cycles=0.3",
            ],
        );
        let d = linkdyn::model::description::of(&s).unwrap();
        let (bodies, joints) = (d.bodies.to_vec(), d.joints.to_vec());
        s.mechanism.kind = linkdyn::scenario::MechanismType::Custom;
        (s.bodies, s.joints) = (bodies, joints);
        (
            s.links.rod,
            s.links.slider,
            s.mechanism.offset,
            s.mechanism.guide_angle,
        ) = (None, None, None, None);
        let c = columns(&s);
        let old = scene_old::of_run(&c, &s, 20_000).unwrap();
        let new = of_run(&c, &s, 20_000).unwrap();
        assert!(old == new, "custom slider-crank at {at}: the scenes differ");
        println!(
            "custom slider-crank at {at}: identical ({} joints)",
            new.joints.len()
        );
    }
}
