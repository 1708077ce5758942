//! The built-in mechanisms described body by body (`mechanism.type = "custom"`) are the
//! same mechanisms: the same runs as the templates, to round-off, with flexibility and a
//! contact clearance. One design, not a second code path.

use linkdyn::model::Model;
use linkdyn::scenario::{
    AnchorSpec, BodySpec, BodyType, JointDescription, JointKind, JointType, LinkSpec,
    MechanismType, Scenario,
};
use linkdyn::simulation::simulate;

fn bar(name: &str, l: &LinkSpec, start: Option<f64>) -> BodySpec {
    let mut b = BodySpec {
        name: name.into(),
        kind: BodyType::Bar,
        length: None,
        mass: 0.0,
        inertia: None,
        flexural_rigidity: None,
        modes: 0,
        modal_damping: None,
        start,
    };
    b.set_link(l);
    b
}

fn at(body: &str, x: f64, y: f64) -> Option<AnchorSpec> {
    Some(AnchorSpec {
        body: body.into(),
        point: [x, y],
    })
}

fn pin(name: &str, journal: Option<AnchorSpec>, bearing: Option<AnchorSpec>) -> JointDescription {
    JointDescription {
        name: name.into(),
        kind: JointType::Revolute,
        journal,
        bearing,
        body: None,
        origin: None,
        angle: None,
        offset: None,
    }
}

/// The four-bar template as `[[bodies]]` and `[[joints]]`.
fn custom_four_bar(s: &Scenario) -> Scenario {
    let l = &s.links;
    let mut c = s.clone();
    c.mechanism.kind = MechanismType::Custom;
    c.bodies = vec![
        bar("crank", &l.crank, None),
        bar("coupler", &l.coupler, Some(0.5)),
        bar("rocker", &l.rocker, Some(1.0)),
    ];
    let ground = [s.mechanism.ground_length, 0.0];
    c.joints = vec![
        pin("O2", at("crank", 0.0, 0.0), at("ground", 0.0, 0.0)),
        pin(
            "A",
            at("crank", l.crank.length, 0.0),
            at("coupler", 0.0, 0.0),
        ),
        pin(
            "C",
            at("coupler", l.coupler.length, 0.0),
            at("rocker", l.rocker.length, 0.0),
        ),
        pin(
            "O4",
            at("rocker", 0.0, 0.0),
            at("ground", ground[0], ground[1]),
        ),
    ];
    c
}

fn assert_same(a: &Scenario, b: &Scenario, columns: &[(&str, &str)]) {
    let ra = simulate(&Model::new(a).unwrap(), &mut |_| {}).unwrap();
    let rb = simulate(&Model::new(b).unwrap(), &mut |_| {}).unwrap();
    assert_eq!(ra.series.len(), rb.series.len());
    for (ca, cb) in columns {
        let (x, y) = (ra.series.column(ca).unwrap(), rb.series.column(cb).unwrap());
        let scale = x.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-300);
        for (i, (p, q)) in x.iter().zip(y).enumerate() {
            assert!(
                (p - q).abs() <= 1e-12 * scale,
                "{ca} vs {cb} at sample {i}: {p} vs {q}"
            );
        }
    }
    assert_eq!(
        ra.summary.contact.map(|c| c.impacts),
        rb.summary.contact.map(|c| c.impacts)
    );
}

/// A flexible coupler (EI = 2.37e3) with the contact clearance at A over a quarter
/// revolution (its impacts included): the custom four-bar's current, torque, journal
/// orbit, rocker angle and coupler deflection equal the template's.
#[test]
fn the_four_bar_described_as_custom_is_the_four_bar() {
    let mut s = Scenario::default();
    s.links.crank.modes = 0;
    s.links.rocker.modes = 0;
    s.links.coupler.flexural_rigidity = 2.37e3;
    s.joint.model = JointKind::Contact;
    s.simulation.cycles = 0.25;
    let c = custom_four_bar(&s);
    assert_same(
        &s,
        &c,
        &[
            ("current", "current"),
            ("torque", "torque"),
            ("ex", "ex"),
            ("ey", "ey"),
            ("contact_force", "contact_force"),
            ("theta4", "theta_rocker"),
            ("omega3", "omega_coupler"),
            ("w_coupler_mid", "w_coupler_mid"),
            ("energy_residual", "energy_residual"),
        ],
    );
}

/// The slider-crank template (rigid, ideal, at 5000 rpm) as a custom mechanism with a
/// block on a prismatic joint: the same slider motion, guide force and current.
#[test]
fn the_slider_crank_described_as_custom_is_the_slider_crank() {
    let mut s = Scenario::slider_crank();
    s.simulation.cycles = 0.5;
    s.simulation.output_step = 2e-5;
    let (crank, rod) = (&s.links.crank, s.links.rod.as_ref().unwrap());
    let mut c = s.clone();
    c.mechanism.kind = MechanismType::Custom;
    c.mechanism.offset = None;
    c.mechanism.guide_angle = None;
    c.links.rod = None;
    c.links.slider = None;
    let mut slider = bar("slider", rod, Some(crank.length + rod.length));
    slider.kind = BodyType::Block;
    slider.mass = s.links.slider.as_ref().unwrap().mass;
    (slider.length, slider.inertia, slider.modal_damping) = (None, None, None);
    slider.flexural_rigidity = None;
    c.bodies = vec![
        bar("crank", crank, None),
        bar("rod", rod, Some(0.0)),
        slider,
    ];
    c.joints = vec![
        pin("O", at("crank", 0.0, 0.0), at("ground", 0.0, 0.0)),
        pin("A", at("crank", crank.length, 0.0), at("rod", 0.0, 0.0)),
        pin("B", at("rod", rod.length, 0.0), at("slider", 0.0, 0.0)),
        JointDescription {
            name: "guide".into(),
            kind: JointType::Prismatic,
            body: Some("slider".into()),
            origin: Some([0.0, 0.0]),
            angle: Some(0.0),
            offset: Some(0.0),
            ..pin("guide", None, None)
        },
    ];
    assert_same(
        &s,
        &c,
        &[
            ("current", "current"),
            ("theta3", "theta_rod"),
            ("slider_position", "slider_position"),
            ("slider_acceleration", "slider_acceleration"),
            ("guide_force", "guide_force_y"),
        ],
    );
}
