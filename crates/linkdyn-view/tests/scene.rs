//! The data the viewer embeds: joint positions are the run's kinematics, deflections the
//! modal sums, the page is self-contained and carries the scene exactly (as float32).

use base64::Engine;
use linkdyn::model::Model;
use linkdyn::scenario::{JointKind, Scenario};
use linkdyn::simulation::simulate;
use linkdyn_view::scene::{four_bar, frames, NODES};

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

/// The coupler's far end C, placed from the coupler side (B + L3 e(θ3)), is where the
/// rocker puts it (O4 + L4 e(θ4)) at every frame: the loop closes, so the drawn joints
/// are the run's kinematics. The crank pin A is L2 e(θ2); B − A is the joint's ε.
#[test]
fn joints_are_the_runs_kinematics_for_every_joint_model() {
    for model in [
        JointKind::Ideal,
        JointKind::ClearanceLink,
        JointKind::Contact,
    ] {
        let (s, columns) = run(model, 0.5);
        let scene = four_bar(&columns, &s, 20_000).unwrap();
        let names: Vec<&str> = scene.joints.iter().map(|j| j.name.as_str()).collect();
        let expected: &[&str] = if model == JointKind::Ideal {
            &["O2", "O4", "A", "C"]
        } else {
            &["O2", "O4", "A", "B", "C"]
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
            let b = get("B");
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
/// link), the scene has an inset for each, in that order, at the drawn joints B and C:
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
    let scene = four_bar(&columns, &s, 20_000).unwrap();
    let names: Vec<(&str, &str)> = scene
        .clearances
        .iter()
        .map(|c| (c.name.as_str(), c.model.as_str()))
        .collect();
    assert_eq!(names, [("A", "contact"), ("C", "clearance-link")]);
    let drawn = |k: usize| scene.joints[scene.clearances[k].joint].name.as_str();
    assert_eq!((drawn(0), drawn(1)), ("B", "C"));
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
    let scene = four_bar(&columns, &s, 20_000).unwrap();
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
    // The default magnification draws the largest deflection at 5 % of the size.
    let largest = scene
        .bodies
        .iter()
        .flat_map(|b| (0..scene.t.len()).flat_map(move |f| b.deflection(f)))
        .fold(0.0_f64, |m, w| m.max(w.abs()));
    let size = 0.295_f64.max(s.mechanism.ground_length);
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
    let scene = four_bar(&columns, &s, 200).unwrap();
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
    let scene = four_bar(&columns, &s, 20_000).unwrap();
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
