//! The data the viewer embeds: joint positions are the run's kinematics (the loops close
//! in every frame, the bars keep their lengths, a slider stays on its guide, a template
//! draws as its own description run as a custom mechanism), deflections the modal sums,
//! the page is self-contained and carries the scene exactly (as float32).

use base64::Engine;
use linkdyn::model::Model;
use linkdyn::scenario::{JointKind, JointSpec, Scenario};
use linkdyn::simulation::simulate;
use linkdyn_view::scene::{frames, of_run, Scene, NODES};

fn run(model: JointKind, cycles: f64) -> (Scenario, Vec<(String, Vec<f64>)>) {
    let mut s = Scenario::default();
    s.joint.model = model;
    s.links.coupler.flexural_rigidity = 2.37e3;
    s.simulation.cycles = cycles;
    run_scenario(s)
}

fn run_scenario(s: Scenario) -> (Scenario, Vec<(String, Vec<f64>)>) {
    let run = simulate(&Model::new(&s).unwrap(), &mut |_| {}).unwrap();
    let columns = run
        .series
        .columns()
        .iter()
        .map(|c| (c.name.to_string(), c.values.to_vec()))
        .collect();
    (s, columns)
}

fn column<'a>(columns: &'a [(String, Vec<f64>)], name: &str) -> &'a [f64] {
    &columns.iter().find(|(n, _)| n == name).unwrap().1
}

/// The coupler's far end C, placed from the coupler side (A' + L3 e(θ3)), is where the
/// rocker puts it (O4 + L4 e(θ4)) at every frame: the loop closes, so the drawn joints
/// are the run's kinematics. The crank pin A is L2 e(θ2); the coupler's bearing A' − A is
/// the joint's ε.
#[test]
fn joints_are_the_runs_kinematics_for_every_joint_model() {
    for model in [
        JointKind::Ideal,
        JointKind::ClearanceLink,
        JointKind::Contact,
    ] {
        let (s, columns) = run(model, 0.5);
        let scene = of_run(&columns, &s, 20_000).unwrap();
        let names: Vec<&str> = scene.joints.iter().map(|j| j.name.as_str()).collect();
        let expected: &[&str] = if model == JointKind::Ideal {
            &["O2", "A", "C", "O4"]
        } else {
            &["O2", "A", "A'", "C", "O4"]
        };
        assert_eq!(names, expected, "{model:?}");
        let get = |n: &str| scene.joints.iter().find(|j| j.name == n).unwrap();
        let (a, c, o4) = (get("A"), get("C"), get("O4"));
        let (theta2, theta4) = (column(&columns, "theta2"), column(&columns, "theta4"));
        let (l2, l4) = (s.links.crank.length, s.links.rocker.length);
        let mut worst: f64 = 0.0;
        for (f, &k) in scene.samples.iter().enumerate() {
            assert!((a.x[f] - l2 * theta2[k].cos()).abs() < 1e-15);
            assert!((a.y[f] - l2 * theta2[k].sin()).abs() < 1e-15);
            let cx = o4.x[f] + l4 * theta4[k].cos();
            let cy = o4.y[f] + l4 * theta4[k].sin();
            worst = worst.max((c.x[f] - cx).hypot(c.y[f] - cy));
        }
        // The loop closes to round-off of the kinematic solve (metres).
        assert!(worst < 1e-12, "{model:?}: loop gap {worst:e} m");
        if model == JointKind::Contact {
            let b = get("A'");
            let (ex, ey) = (column(&columns, "ex"), column(&columns, "ey"));
            let clr = &scene.clearances[0];
            for (f, &k) in scene.samples.iter().enumerate() {
                assert!((b.x[f] - a.x[f] - ex[k]).abs() < 1e-15);
                // The inset's journal is −ε/c.
                assert!((clr.x[f] + ex[k] / s.joint.clearance).abs() < 1e-12);
                assert!((clr.y[f] + ey[k] / s.joint.clearance).abs() < 1e-12);
            }
            assert_eq!(clr.force, column(&columns, "contact_force"));
        }
        if model == JointKind::ClearanceLink {
            // The clearance link keeps |ε| = c.
            let clr = &scene.clearances[0];
            assert!(clr
                .x
                .iter()
                .zip(&clr.y)
                .all(|(x, y)| (x.hypot(*y) - 1.0).abs() < 1e-12));
        }
    }
}

/// With clearance at A (`joint.*`, a contact) and at C (`[clearances.C]`, a clearance
/// link), the scene has an inset for each, in that order, at the drawn joints A' and C:
/// A's journal at −(ex, ey)/c, C's on the unit circle at −e(C_alpha).
#[test]
fn each_clearance_joint_has_its_inset() {
    let mut s = Scenario::default();
    s.joint.model = JointKind::Contact;
    s.simulation.cycles = 0.25;
    let mut c = s.joint.clone();
    c.model = JointKind::ClearanceLink;
    c.clearance = 0.1e-3;
    s.clearances.insert("C".into(), c);
    let (s, columns) = run_scenario(s);
    let scene = of_run(&columns, &s, 20_000).unwrap();
    let names: Vec<(&str, &str)> = scene
        .clearances
        .iter()
        .map(|c| (c.name.as_str(), c.model.as_str()))
        .collect();
    assert_eq!(names, [("A", "contact"), ("C", "clearance-link")]);
    let drawn = |k: usize| scene.joints[scene.clearances[k].joint].name.as_str();
    assert_eq!((drawn(0), drawn(1)), ("A'", "C"));
    let (ex, alpha) = (column(&columns, "ex"), column(&columns, "C_alpha"));
    let (a, c) = (&scene.clearances[0], &scene.clearances[1]);
    for (f, &k) in scene.samples.iter().enumerate() {
        assert!((a.x[f] + ex[k] / s.joint.clearance).abs() < 1e-12);
        assert!((c.x[f] + alpha[k].cos()).abs() < 1e-12);
        assert!((c.y[f] + alpha[k].sin()).abs() < 1e-12);
    }
    assert_eq!(a.force, column(&columns, "contact_force"));
    assert!(c.force.is_empty(), "a clearance link has no contact force");
}

/// The drawn shape is the modal sum: at mid-span it is the run's own `w_<link>_mid`
/// (computed by the equations of motion, not by the viewer).
#[test]
fn deflections_are_the_modal_sums_at_the_nodes() {
    let (s, columns) = run(JointKind::Contact, 0.5);
    let scene = of_run(&columns, &s, 20_000).unwrap();
    assert_eq!(NODES % 2, 1, "a node at mid-span");
    for body in &scene.bodies {
        assert_eq!(body.modal.len(), 3, "{}", body.name);
        let mid = column(&columns, &format!("w_{}_mid", body.name));
        let mut largest: f64 = 0.0;
        for (f, &k) in scene.samples.iter().enumerate() {
            let w = body.deflection(f);
            assert!(
                w[0].abs() < 1e-15 && w[NODES - 1].abs() < 1e-15,
                "pinned ends"
            );
            assert!(
                (w[NODES / 2] - mid[k]).abs() <= 1e-12 * mid[k].abs().max(1e-9),
                "{}",
                body.name
            );
            largest = largest.max(w.iter().fold(0.0, |m, v| m.max(v.abs())));
        }
        assert!(largest > 0.0, "{} does not bend", body.name);
    }
    // The default magnification draws the largest deflection at 5 % of the size, the
    // longest bar.
    let largest = scene
        .bodies
        .iter()
        .flat_map(|b| (0..scene.t.len()).flat_map(move |f| b.deflection(f)))
        .fold(0.0_f64, |m, w| m.max(w.abs()));
    let l = &s.links;
    let size = l.crank.length.max(l.coupler.length).max(l.rocker.length);
    assert!((scene.magnification * largest / size - 0.05).abs() < 1e-9);
}

/// A long run keeps at most the frame budget, its last sample, and every spike of the
/// plots (each frame's bucket holds the extremes of the samples it stands for).
#[test]
fn decimation_keeps_the_end_and_the_extremes() {
    assert_eq!(frames(5, 10), [0, 1, 2, 3, 4]);
    let f = frames(1001, 100);
    assert!(f.len() <= 100 && f[0] == 0 && *f.last().unwrap() == 1000);
    let (s, columns) = run(JointKind::Contact, 1.0);
    let scene = of_run(&columns, &s, 200).unwrap();
    assert!(scene.t.len() <= 200);
    for plot in &scene.plots {
        let full = column(&columns, &plot.name);
        let max = full.iter().fold(f64::MIN, |m, v| m.max(*v));
        let min = full.iter().fold(f64::MAX, |m, v| m.min(*v));
        assert_eq!(
            plot.high.iter().fold(f64::MIN, |m, v| m.max(*v)),
            max,
            "{}",
            plot.name
        );
        assert_eq!(
            plot.low.iter().fold(f64::MAX, |m, v| m.min(*v)),
            min,
            "{}",
            plot.name
        );
    }
}

/// The page asks for nothing outside itself, and carries the scene: its joints decode to
/// the scene's positions as float32.
#[test]
fn the_page_is_self_contained_and_carries_the_scene() {
    let (s, columns) = run(JointKind::ClearanceLink, 0.25);
    let scene = of_run(&columns, &s, 20_000).unwrap();
    let page = linkdyn_view::html::page(&scene);
    for banned in ["http:", "https:", "src=", "href=", "@import", "url("] {
        assert!(!page.contains(banned), "the page refers to `{banned}`");
    }
    let start = page.find("id=\"linkdyn-data\">").unwrap() + "id=\"linkdyn-data\">".len();
    let end = start + page[start..].find("</script>").unwrap();
    let data: serde_json::Value = serde_json::from_str(&page[start..end]).unwrap();
    assert_eq!(data["frames"], scene.t.len());
    let decode = |v: &serde_json::Value| -> Vec<f32> {
        base64::engine::general_purpose::STANDARD
            .decode(v.as_str().unwrap())
            .unwrap()
            .chunks(4)
            .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
            .collect()
    };
    for (j, joint) in scene.joints.iter().enumerate() {
        let x = decode(&data["joints"][j]["x"]);
        assert_eq!(
            x,
            joint.x.iter().map(|v| *v as f32).collect::<Vec<_>>(),
            "{}",
            joint.name
        );
    }
}

fn scenario(text: &str, sets: &[&str]) -> Scenario {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    linkdyn_io::parse_scenario(text, "test", &sets).unwrap()
}

fn joint<'a>(scene: &'a Scene, name: &str) -> &'a linkdyn_view::scene::Joint {
    let names: Vec<&str> = scene.joints.iter().map(|j| j.name.as_str()).collect();
    let found = scene.joints.iter().find(|j| j.name == name);
    found.unwrap_or_else(|| panic!("no joint {name} among {names:?}"))
}

/// The joint `name`'s ε at every sample from the run's columns (`prefix`: `""` for
/// `joint.*`'s, `"C_"` for `[clearances.C]`'s), 0 for an ideal joint.
fn epsilon(columns: &[(String, Vec<f64>)], prefix: &str, spec: &JointSpec) -> Vec<[f64; 2]> {
    let n = column(columns, "t").len();
    match spec.model {
        JointKind::Ideal => vec![[0.0; 2]; n],
        JointKind::Contact => {
            let (ex, ey) = (format!("{prefix}ex"), format!("{prefix}ey"));
            let (ex, ey) = (column(columns, &ex), column(columns, &ey));
            ex.iter().zip(ey).map(|(x, y)| [*x, *y]).collect()
        }
        JointKind::ClearanceLink => {
            let alpha = if prefix.is_empty() {
                "alpha2".to_string()
            } else {
                format!("{prefix}alpha")
            };
            let c = spec.clearance;
            (column(columns, &alpha).iter())
                .map(|a| [c * a.cos(), c * a.sin()])
                .collect()
        }
    }
}

/// In every frame the four-bar's loop closes at C: the coupler's end (the drawn C, its
/// journal) plus C's ε is the rocker's end O4 + L4 e(θ4), for the clearance of `joint.*`
/// at A or at C and a second one in `[clearances.C]`; and every bar's drawn chord is its
/// length (the rocker's within C's |ε| when only its inset shows it).
#[test]
fn every_four_bar_frame_closes_the_loop_and_keeps_the_bars_lengths() {
    let cases: &[&[&str]] = &[
        &["joint.model=\"ideal\""],
        &[
            "joint.model=\"contact\"",
            "links.crank.modes=2",
            "links.coupler.modes=3",
            "links.coupler.flexural_rigidity=2.37e3",
            "links.rocker.modes=2",
        ],
        &[
            "joint.model=\"contact\"",
            "clearances.C.model=\"clearance-link\"",
            "clearances.C.clearance=1e-4",
        ],
        &[
            "joint.model=\"clearance-link\"",
            "clearances.C.model=\"contact\"",
            "clearances.C.clearance=1e-4",
        ],
        &["joint.model=\"contact\"", "joint.at=\"C\""],
    ];
    for sets in cases {
        let mut s = scenario("", sets);
        s.simulation.cycles = 0.3;
        let (s, columns) = run_scenario(s);
        let scene = of_run(&columns, &s, 20_000).unwrap();
        let at_c = s.joint.at.as_deref() == Some("C");
        let table = s.clearances.get("C");
        let eps_c = match (at_c, table) {
            (true, _) => epsilon(&columns, "", &s.joint),
            (false, Some(spec)) => epsilon(&columns, "C_", spec),
            (false, None) => vec![[0.0; 2]; column(&columns, "t").len()],
        };
        let (c, o4) = (joint(&scene, "C"), joint(&scene, "O4"));
        let (theta4, l) = (column(&columns, "theta4"), &s.links);
        let size = l.crank.length.max(l.coupler.length).max(l.rocker.length);
        let mut gap: f64 = 0.0;
        for (f, &k) in scene.samples.iter().enumerate() {
            let rx = o4.x[f] + l.rocker.length * theta4[k].cos();
            let ry = o4.y[f] + l.rocker.length * theta4[k].sin();
            gap = gap.max((c.x[f] + eps_c[k][0] - rx).hypot(c.y[f] + eps_c[k][1] - ry));
        }
        assert!(
            gap < 1e-12 * size,
            "{sets:?}: the loop is open by {gap:e} m at C"
        );
        for (b, length) in [
            ("crank", l.crank.length),
            ("coupler", l.coupler.length),
            ("rocker", l.rocker.length),
        ] {
            let body = scene.bodies.iter().find(|x| x.name == b).unwrap();
            let (p, q) = (&scene.joints[body.from], &scene.joints[body.to]);
            for (f, &k) in scene.samples.iter().enumerate() {
                let chord = (q.x[f] - p.x[f]).hypot(q.y[f] - p.y[f]);
                // C's pin ends the rocker; its bearing is |ε| away.
                let undrawn = if b == "rocker" && table.is_some() {
                    eps_c[k][0].hypot(eps_c[k][1])
                } else {
                    0.0
                };
                let slack = undrawn + 1e-12 * size;
                assert!(
                    (chord - length).abs() <= slack,
                    "{sets:?}: {b} chord {chord} m, length {length} m"
                );
            }
        }
    }
}

/// In every frame the slider-crank's block (the drawn `guide`, its pin) lies on its guide
/// line at its run's position, the rod's bearing side B' (with the clearance at B) is the
/// block's pin, crank and rod keep their lengths, and the rod points along the guide on
/// its assembly's side (ahead of the crank pin when open, behind it when crossed).
#[test]
fn the_slider_crank_block_stays_on_its_guide_and_the_bars_keep_their_lengths() {
    let text = "[mechanism]\ntype = \"slider-crank\"\n";
    let cases: &[&[&str]] = &[
        &["joint.model=\"contact\"", "joint.at=\"A\""],
        &[
            "joint.model=\"contact\"",
            "joint.at=\"B\"",
            "mechanism.guide_angle=0.3",
            "mechanism.offset=0.02",
        ],
        &[
            "joint.model=\"clearance-link\"",
            "joint.at=\"A\"",
            "mechanism.assembly=\"crossed\"",
            "mechanism.guide_angle=-0.2",
            "mechanism.offset=-0.03",
        ],
    ];
    for sets in cases {
        let mut s = scenario(text, sets);
        s.simulation.cycles = 0.3;
        let (s, columns) = run_scenario(s);
        let scene = of_run(&columns, &s, 20_000).unwrap();
        let at_a = s.joint.at.as_deref() == Some("A");
        let (phi, offset) = (
            s.mechanism.guide_angle.unwrap(),
            s.mechanism.offset.unwrap(),
        );
        let (e, n) = ([phi.cos(), phi.sin()], [-phi.sin(), phi.cos()]);
        let dot = |u: [f64; 2], x: f64, y: f64| u[0] * x + u[1] * y;
        let (l2, l3) = (s.links.crank.length, s.links.rod.as_ref().unwrap().length);
        let tol = 1e-12 * l2.max(l3);
        let (o, a, b, p) = (
            joint(&scene, "O"),
            joint(&scene, "A"),
            joint(&scene, "B"),
            joint(&scene, "guide"),
        );
        let start = joint(&scene, if at_a { "A'" } else { "A" });
        let bearing = joint(&scene, if at_a { "B" } else { "B'" });
        let position = column(&columns, "slider_position");
        let side = if s.mechanism.assembly == linkdyn::scenario::Assembly::Open {
            1.0
        } else {
            -1.0
        };
        for (f, &k) in scene.samples.iter().enumerate() {
            assert!(
                (dot(e, p.x[f], p.y[f]) - position[k]).abs() < tol,
                "{sets:?}: along the guide"
            );
            assert!(
                (dot(n, p.x[f], p.y[f]) - offset).abs() < tol,
                "{sets:?}: off the guide line"
            );
            assert!(
                (bearing.x[f] - p.x[f]).hypot(bearing.y[f] - p.y[f]) < tol,
                "{sets:?}: B's bearing is not the block's pin"
            );
            assert!(
                ((a.x[f] - o.x[f]).hypot(a.y[f] - o.y[f]) - l2).abs() < tol,
                "{sets:?}: crank"
            );
            assert!(
                ((b.x[f] - start.x[f]).hypot(b.y[f] - start.y[f]) - l3).abs() < tol,
                "{sets:?}: rod"
            );
            assert!(
                side * dot(e, b.x[f] - start.x[f], b.y[f] - start.y[f]) > 0.0,
                "{sets:?}: branch"
            );
        }
        for end in ["guide-", "guide+"] {
            let g = joint(&scene, end);
            assert!(
                g.ground && (dot(n, g.x[0], g.y[0]) - offset).abs() < tol,
                "{sets:?}: {end}"
            );
        }
        // The block: a bar along the guide, ahead of its pin, inside the guide's ends.
        let front = joint(&scene, "slider+");
        let block = scene.bodies.iter().find(|b| b.name == "slider").unwrap();
        let index = |name: &str| scene.joints.iter().position(|j| j.name == name);
        assert_eq!(
            (Some(block.from), Some(block.to)),
            (index("guide"), index("slider+"))
        );
        let (low, high) = (joint(&scene, "guide-"), joint(&scene, "guide+"));
        let (low, high) = (dot(e, low.x[0], low.y[0]), dot(e, high.x[0], high.y[0]));
        for f in 0..scene.t.len() {
            let ahead = dot(e, front.x[f] - p.x[f], front.y[f] - p.y[f]);
            let across = dot(n, front.x[f] - p.x[f], front.y[f] - p.y[f]);
            assert!(ahead > 0.05 * l2 && across.abs() < tol, "{sets:?}: block");
            let (back, tip) = (dot(e, p.x[f], p.y[f]), dot(e, front.x[f], front.y[f]));
            assert!(
                low < back && tip < high,
                "{sets:?}: the block leaves its guide"
            );
        }
    }
}

/// The scenario with the template's own description as its `[[bodies]]` and `[[joints]]`.
fn as_custom(template: &Scenario) -> Scenario {
    let d = linkdyn::model::description::of(template).unwrap();
    let mut s = template.clone();
    (s.bodies, s.joints) = (d.bodies.to_vec(), d.joints.to_vec());
    s.mechanism.kind = linkdyn::scenario::MechanismType::Custom;
    (s.links.rod, s.links.slider) = (None, None);
    (s.mechanism.offset, s.mechanism.guide_angle) = (None, None);
    s
}

/// A template's scene, drawn from its bodies' poses, is the scene of its own description
/// run as a custom mechanism, drawn from the joints' `<joint>_x`, `<joint>_y`, on the same
/// samples (the custom run's, its body columns also under the template's names): the same
/// joints, bodies and insets, the positions to round-off. The custom scene's pins are the
/// columns exactly, its bearing at the pin + ε.
#[test]
fn a_template_draws_as_its_description_run_as_a_custom_mechanism() {
    let four_bar = (
        "",
        &[
            "joint.model=\"contact\"",
            "joint.at=\"A\"",
            "clearances.C.model=\"clearance-link\"",
            "clearances.C.clearance=1e-4",
            "links.coupler.modes=2",
            "links.coupler.flexural_rigidity=2.37e3",
        ][..],
        &[("theta3", "theta_coupler"), ("theta4", "theta_rocker")][..],
    );
    let slider_crank = (
        "[mechanism]\ntype = \"slider-crank\"\n",
        &[
            "joint.model=\"contact\"",
            "joint.at=\"A\"",
            "mechanism.guide_angle=0.3",
            "mechanism.offset=0.02",
        ][..],
        &[("theta3", "theta_rod")][..],
    );
    for (text, sets, names) in [four_bar, slider_crank] {
        let mut template = scenario(text, sets);
        template.simulation.cycles = 0.3;
        let (custom, mut columns) = run_scenario(as_custom(&template));
        let drawn = of_run(&columns, &custom, 20_000).unwrap();
        let at = custom.joint.at.clone().unwrap();
        let eps = epsilon(&columns, "", &custom.joint);
        for j in drawn
            .joints
            .iter()
            .filter(|j| !j.ground && !j.name.ends_with('+') && !j.name.ends_with('-'))
        {
            let pin = j.name.strip_suffix('\'').unwrap_or(&j.name);
            let (x, y) = (
                column(&columns, &format!("{pin}_x")),
                column(&columns, &format!("{pin}_y")),
            );
            for (f, &k) in drawn.samples.iter().enumerate() {
                let e = if pin == j.name {
                    [0.0; 2]
                } else {
                    assert_eq!(pin, at);
                    eps[k]
                };
                assert_eq!((j.x[f], j.y[f]), (x[k] + e[0], y[k] + e[1]), "{}", j.name);
            }
        }
        for (template_name, custom_name) in names {
            let values = column(&columns, custom_name).to_vec();
            columns.push((template_name.to_string(), values));
        }
        let posed = of_run(&columns, &template, 20_000).unwrap();
        let summary = |s: &Scene| -> Vec<(String, bool)> {
            s.joints
                .iter()
                .map(|j| (j.name.clone(), j.ground))
                .collect()
        };
        assert_eq!(summary(&posed), summary(&drawn), "{text}");
        let ends = |s: &Scene| -> Vec<(String, usize, usize)> {
            s.bodies
                .iter()
                .map(|b| (b.name.clone(), b.from, b.to))
                .collect()
        };
        assert_eq!(ends(&posed), ends(&drawn));
        let insets = |s: &Scene| -> Vec<(String, usize)> {
            s.clearances
                .iter()
                .map(|c| (c.name.clone(), c.joint))
                .collect()
        };
        assert_eq!(insets(&posed), insets(&drawn));
        let mut worst: f64 = 0.0;
        for (p, d) in posed.joints.iter().zip(&drawn.joints) {
            for f in 0..p.x.len() {
                worst = worst.max((p.x[f] - d.x[f]).hypot(p.y[f] - d.y[f]));
            }
        }
        assert!(
            worst < 1e-13,
            "{text}: the posed joints are {worst:e} m from the run's"
        );
    }
}

/// A column the scene needs and the run lacks is an error naming it: a template's body
/// angle, a clearance's eccentricity, a custom joint's point.
#[test]
fn a_missing_column_is_an_error_naming_it() {
    let mut s = Scenario::default();
    s.joint.model = JointKind::Contact;
    s.simulation.cycles = 0.1;
    let (s, columns) = run_scenario(s);
    let (custom, custom_columns) = run_scenario(as_custom(&s));
    for (scenario, columns, name) in [
        (&s, &columns, "theta3"),
        (&s, &columns, "ey"),
        (&custom, &custom_columns, "C_x"),
    ] {
        let without: Vec<(String, Vec<f64>)> =
            columns.iter().filter(|(n, _)| n != name).cloned().collect();
        let e = of_run(&without, scenario, 100).unwrap_err().to_string();
        assert!(e.contains(&format!("`{name}`")), "{name}: {e}");
    }
}
