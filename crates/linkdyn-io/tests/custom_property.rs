//! Property test over custom mechanisms: random bodies (bars and blocks, names that break
//! the name rule or collide now and then, lengths, masses and start angles drawn with
//! valid and invalid values) joined by random revolute and prismatic joints (to the
//! ground or to other bodies, at points on or off the bodies, clearances at random
//! joints) never panic, and either fail with a message that names a scenario key or a
//! physical cause, or run to the end with finite outputs.
//!
//! CI runs `PROPTEST_CASES` cases (default 96). A longer run:
//! `PROPTEST_CASES=100000 cargo test --release -p linkdyn-io --test custom_property`.
#[path = "common/overrides.rs"]
mod overrides;

use overrides::*;
use proptest::prelude::*;

/// A name: mostly valid, sometimes empty, colliding with a column, or holding a
/// character the rule refuses.
fn name(k: usize) -> impl Strategy<Value = String> {
    prop_oneof![
        8 => Just(format!("b{k}")),
        1 => prop::sample::select(vec![
            "", "joint", "ground", "A_force", "a,b", "x\\ny", "\\u001b[31m", "\\u202e", "<b>", "a/b", "b0",
        ])
        .prop_map(String::from),
    ]
}

/// A length or a mass: ordinary, or an edge (0, negative, huge, tiny, NaN as a string).
fn positive() -> impl Strategy<Value = String> {
    prop_oneof![
        8 => (1u32..40).prop_map(|m| format!("{}", m as f64 * 0.01)),
        1 => prop::sample::select(vec!["0.0", "-0.1", "1e300", "1e-300", "\"long\"", "nan", "inf"])
            .prop_map(String::from),
    ]
}

fn body(k: usize) -> impl Strategy<Value = String> {
    (name(k), prop::bool::weighted(0.85), positive(), positive(), positive(), -7.0f64..7.0).prop_map(
        |(name, bar, length, mass, inertia, start)| {
            if bar {
                format!(
                    "{{name = \"{name}\", type = \"bar\", length = {length}, mass = {mass}, inertia = {inertia}, start = {start}}}"
                )
            } else {
                format!("{{name = \"{name}\", type = \"block\", mass = {mass}}}")
            }
        },
    )
}

/// A joint between two of `bodies` (index `bodies` is the ground) at points along them.
fn joint(k: usize, bodies: usize) -> impl Strategy<Value = String> {
    (
        name(100 + k),
        prop::bool::weighted(0.9),
        0..=bodies,
        0..=bodies,
        (-0.3f64..0.4, -0.05f64..0.05),
        (-0.3f64..0.4, -0.05f64..0.05),
        -3.2f64..3.2,
    )
        .prop_map(move |(name, revolute, a, b, pa, pb, angle)| {
            let body = |i: usize| if i == bodies { "ground".to_string() } else { format!("b{i}") };
            if revolute {
                format!(
                    "{{name = \"{name}\", type = \"revolute\", journal = {{body = \"{}\", point = [{}, {}]}}, bearing = {{body = \"{}\", point = [{}, {}]}}}}",
                    body(a), pa.0, pa.1, body(b), pb.0, pb.1
                )
            } else {
                format!(
                    "{{name = \"{name}\", type = \"prismatic\", body = \"{}\", origin = [{}, {}], angle = {angle}, offset = 0.0}}",
                    body(a), pb.0, pb.1
                )
            }
        })
}

/// A random topology: mostly refused (unconnected bodies, joints of a body to itself),
/// which tests the topology's messages.
fn random_mechanism() -> impl Strategy<Value = Vec<String>> {
    (2usize..7).prop_flat_map(|n| {
        let bodies: Vec<_> = (0..n).map(body).collect();
        let joints: Vec<_> = (0..n + 2).map(|k| joint(k, n)).collect();
        (bodies, joints).prop_map(|(bodies, joints)| {
            vec![
                format!("bodies=[{}]", bodies.join(", ")),
                format!("joints=[{}]", joints.join(", ")),
            ]
        })
    })
}

/// The Watt six-bar of the template (crank, coupler, rocker with a second pin D, link,
/// output), its lengths, pin points, masses and start angles drawn around the
/// template's and `extra` more dyads hung from the rocker's pin D to the ground: mostly
/// mechanisms that assemble and run, some that cannot close or toggle.
fn six_bar_family() -> impl Strategy<Value = Vec<String>> {
    let factor = || 0.8f64..1.25;
    (
        prop::collection::vec(factor(), 12),
        prop::collection::vec(0.5f64..2.0, 5),
        0usize..4,
        -0.3f64..0.3,
    )
        .prop_map(|(f, m, extra, angle)| {
            // The crank's angle is the drive's: no start of its own.
            let bar = |name: &str, length: f64, mass: f64, start: f64| {
                let start = if name == "crank" { String::new() } else { format!(", start = {start}") };
                format!(
                    "{{name = \"{name}\", type = \"bar\", length = {length}, mass = {mass}, inertia = {}{start}}}",
                    mass * length * length / 12.0
                )
            };
            let pin = |name: &str, a: &str, pa: [f64; 2], b: &str, pb: [f64; 2]| {
                format!(
                    "{{name = \"{name}\", type = \"revolute\", journal = {{body = \"{a}\", point = [{}, {}]}}, bearing = {{body = \"{b}\", point = [{}, {}]}}}}",
                    pa[0], pa[1], pb[0], pb[1]
                )
            };
            let (l1, l3, l4, l5, l6) = (0.111 * f[0], 0.295 * f[1], 0.186 * f[2], 0.25 * f[3], 0.2 * f[4]);
            let (g4, g6) = (0.246 * f[5], 0.45 * f[6]);
            let d = [0.093 * f[7], 0.06 * f[8]];
            let mut bodies = vec![
                bar("crank", l1, 2.1 * m[0], 0.0),
                bar("coupler", l3, 5.54 * m[1], 0.48 + angle),
                bar("rocker", l4, 3.6 * m[2], 0.82 + angle),
                bar("link", l5, 2.0 * m[3], 0.34 + angle),
                bar("output", l6, 1.6 * m[4], 1.31 + angle),
            ];
            let mut joints = vec![
                pin("O2", "crank", [0.0, 0.0], "ground", [0.0, 0.0]),
                pin("A", "crank", [l1, 0.0], "coupler", [0.0, 0.0]),
                pin("C", "coupler", [l3, 0.0], "rocker", [l4, 0.0]),
                pin("O4", "rocker", [0.0, 0.0], "ground", [g4, 0.0]),
                pin("D", "rocker", d, "link", [0.0, 0.0]),
                pin("E", "link", [l5, 0.0], "output", [l6, 0.0]),
                pin("O6", "output", [0.0, 0.0], "ground", [g6, 0.0]),
            ];
            // Copies of the link–output dyad from D, to grounds spread along x.
            for k in 0..extra {
                let (link, out) = (format!("link{k}"), format!("output{k}"));
                bodies.push(bar(&link, l5 * f[9], 2.0, 0.34 + angle));
                bodies.push(bar(&out, l6 * f[10], 1.6, 1.31 + angle));
                joints.push(pin(&format!("D{k}"), "rocker", d, &link, [0.0, 0.0]));
                joints.push(pin(&format!("E{k}"), &link, [l5 * f[9], 0.0], &out, [l6 * f[10], 0.0]));
                joints.push(pin(&format!("O6_{k}"), &out, [0.0, 0.0], "ground", [g6 * f[11], 0.0]));
            }
            vec![
                format!("bodies=[{}]", bodies.join(", ")),
                format!("joints=[{}]", joints.join(", ")),
            ]
        })
}

fn mechanism() -> impl Strategy<Value = Vec<String>> {
    (
        prop_oneof![1 => random_mechanism(), 3 => six_bar_family()],
        prop::sample::select(JOINTS.to_vec()),
        prop::option::of(prop::sample::select(vec![
            "A", "C", "O4", "D", "E", "O6", "O2", "b101",
        ])),
        prop::option::of(prop::sample::select(vec!["C", "E", "O6"])),
    )
        .prop_map(|(mut sets, model, at, second)| {
            sets.insert(0, "mechanism.type=\"custom\"".to_string());
            sets.push(format!("joint.model=\"{model}\""));
            if let Some(at) = at {
                sets.push(format!("joint.at=\"{at}\""));
            }
            if let Some(joint) = second {
                sets.push(format!("clearances.{joint}={{model = \"clearance-link\"}}"));
            }
            sets
        })
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(96),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn any_custom_mechanism_runs_finite_or_fails_naming_the_cause(sets in mechanism()) {
        let all = case_sets("ideal", "constant-speed", &[]);
        let mut all: Vec<String> = all.into_iter().filter(|s| !s.starts_with("joint.model")).collect();
        all.extend(sets);
        let outcome = check(&all);
        prop_assert!(outcome.is_ok(), "{all:?}: {}", outcome.unwrap_err());
    }
}
