//! Large custom mechanisms: the loop solver's singularity test is scale-free, so a
//! mechanism of many well-conditioned loops runs however many there are (the Hadamard
//! ratio |det g_u| / Π |columns| used to fall geometrically with the number of loops: the
//! six-bar with identical dyads failed from 211 bodies, "singular position at θ2 = 0.268
//! rad", and from 243 at θ2 = 0), while a genuine toggle of one loop is still refused.

use linkdyn::model::Model;
use linkdyn::scenario::{AnchorSpec, BodySpec, BodyType, JointDescription, JointType, Scenario};
use linkdyn::simulation::simulate;

fn at(body: &str, x: f64, y: f64) -> Option<AnchorSpec> {
    Some(AnchorSpec {
        body: body.into(),
        point: [x, y],
    })
}

fn pin(name: String, journal: Option<AnchorSpec>, bearing: Option<AnchorSpec>) -> JointDescription {
    JointDescription {
        name,
        kind: JointType::Revolute,
        journal,
        bearing,
        body: None,
        origin: None,
        angle: None,
        offset: None,
    }
}

fn bar(name: String, length: f64, mass: f64, start: f64) -> BodySpec {
    BodySpec {
        name,
        kind: BodyType::Bar,
        length: Some(length),
        mass,
        inertia: Some(mass * length * length / 12.0),
        flexural_rigidity: None,
        modes: 0,
        modal_damping: None,
        start: Some(start),
    }
}

/// The six-bar template (the four-bar and the dyad D–E–O6 on its rocker) with `extra`
/// more copies of that dyad, each on the rocker's point D and its own ground pivot at O6:
/// `5 + 2 extra` moving bodies, `2 + extra` loops, every one as well conditioned as the
/// template's. `output_length` sets the copies' output rocker (the template's is 0.2 m).
fn six_bar_with_dyads(extra: usize, output_length: f64) -> Scenario {
    let mut s = Scenario::six_bar();
    for i in 0..extra {
        let (link, output) = (format!("link_{i}"), format!("output_{i}"));
        s.bodies.push(bar(link.clone(), 0.25, 2.0, 0.34));
        s.bodies.push(bar(output.clone(), output_length, 1.6, 1.31));
        s.joints.extend([
            pin(
                format!("D_{i}"),
                at("rocker", 0.093, 0.06),
                at(&link, 0.0, 0.0),
            ),
            pin(
                format!("E_{i}"),
                at(&link, 0.25, 0.0),
                at(&output, output_length, 0.0),
            ),
            pin(
                format!("O6_{i}"),
                at(&output, 0.0, 0.0),
                at("ground", 0.45, 0.0),
            ),
        ]);
    }
    s
}

/// 1001 moving bodies (the six-bar and 498 more dyads), rigid and ideal, over 1 ms from
/// θ2 = 0: the run succeeds and every copy moves as the template's dyad.
#[test]
fn a_thousand_body_mechanism_runs() {
    let mut s = six_bar_with_dyads(498, 0.2);
    assert_eq!(s.bodies.len(), 1001);
    s.simulation.duration = Some(1e-3);
    s.simulation.output_step = 1e-3;
    let model = Model::new(&s).unwrap_or_else(|e| panic!("{e}"));
    let run = simulate(&model, &mut |_| {}).unwrap_or_else(|e| panic!("{e}"));
    let template = run.series.column("theta_output").unwrap();
    let copy = run.series.column("theta_output_497").unwrap();
    assert_eq!(template.len(), 2);
    for (a, b) in template.iter().zip(copy) {
        assert!((a - b).abs() <= 1e-12, "{a} vs {b}");
    }
}

/// A genuine toggle is still refused in a large mechanism: the six-bar with 100 more
/// dyads and one whose link is as long as to align it with its 0.1 m output rocker at
/// θ2 = 0 (`|O6 − D| = L + 0.1 m`, D–E–O6 straight, the start given on that line):
/// "singular position at θ2 = 0". With the link 1 mm longer (and the start bent at E)
/// the same mechanism runs.
#[test]
fn a_toggle_of_one_dyad_among_many_is_refused() {
    let mut template = Scenario::six_bar();
    template.simulation.duration = Some(1e-3);
    let run = simulate(&Model::new(&template).unwrap(), &mut |_| {}).unwrap();
    assert_eq!(template.drive.initial_angle, 0.0);
    let theta4 = run.series.column("theta_rocker").unwrap()[0];
    // D = O4 + R(θ4) (0.093, 0.06); O6 = (0.45, 0).
    let (c, s4) = (theta4.cos(), theta4.sin());
    let d = [0.246 + 0.093 * c - 0.06 * s4, 0.093 * s4 + 0.06 * c];
    let to_o6 = [0.45 - d[0], -d[1]];
    let distance = to_o6[0].hypot(to_o6[1]);
    let link_angle = to_o6[1].atan2(to_o6[0]);
    let toggling = |longer: f64| {
        let mut s = six_bar_with_dyads(100, 0.2);
        // A 0.1 m output rocker and a link that reaches it straight.
        let length = distance - 0.1 + longer;
        // The start on the line, or for the longer link bent at E (a line is singular).
        let bend = if longer > 0.0 { 0.1 } else { 0.0 };
        s.bodies
            .push(bar("link_t".into(), length, 2.0, link_angle + bend));
        // The output's frame at O6, E at its far end: pointing back along the line.
        s.bodies.push(bar(
            "output_t".into(),
            0.1,
            1.6,
            link_angle + std::f64::consts::PI - bend,
        ));
        s.joints.extend([
            pin(
                "D_t".into(),
                at("rocker", 0.093, 0.06),
                at("link_t", 0.0, 0.0),
            ),
            pin(
                "E_t".into(),
                at("link_t", length, 0.0),
                at("output_t", 0.1, 0.0),
            ),
            pin(
                "O6_t".into(),
                at("output_t", 0.0, 0.0),
                at("ground", 0.45, 0.0),
            ),
        ]);
        s.simulation.duration = Some(1e-3);
        match Model::new(&s) {
            Ok(m) => simulate(&m, &mut |_| {})
                .map(|_| ())
                .map_err(|e| e.to_string()),
            Err(e) => Err(e.to_string()),
        }
    };
    let message = toggling(0.0).expect_err("the toggle ran");
    assert!(
        message.contains("singular position at crank angle θ2 = 0.000000 rad"),
        "{message}"
    );
    if let Err(e) = toggling(1e-3) {
        panic!("1 mm from the toggle: {e}");
    }
}
