//! Clearance at several joints at once: `joint.*` models one revolute joint, each
//! `[clearances.<joint>]` table another. The four-bar with a contact clearance at both
//! coupler joints (A, crank–coupler, and C, coupler–rocker) closes its energy balance with
//! both joints' contact energy and dissipation counted; which joint `joint.*` names is a
//! label only (the same physics with A and C swapped gives the same current); a clearance
//! at C alone through `[clearances.C]` is the same run as through `joint.at = "C"`; and the
//! tables' errors name the key.
#[path = "common/runs.rs"]
mod runs;
use linkdyn::model::Model;
use linkdyn::scenario::{JointKind, JointSpec, Scenario};
use linkdyn::simulation::Run;
use runs::*;

/// A contact clearance of 0.1 mm with the template's other joint keys.
fn contact_spec() -> JointSpec {
    let mut spec = Scenario::rigid().joint;
    spec.model = JointKind::Contact;
    spec.clearance = 1e-4;
    spec
}

/// The rigid four-bar over `cycles` revolutions at rtol 1e-9.
fn rigid(cycles: f64) -> Scenario {
    let mut s = Scenario::rigid();
    s.simulation.cycles = cycles;
    s.simulation.rtol = 1e-9;
    s
}

/// Contact at A (`joint.*`) and at C (`[clearances.C]`).
fn contact_at_a_and_c(cycles: f64) -> Scenario {
    let mut s = rigid(cycles);
    s.joint = contact_spec();
    let mut c = contact_spec();
    // A different law at C: a softer, more lossy joint, so that the two differ.
    c.restitution = 0.7;
    c.journal_radius = 0.008;
    s.clearances.insert("C".into(), c);
    s
}

fn column<'a>(r: &'a Run, name: &str) -> &'a [f64] {
    r.series
        .column(name)
        .unwrap_or_else(|| panic!("no column {name}"))
}

fn max(v: &[f64]) -> f64 {
    v.iter().copied().fold(f64::NEG_INFINITY, f64::max)
}

/// Each pair of columns (of `a`, of `b`) agrees to `tolerance` times its scale: the given
/// one, or the first column's largest magnitude.
fn assert_agree(a: &Run, b: &Run, pairs: &[(&str, &str)], tolerance: f64, scale: Option<f64>) {
    for (name_a, name_b) in pairs {
        let (x, y) = (column(a, name_a), column(b, name_b));
        assert_eq!(x.len(), y.len());
        let scale = scale.unwrap_or_else(|| x.iter().fold(0.0, |m: f64, v| m.max(v.abs())));
        let worst = x
            .iter()
            .zip(y)
            .map(|(p, q)| (p - q).abs())
            .fold(0.0, f64::max);
        assert!(
            worst <= tolerance * scale,
            "{name_a} vs {name_b}: {worst} of {scale}"
        );
    }
}

/// Both journals fly and hit; the energy balance (motor work = kinetic + gravitational +
/// both contacts' elastic energy + both contacts' dissipation) closes to 1e-6 of the
/// throughput, with the dissipation resolved far above the residual; each joint's
/// penetration stays a small share of its clearance.
#[test]
fn contact_at_both_coupler_joints_closes_the_energy_balance() {
    let r = run(&contact_at_a_and_c(2.0));
    assert_energy_closes(&r);
    assert_dissipation_resolved(&r);
    for prefix in ["", "C_"] {
        let force = max(column(&r, &format!("{prefix}contact_force")));
        let penetration = max(column(&r, &format!("{prefix}penetration")));
        let impacts = *column(&r, &format!("{prefix}impacts")).last().unwrap();
        assert!(force > 10.0, "{prefix}: peak contact force {force} N");
        assert!(impacts >= 1.0, "{prefix}: {impacts} impacts");
        assert!(
            penetration > 0.0 && penetration < 0.1 * 1e-4,
            "{prefix}: penetration {penetration} m"
        );
    }
    // The summary has each joint's: `contact` the one of joint.*, `other_contacts` C's.
    let [c] = &r.summary.other_contacts[..] else {
        panic!("{:?}", r.summary.other_contacts)
    };
    assert_eq!(c.joint, "C");
    assert_eq!(
        c.contact.impacts as f64,
        *column(&r, "C_impacts").last().unwrap()
    );
    assert_eq!(
        c.contact.max_contact_force,
        max(column(&r, "C_contact_force"))
    );
    let a = r.summary.contact.unwrap();
    assert_eq!(a.impacts as f64, *column(&r, "impacts").last().unwrap());
    // Each journal stays within its clearance plus the penetration.
    let (ex, ey) = (column(&r, "C_ex"), column(&r, "C_ey"));
    let radius = ex
        .iter()
        .zip(ey)
        .map(|(x, y)| x.hypot(*y))
        .fold(0.0, f64::max);
    assert!(radius < 1.1e-4, "|ε_C| reaches {radius} m");
}

/// The same two clearances with `joint.*` at C and `[clearances.A]` at A: the joint laws'
/// order in the coordinates changes, the physics does not. The currents agree to 1e-6 of
/// the ripple's range (the integrator's error weights are the same set in another order),
/// and each joint's columns swap names.
#[test]
fn which_joint_joint_names_is_a_label() {
    let a_first = contact_at_a_and_c(1.0);
    let mut c_first = a_first.clone();
    let c = c_first.clearances.remove("C").unwrap();
    c_first.clearances.insert("A".into(), a_first.joint.clone());
    c_first.joint = JointSpec {
        at: Some("C".into()),
        ..c
    };
    let (ra, rc) = (run(&a_first), run(&c_first));
    let ripple: Vec<f64> = ra
        .series
        .current
        .iter()
        .zip(&ra.series.current_rigid)
        .map(|(i, r)| i - r)
        .collect();
    let range = max(&ripple) - ripple.iter().copied().fold(f64::INFINITY, f64::min);
    assert!(range > 1.0, "the clearances make a ripple of {range} A");
    assert_agree(&ra, &rc, &[("current", "current")], 1e-6, Some(range));
    let orbits = [
        ("ex", "A_ex"),
        ("C_ex", "ex"),
        ("contact_force", "A_contact_force"),
    ];
    assert_agree(&ra, &rc, &orbits, 1e-6, None);
}

/// A clearance at C alone, as `[clearances.C]` beside an ideal `joint.*`, is the run of
/// `joint.at = "C"`: the ideal joint adds nothing.
#[test]
fn a_clearance_table_alone_is_the_joint_at_run() {
    let mut table = rigid(1.0);
    table.clearances.insert("C".into(), contact_spec());
    let mut at = rigid(1.0);
    at.joint = JointSpec {
        at: Some("C".into()),
        ..contact_spec()
    };
    let pairs = [("current", "current"), ("C_ex", "ex"), ("C_ey", "ey")];
    assert_agree(&run(&table), &run(&at), &pairs, 1e-12, None);
}

/// Two clearance links (A by `joint.*`, C by `[clearances.C]`, each with its own angle
/// coordinate): the energy balance closes with both links' damping dissipating.
#[test]
fn two_clearance_links_close_the_energy_balance() {
    let mut s = rigid(1.0);
    s.joint.model = JointKind::ClearanceLink;
    let mut c = Scenario::rigid().joint;
    c.model = JointKind::ClearanceLink;
    s.clearances.insert("C".into(), c);
    let r = run(&s);
    assert_energy_closes(&r);
    assert!(column(&r, "alpha2").len() == r.series.t.len());
    assert!(column(&r, "C_alpha").iter().all(|a| a.is_finite()));
}

/// The tables' errors name the key, the value and the rule.
#[test]
fn clearance_tables_are_checked() {
    let message = |s: &Scenario| Model::new(s).unwrap_err().to_string();
    let mut s = rigid(1.0);
    s.clearances.insert("O2".into(), contact_spec());
    let m = message(&s);
    assert!(m.starts_with("clearances.O2 = (a table): must name a revolute joint of the four-bar other than the drive: A, C, O4"), "{m}");

    let mut s = rigid(1.0);
    s.clearances.insert("A".into(), contact_spec());
    let m = message(&s);
    assert!(
        m.contains("clearances.A") && m.contains("joint.at = \"A\""),
        "{m}"
    );

    let mut s = rigid(1.0);
    s.clearances.insert(
        "C".into(),
        JointSpec {
            at: Some("C".into()),
            ..contact_spec()
        },
    );
    let m = message(&s);
    assert!(
        m.starts_with("clearances.C.at = \"C\": is not a key"),
        "{m}"
    );

    let mut s = rigid(1.0);
    s.clearances.insert(
        "C".into(),
        JointSpec {
            clearance: -1.0,
            ..contact_spec()
        },
    );
    assert_eq!(message(&s), "clearances.C.clearance = -1: must be > 0");

    // The six-bar has six revolute joints besides the drive: at most four clearances.
    let mut s = Scenario::six_bar();
    s.joint = contact_spec();
    for name in ["C", "O4", "D", "E"] {
        s.clearances.insert(name.into(), contact_spec());
    }
    let m = message(&s);
    assert!(
        m.starts_with("clearances = 5 joints with clearance: at most 4"),
        "{m}"
    );
}

/// A clearance link at C starts turning with the body that carries its pin (the coupler),
/// as the link at A turns with the crank: its rate at t = 0 (the Poincaré section's first
/// point, at θ2(0)) is the rigid ideal coupler's, where the crank's speed would start it
/// swinging at 11 rad/s against both bodies at C.
#[test]
fn a_clearance_link_at_c_starts_with_the_coupler() {
    let mut s = rigid(0.25);
    s.joint.model = JointKind::ClearanceLink;
    s.joint.at = Some("C".into());
    s.analysis.discard_cycles = Some(0.0);
    let r = run(&s);
    let ideal = run(&rigid(0.25));
    let rates = r
        .poincare
        .column("alpha2_rate")
        .expect("the section's link rate");
    let (start, coupler) = (rates[0], ideal.series.omega3[0]);
    assert!(coupler < -5.0, "the coupler turns back at {coupler} rad/s");
    assert!(
        (start - coupler).abs() < 1e-9 * coupler.abs(),
        "{start} vs {coupler}"
    );
}
