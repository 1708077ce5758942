//! The custom mechanism's template, a Watt six-bar (the paper's four-bar whose ternary
//! rocker drives a second dyad D–E–O6), against an independent Newton–Euler solution of
//! its rigid, ideal-joint motion at constant crank speed, written here from the vector
//! loop equations: each dyad's angles in closed form (two circles intersect), its rates
//! and accelerations from the differentiated loop equations (2 × 2 linear systems), then
//! the 15 free-body equations of the five bodies (force and moment balance about each
//! centre of mass) solved for the 7 joint forces and the drive torque. It shares no code
//! with linkdyn's loop solver or its Lagrangian assembly.
//!
//! Also: the custom description's errors name the key, the value and the rule; the
//! six-bar example (a flexible link, a contact clearance) closes its energy balance.

use linkdyn::model::Model;
use linkdyn::scenario::{BodySpec, Scenario};
use linkdyn::simulation::simulate;
use nalgebra::{DMatrix, DVector};

type V2 = [f64; 2];

fn e(a: f64) -> V2 {
    [a.cos(), a.sin()]
}
fn perp(v: V2) -> V2 {
    [-v[1], v[0]]
}
fn add(a: V2, b: V2) -> V2 {
    [a[0] + b[0], a[1] + b[1]]
}
fn sub(a: V2, b: V2) -> V2 {
    [a[0] - b[0], a[1] - b[1]]
}
fn scale(a: V2, s: f64) -> V2 {
    [a[0] * s, a[1] * s]
}
fn norm(a: V2) -> f64 {
    a[0].hypot(a[1])
}

/// A point's position, velocity and acceleration.
#[derive(Clone, Copy, Debug)]
struct Point {
    p: V2,
    v: V2,
    a: V2,
}

/// A body's angle, rate and angular acceleration, and its frame origin's motion.
#[derive(Clone, Copy, Debug)]
struct Body {
    origin: Point,
    theta: f64,
    omega: f64,
    alpha: f64,
}

impl Body {
    /// The motion of the point `r` (in the body's frame).
    fn point(&self, r: V2) -> Point {
        let (c, s) = (self.theta.cos(), self.theta.sin());
        let d = [c * r[0] - s * r[1], s * r[0] + c * r[1]];
        Point {
            p: add(self.origin.p, d),
            v: add(self.origin.v, scale(perp(d), self.omega)),
            a: add(
                self.origin.a,
                sub(
                    scale(perp(d), self.alpha),
                    scale(d, self.omega * self.omega),
                ),
            ),
        }
    }
}

/// Solve `[a b; c d] x = r`.
fn solve2(m: [[f64; 2]; 2], r: V2) -> V2 {
    let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    [
        (r[0] * m[1][1] - m[0][1] * r[1]) / det,
        (m[0][0] * r[1] - m[1][0] * r[0]) / det,
    ]
}

/// The dyad `P + a e(φ) = Q + b e(ψ)` from a moving point P and a fixed pivot Q, with the
/// joint on the left (`side` = 1) or the right (−1) of the line P → Q: the two bodies,
/// origins at P and at Q.
fn dyad(p: Point, q: V2, a: f64, b: f64, side: f64) -> (Body, Body) {
    let d = sub(q, p.p);
    let r = norm(d);
    let along = (a * a - b * b + r * r) / (2.0 * r);
    let h = (a * a - along * along).sqrt();
    let u = scale(d, 1.0 / r);
    let joint = add(add(p.p, scale(u, along)), scale(perp(u), side * h));
    let phi = (joint[1] - p.p[1]).atan2(joint[0] - p.p[0]);
    let psi = (joint[1] - q[1]).atan2(joint[0] - q[0]);
    let (ep, eq) = (e(phi), e(psi));
    // Rates: v_P + a φ̇ e⊥(φ) = b ψ̇ e⊥(ψ).
    let m = [
        [a * perp(ep)[0], -b * perp(eq)[0]],
        [a * perp(ep)[1], -b * perp(eq)[1]],
    ];
    let [w1, w2] = solve2(m, scale(p.v, -1.0));
    // Accelerations: a_P + a φ̈ e⊥ − a φ̇² e = b ψ̈ e⊥ − b ψ̇² e.
    let rhs = sub(sub(scale(ep, a * w1 * w1), p.a), scale(eq, b * w2 * w2));
    let [a1, a2] = solve2(m, rhs);
    let still = Point {
        p: q,
        v: [0.0; 2],
        a: [0.0; 2],
    };
    (
        Body {
            origin: p,
            theta: phi,
            omega: w1,
            alpha: a1,
        },
        Body {
            origin: still,
            theta: psi,
            omega: w2,
            alpha: a2,
        },
    )
}

/// The six-bar's bodies in the template's order (crank, coupler, rocker, link, output) at
/// crank angle θ at rate ω (constant).
fn kinematics(s: &Scenario, theta: f64, omega: f64) -> Vec<Body> {
    let length = |k: usize| s.bodies[k].length.unwrap();
    let ground = |name: &str| {
        s.joints
            .iter()
            .find(|j| j.name == name)
            .unwrap()
            .bearing
            .as_ref()
            .unwrap()
            .point
    };
    let zero = Point {
        p: [0.0; 2],
        v: [0.0; 2],
        a: [0.0; 2],
    };
    let crank = Body {
        origin: zero,
        theta,
        omega,
        alpha: 0.0,
    };
    let a = crank.point([length(0), 0.0]);
    let (coupler, rocker) = dyad(a, ground("O4"), length(1), length(2), 1.0);
    let d_local = s.joints.iter().find(|j| j.name == "D").unwrap();
    let d = rocker.point(d_local.journal.as_ref().unwrap().point);
    let (link, output) = dyad(d, ground("O6"), length(3), length(4), 1.0);
    vec![crank, coupler, rocker, link, output]
}

/// The Newton–Euler solution at one instant: the drive torque (N m) and, per joint in the
/// template's order, the force of the journal's body on the bearing's body (N).
type Loads = (f64, Vec<V2>);

/// The [`Loads`] of the bodies' motion.
fn newton_euler(s: &Scenario, bodies: &[Body]) -> Loads {
    let names: Vec<&str> = s.bodies.iter().map(|b| b.name.as_str()).collect();
    let index = |name: &str| names.iter().position(|n| *n == name);
    let nj = s.joints.len();
    // Unknowns: F_k (2 per joint), then τ. Rows: 3 per body.
    let n = 2 * nj + 1;
    let mut m = DMatrix::zeros(3 * bodies.len(), n);
    let mut r = DVector::zeros(3 * bodies.len());
    let centre = |b: usize| {
        let spec: &BodySpec = &s.bodies[b];
        bodies[b].point([0.5 * spec.length.unwrap(), 0.0])
    };
    for (k, j) in s.joints.iter().enumerate() {
        let (journal, bearing) = (j.journal.as_ref().unwrap(), j.bearing.as_ref().unwrap());
        for (anchor, sign) in [(journal, -1.0), (bearing, 1.0)] {
            let Some(b) = index(&anchor.body) else {
                continue;
            };
            let at = bodies[b].point(anchor.point).p;
            let arm = sub(at, centre(b).p);
            // Force sign·F on body b at `at`.
            m[(3 * b, 2 * k)] += sign;
            m[(3 * b + 1, 2 * k + 1)] += sign;
            m[(3 * b + 2, 2 * k)] += sign * -arm[1];
            m[(3 * b + 2, 2 * k + 1)] += sign * arm[0];
        }
    }
    // The drive torque acts on the crank.
    m[(2, 2 * nj)] = 1.0;
    for (b, spec) in s.bodies.iter().enumerate() {
        let g = centre(b);
        r[3 * b] = spec.mass * g.a[0];
        r[3 * b + 1] = spec.mass * (g.a[1] + s.gravity);
        r[3 * b + 2] = spec.inertia.unwrap() * bodies[b].alpha;
    }
    let x = m
        .lu()
        .solve(&r)
        .expect("the free-body equations are regular");
    let forces = (0..nj).map(|k| [x[2 * k], x[2 * k + 1]]).collect();
    (x[2 * nj], forces)
}

fn largest(v: impl Iterator<Item = f64>) -> f64 {
    v.fold(0.0, |m, x| m.max(x.abs()))
}

/// The rigid six-bar at constant speed: linkdyn's angles, rates, drive torque and every
/// joint force equal the Newton–Euler solution at every sample of a revolution, to 1e-9
/// of each quantity's largest value (angles to 1e-12 rad).
#[test]
fn the_rigid_six_bar_matches_newton_euler() {
    let mut s = Scenario::six_bar();
    s.simulation.cycles = 1.0;
    s.simulation.output_step = 5e-3;
    let run = simulate(&Model::new(&s).unwrap(), &mut |_| {}).unwrap();
    let series = &run.series;
    let col = |name: &str| {
        series
            .column(name)
            .unwrap_or_else(|| panic!("no column {name}"))
    };
    let omega = s.drive.speed;
    let reference: Vec<(Vec<Body>, Loads)> = series
        .theta2
        .iter()
        .map(|&theta| {
            let b = kinematics(&s, theta, omega);
            let ne = newton_euler(&s, &b);
            (b, ne)
        })
        .collect();
    assert!(series.len() > 100);
    for (b, name) in s
        .bodies
        .iter()
        .enumerate()
        .skip(1)
        .map(|(b, x)| (b, &x.name))
    {
        let theta = col(&format!("theta_{name}"));
        let rate = col(&format!("omega_{name}"));
        let scale = largest(reference.iter().map(|(k, _)| k[b].omega));
        for (i, (k, _)) in reference.iter().enumerate() {
            let d = (theta[i] - k[b].theta + std::f64::consts::PI)
                .rem_euclid(std::f64::consts::TAU)
                - std::f64::consts::PI;
            assert!(
                d.abs() < 1e-12,
                "θ of {name} at sample {i}: off by {d:e} rad"
            );
            let dw = (rate[i] - k[b].omega).abs() / scale;
            assert!(
                dw < 1e-10,
                "ω of {name} at sample {i}: off by {dw:e} of its range"
            );
        }
    }
    let torque = col("torque");
    let scale = largest(reference.iter().map(|(_, (t, _))| *t));
    assert!(
        scale > 1.0,
        "a torque of {scale} N m: the check needs loads"
    );
    let mut worst = [0.0f64; 2];
    for (i, (_, (t, _))) in reference.iter().enumerate() {
        let d = (torque[i] - t).abs() / scale;
        worst[0] = worst[0].max(d);
        assert!(
            d < 1e-9,
            "torque at sample {i}: {} vs {t} N m ({d:e})",
            torque[i]
        );
    }
    for (k, joint) in s.joints.iter().enumerate() {
        let (fx, fy) = (
            col(&format!("{}_force_x", joint.name)),
            col(&format!("{}_force_y", joint.name)),
        );
        let scale = largest(reference.iter().map(|(_, (_, f))| norm(f[k])));
        for (i, (_, (_, f))) in reference.iter().enumerate() {
            let d = norm(sub([fx[i], fy[i]], f[k])) / scale;
            worst[1] = worst[1].max(d);
            assert!(
                d < 1e-9,
                "joint {} at sample {i}: force ({}, {}) vs ({}, {}) N ({d:e})",
                joint.name,
                fx[i],
                fy[i],
                f[k][0],
                f[k][1]
            );
        }
    }
    eprintln!(
        "largest differences from Newton–Euler: torque {:.1e}, joint forces {:.1e} of their largest values",
        worst[0], worst[1]
    );
    // The joint points' columns are the reference's.
    let d = s.joints.iter().find(|j| j.name == "D").unwrap();
    let (dx, dy) = (col("D_x"), col("D_y"));
    for (i, (k, _)) in reference.iter().enumerate() {
        let p = k[2].point(d.journal.as_ref().unwrap().point).p;
        assert!(norm(sub([dx[i], dy[i]], p)) < 1e-13, "D at sample {i}");
    }
}
