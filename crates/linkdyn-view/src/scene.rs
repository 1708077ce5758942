//! What the viewer draws, as plain data: joints with a position per frame, bodies between
//! two joints with their modal deflection, the clearance joints' journals, and the plots.
//!
//! The page knows nothing of mechanisms: it draws joints and bodies. This module is the one
//! place that maps a run's outputs onto them, for every mechanism alike, from the run's
//! columns and its mechanism's description ([`linkdyn::model::description::of`]: a custom
//! scenario's `[[bodies]]` and `[[joints]]`, a template's generated ones). Each joint is
//! drawn at its pin `P`, a revolute joint's journal point or a prismatic joint's block: the
//! run's `<joint>_x`, `<joint>_y` where the model declares them (a custom mechanism), else
//! from the bodies' poses, placed down the spanning tree from the ground, each body by its
//! coordinate column (the first its body declares in rad or m: `theta2`, `theta3`,
//! `theta_<name>`, `slider_position`, `<name>_position`) and the joint that places it:
//!
//! ```text
//! bar at angle θ:       origin = P_other ± ε − R(θ) p    (p: the joint's point on the bar)
//! block at position s:  origin = O + s e(φ) + e n(φ)    (its guide through O at φ, offset e)
//! pin:                  P = origin + R(θ) p              (on the journal's body)
//! ```
//!
//! where a bearing sits at its journal + ε, with `ε = (ex, ey)` for a contact, `c e(α)` for
//! a clearance link and 0 for an ideal joint; the joint `joint.*` models has its bearing
//! drawn apart, at `P + ε` (`<joint>'`). The four-bar: `O2 = 0`, `A = L2 e(θ2)`,
//! `A' = A + ε`, `C = A' + L3 e(θ3)` (`= O4 + L4 e(θ4)`), `O4 = L1 e(θ1)`. Each bar is its
//! chord from its joint at `[0, 0]` to its joint at `[L, 0]`, bent by
//! `w(ξ) = Σ_i q_i sin(iπξ)` along the chord's normal, `ξ ∈ [0, 1]` from the first to the
//! second; a bar with more joints (a ternary link) adds a rigid edge to each of them from
//! its first one; a block is drawn as a short bar along its guide from its pin
//! (`<block>+` its front), on its guide line (`<block> guide`).

use linkdyn::mechanism::{Anchor, BodyKind, Connection, Topology};
use linkdyn::model::description::Description;
use linkdyn::model::Model;
use linkdyn::output::Declared;
use linkdyn::scenario::{
    AnchorSpec, BodySpec, BodyType, JointDescription, JointKind, JointSpec, JointType,
    MechanismType, Scenario,
};
use std::fmt;

/// Points along a flexible body at which its deflection is drawn.
pub const NODES: usize = 33;
/// The most frames a page holds: a longer run is decimated (the plots keep every
/// sample's extremes, so spikes between frames still show).
pub const MAX_FRAMES: usize = 20_000;

/// A run that cannot be viewed.
#[derive(Debug)]
pub struct SceneError(pub String);

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for SceneError {}

/// A joint: a point of the mechanism, fixed (ground) or moving.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    pub name: String,
    pub ground: bool,
    /// Position per frame (m).
    pub x: Vec<f64>,
    pub y: Vec<f64>,
}

/// A body drawn from joint `from` to joint `to`, bent by its modes.
#[derive(Clone, Debug, PartialEq)]
pub struct Body {
    pub name: String,
    pub from: usize,
    pub to: usize,
    /// Mode shapes at the nodes: `shapes[i][n]` of mode i at `ξ_n = n / (NODES − 1)`.
    pub shapes: Vec<Vec<f64>>,
    /// Modal coordinates per frame: `modal[i][k]` (m).
    pub modal: Vec<Vec<f64>>,
}

impl Body {
    /// The deflection at every node at frame `k` (m): `Σ_i q_i(k) φ_i(ξ_n)`.
    pub fn deflection(&self, k: usize) -> Vec<f64> {
        (0..NODES)
            .map(|n| {
                self.shapes
                    .iter()
                    .zip(&self.modal)
                    .map(|(phi, q)| phi[n] * q[k])
                    .sum()
            })
            .collect()
    }
}

/// A clearance joint's journal, for its inset: its centre relative to the bearing's, in
/// units of the clearance, and the contact force on it.
#[derive(Clone, Debug, PartialEq)]
pub struct Clearance {
    /// The joint's name (`A`, `C`, …).
    pub name: String,
    /// The joint it belongs to (index into the joints).
    pub joint: usize,
    pub model: String,
    /// Radial clearance c (m).
    pub clearance: f64,
    /// Journal centre − bearing centre, over c, per frame.
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    /// Normal contact force on the journal (N) per frame, 0 in free flight; empty for the
    /// clearance link (no contact force).
    pub force: Vec<f64>,
}

/// A signal against time, with the extremes of every sample between two frames.
#[derive(Clone, Debug, PartialEq)]
pub struct Plot {
    pub name: String,
    pub unit: String,
    /// Smallest and largest value of the samples in each frame's bucket.
    pub low: Vec<f64>,
    pub high: Vec<f64>,
}

/// Everything the page draws.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    pub title: String,
    /// Time of each frame (s).
    pub t: Vec<f64>,
    /// Index in the run's samples of each frame.
    pub samples: Vec<usize>,
    pub joints: Vec<Joint>,
    pub bodies: Vec<Body>,
    /// The clearance joints' insets: `joint.*`'s first, then each `[clearances.<joint>]`
    /// table's (their eccentricity, at most the clearance, is drawn in the inset only).
    pub clearances: Vec<Clearance>,
    pub plots: Vec<Plot>,
    /// Deflection magnification: the largest deflection drawn as 5 % of the mechanism's
    /// size, its longest bar (1 when nothing bends).
    pub magnification: f64,
}

/// A run's columns by name.
struct Columns<'a, V>(&'a [(String, V)]);

impl<'a, V: AsRef<[f64]>> Columns<'a, V> {
    fn get(&self, name: &str) -> Result<&'a [f64], SceneError> {
        self.0
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_ref())
            .ok_or_else(|| SceneError(format!("the run has no `{name}` column")))
    }

    fn has(&self, name: &str) -> bool {
        self.0.iter().any(|(n, _)| n == name)
    }
}

/// The frames of `n` samples: all of them up to [`MAX_FRAMES`], else every `stride`-th
/// (the last sample always kept).
pub fn frames(n: usize, max_frames: usize) -> Vec<usize> {
    if n <= max_frames {
        return (0..n).collect();
    }
    let stride = n.div_ceil(max_frames - 1);
    let mut k: Vec<usize> = (0..n).step_by(stride).collect();
    if k.last() != Some(&(n - 1)) {
        k.push(n - 1);
    }
    k
}

/// The extremes of `values` over each frame's bucket: from its sample to the next frame's.
fn envelope(values: &[f64], frames: &[usize]) -> (Vec<f64>, Vec<f64>) {
    frames
        .iter()
        .enumerate()
        .map(|(i, &k)| {
            let end = frames.get(i + 1).copied().unwrap_or(k + 1).max(k + 1);
            values[k..end.min(values.len())]
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                    (lo.min(*v), hi.max(*v))
                })
        })
        .unzip()
}

/// The columns of a joint law: `joint.*`'s by their own names (`alpha2`, `ex`, …), a
/// `[clearances.<joint>]` table's prefixed with the joint's (`C_alpha`, `C_ex`, …).
struct LawColumns {
    alpha: String,
    ex: String,
    ey: String,
    force: String,
}

impl LawColumns {
    /// `joint.*`'s columns (`None`), or those of the table of joint `name`.
    fn of(name: Option<&str>) -> LawColumns {
        match name {
            None => LawColumns {
                alpha: "alpha2".into(),
                ex: "ex".into(),
                ey: "ey".into(),
                force: "contact_force".into(),
            },
            Some(j) => LawColumns {
                alpha: format!("{j}_alpha"),
                ex: format!("{j}_ex"),
                ey: format!("{j}_ey"),
                force: format!("{j}_contact_force"),
            },
        }
    }
}

/// `ε = B − A` at every sample: 0 for the ideal joint, `c e(α2)` for the clearance link,
/// `(ex, ey)` for the contact.
fn eccentricity<V: AsRef<[f64]>>(
    c: &Columns<'_, V>,
    joint: &JointSpec,
    samples: usize,
    names: &LawColumns,
) -> Result<(Vec<f64>, Vec<f64>), SceneError> {
    Ok(match joint.model {
        JointKind::Ideal => (vec![0.0; samples], vec![0.0; samples]),
        JointKind::ClearanceLink => c
            .get(&names.alpha)?
            .iter()
            .map(|a| (joint.clearance * a.cos(), joint.clearance * a.sin()))
            .unzip(),
        JointKind::Contact => (c.get(&names.ex)?.to_vec(), c.get(&names.ey)?.to_vec()),
    })
}

/// The pinned–pinned shapes `sin(iπξ)` of `modes` modes at the nodes.
fn pinned_pinned_shapes(modes: usize) -> Vec<Vec<f64>> {
    (1..=modes)
        .map(|i| {
            (0..NODES)
                .map(|n| {
                    let xi = n as f64 / (NODES - 1) as f64;
                    (i as f64 * std::f64::consts::PI * xi).sin()
                })
                .collect()
        })
        .collect()
}

/// The body `name` from joint `from` to `to`, with the run's modal coordinates
/// `q_<name>_<i>` at the frames `keep` (none for a rigid link).
fn body<V: AsRef<[f64]>>(
    c: &Columns<'_, V>,
    name: &str,
    (from, to): (usize, usize),
    keep: &[usize],
) -> Result<Body, SceneError> {
    let mut modal = Vec::new();
    for i in 1.. {
        let column = format!("q_{name}_{i}");
        if !c.has(&column) {
            break;
        }
        let q = c.get(&column)?;
        modal.push(keep.iter().map(|&k| q[k]).collect());
    }
    Ok(Body {
        name: name.to_string(),
        from,
        to,
        shapes: pinned_pinned_shapes(modal.len()),
        modal,
    })
}

/// The largest |deflection| of any body at any node and frame (m).
fn largest_deflection(bodies: &[Body], frames: usize) -> f64 {
    bodies
        .iter()
        .filter(|b| !b.modal.is_empty())
        .flat_map(|b| (0..frames).flat_map(move |k| b.deflection(k)))
        .fold(0.0, |m, w| m.max(w.abs()))
}

/// The plots of current, torque and (where the run has them) the contact forces:
/// `joint.*`'s, then each `[clearances.<joint>]` contact's (`C_contact_force`).
fn plots<V: AsRef<[f64]>>(c: &Columns<'_, V>, keep: &[usize]) -> Result<Vec<Plot>, SceneError> {
    let mut plots = Vec::new();
    let others =
        c.0.iter()
            .map(|(n, _)| n.as_str())
            .filter(|n| n.len() > "_contact_force".len() && n.ends_with("_contact_force"));
    let named = [("current", "A"), ("torque", "N m"), ("contact_force", "N")];
    for (name, unit) in named.into_iter().chain(others.map(|n| (n, "N"))) {
        if c.has(name) {
            let (low, high) = envelope(c.get(name)?, keep);
            plots.push(Plot {
                name: name.into(),
                unit: unit.into(),
                low,
                high,
            });
        }
    }
    Ok(plots)
}

/// The scene of a run of any mechanism, from its columns (owned or borrowed) and scenario,
/// with at most `max_frames` frames.
pub fn of_run<V: AsRef<[f64]>>(
    columns: &[(String, V)],
    scenario: &Scenario,
    max_frames: usize,
) -> Result<Scene, SceneError> {
    let model = check_run(columns, scenario)?;
    let description = linkdyn::model::description::of(scenario)
        .map_err(|e| SceneError(format!("the run's scenario is not valid: {e}")))?;
    scene(
        &Columns(columns),
        scenario,
        &model,
        &description,
        max_frames,
    )
}

/// What a page can be drawn from: a valid scenario (the rules of `linkdyn run`: no
/// negative length), and at least two samples of finite values at increasing times. The
/// scenario's model, built once here, for the scenes that read it.
fn check_run<V: AsRef<[f64]>>(
    columns: &[(String, V)],
    scenario: &Scenario,
) -> Result<linkdyn::model::Model, SceneError> {
    let model = linkdyn::model::Model::new(scenario)
        .map_err(|e| SceneError(format!("the run's scenario is not valid: {e}")))?;
    let t = columns
        .iter()
        .find(|(n, _)| n == "t")
        .map(|(_, v)| v.as_ref())
        .ok_or_else(|| SceneError("the run has no `t` column".into()))?;
    if t.len() < 2 {
        return Err(SceneError(format!(
            "the run has {} samples; a viewer needs at least 2",
            t.len()
        )));
    }
    for (name, values) in columns {
        let values = values.as_ref();
        if values.len() != t.len() {
            return Err(SceneError(format!(
                "column `{name}` has {} values for {} times",
                values.len(),
                t.len()
            )));
        }
        if let Some(k) = values.iter().position(|v| !v.is_finite()) {
            return Err(SceneError(format!(
                "column `{name}` is {} at sample {k} (t = {}): not a finite number",
                values[k], t[k]
            )));
        }
    }
    if let Some(k) = t.windows(2).position(|w| w[1] <= w[0]) {
        return Err(SceneError(format!(
            "the times do not increase: t = {} at sample {} after t = {}",
            t[k + 1],
            k + 1,
            t[k]
        )));
    }
    Ok(model)
}

/// A fixed joint at every frame.
fn fixed(name: &str, (x, y): (f64, f64), frames: usize) -> Joint {
    Joint {
        name: name.into(),
        ground: true,
        x: vec![x; frames],
        y: vec![y; frames],
    }
}

/// The `[clearances.<joint>]` joints for a title: ", clearance-link joint C (c = 0.1 mm)".
fn other_joints(scenario: &Scenario) -> String {
    scenario
        .clearances
        .iter()
        .filter(|(_, j)| j.model != JointKind::Ideal)
        .map(|(name, j)| format!(", {}", joint_words(j, name)))
        .collect()
}

/// "contact joint B (c = 0.5 mm)".
fn joint_words(joint: &JointSpec, at: &str) -> String {
    match joint.model {
        JointKind::Ideal => "ideal joints".to_string(),
        JointKind::ClearanceLink => {
            format!(
                "clearance-link joint {at} (c = {} mm)",
                joint.clearance * 1e3
            )
        }
        JointKind::Contact => format!("contact joint {at} (c = {} mm)", joint.clearance * 1e3),
    }
}

/// The deflection magnification that draws the largest deflection at 5 % of the
/// mechanism's size (1 when nothing deflects).
fn magnification(size: f64, largest: f64) -> f64 {
    if largest > 0.0 {
        0.05 * size / largest
    } else {
        1.0
    }
}

/// The scene of a run from its columns, model and description, with at most `max_frames`
/// frames.
fn scene<V: AsRef<[f64]>>(
    c: &Columns<'_, V>,
    scenario: &Scenario,
    model: &Model,
    description: &Description<'_>,
    max_frames: usize,
) -> Result<Scene, SceneError> {
    let t = c.get("t")?;
    let keep = frames(t.len(), max_frames.max(2));
    let at = model.joint_at();
    let eccentrics = eccentrics(c, scenario, model)?;
    let primary = eccentrics.iter().find(|e| e.joint == at);
    let pins = pins(c, model, &eccentrics, &keep)?;
    let (mut joints, sides) = drawn_joints(&description.joints, &pins, primary, &keep);
    let (mut bodies, size) = drawn_bodies(c, description, &sides, &keep)?;
    for guide in guides(&description.joints, &joints, &sides, size) {
        joints.extend(guide.ends);
        let ends = (joints.len() - 2, joints.len() - 1);
        bodies.push(body(c, &format!("{} guide", guide.block), ends, &keep)?);
        joints.push(guide.front);
        let block = (guide.pin, joints.len() - 1);
        bodies.push(body(c, guide.block, block, &keep)?);
    }
    bodies.retain(|b| b.from != b.to);
    let largest = largest_deflection(&bodies, keep.len());
    let bearing = sides.get(at).map_or(0, |s| s.1);
    let clearances = insets(c, &eccentrics, (at, bearing), &joints, &keep)?;
    let name = &model.mechanism.topology.joints[at].name;
    let duration = t.last().copied().unwrap_or(0.0);
    Ok(Scene {
        title: title(scenario, &description.bodies, name, duration),
        t: keep.iter().map(|&k| t[k]).collect(),
        plots: plots(c, &keep)?,
        samples: keep,
        joints,
        bodies,
        clearances,
        magnification: magnification(size, largest),
    })
}

/// A clearance joint of the run, `joint.*`'s or a `[clearances.<joint>]` table's: its
/// joint (name, index), keys and columns, and its `ε` at every sample.
struct Eccentric<'a> {
    name: &'a str,
    joint: usize,
    spec: &'a JointSpec,
    columns: LawColumns,
    ex: Vec<f64>,
    ey: Vec<f64>,
}

/// The run's clearance joints: `joint.*`'s first, then each `[clearances.<joint>]` table's
/// (the ideal ones left out), the order of the model's joint laws.
fn eccentrics<'a, V: AsRef<[f64]>>(
    c: &Columns<'_, V>,
    scenario: &'a Scenario,
    model: &'a Model,
) -> Result<Vec<Eccentric<'a>>, SceneError> {
    let samples = c.get("t")?.len();
    let joints = &model.mechanism.topology.joints;
    let first = (
        joints[model.joint_at()].name.as_str(),
        &scenario.joint,
        None,
    );
    let tables = (scenario.clearances.iter()).map(|(n, spec)| (n.as_str(), spec, Some(n.as_str())));
    let mut out = Vec::new();
    for (name, spec, table) in std::iter::once(first).chain(tables) {
        if spec.model == JointKind::Ideal {
            continue;
        }
        let joint = joints.iter().position(|j| j.name == name).ok_or_else(|| {
            SceneError(format!(
                "[clearances.{name}] names no joint of the mechanism"
            ))
        })?;
        let columns = LawColumns::of(table);
        let (ex, ey) = eccentricity(c, spec, samples, &columns)?;
        out.push(Eccentric {
            name,
            joint,
            spec,
            columns,
            ex,
            ey,
        });
    }
    Ok(out)
}

/// `ε` of joint `j` at sample `k`: its clearance joint's, 0 at an ideal joint (m).
fn epsilon(eccentrics: &[Eccentric<'_>], j: usize, k: usize) -> [f64; 2] {
    (eccentrics.iter().find(|e| e.joint == j)).map_or([0.0; 2], |e| [e.ex[k], e.ey[k]])
}

/// A point's position per frame, x and y (m).
type Track = (Vec<f64>, Vec<f64>);

/// Each joint's pin (x and y) at the frames `keep`, in the joints' order: the run's
/// `<joint>_x`, `<joint>_y` where the model declares them (a custom mechanism's), else from
/// the bodies' poses ([`poses`]).
fn pins<V: AsRef<[f64]>>(
    c: &Columns<'_, V>,
    model: &Model,
    eccentrics: &[Eccentric<'_>],
    keep: &[usize],
) -> Result<Vec<Track>, SceneError> {
    let declared = model.output_columns();
    let topology = &model.mechanism.topology;
    let written = |name: &str| declared.iter().any(|d| d.name == format!("{name}_x"));
    let posed = if topology.joints.iter().all(|j| written(&j.name)) {
        Vec::new()
    } else {
        let coordinates = coordinates(c, topology, &declared)?;
        (keep.iter())
            .map(|&k| poses(topology, &coordinates, eccentrics, k))
            .collect()
    };
    let mut out = Vec::with_capacity(topology.joints.len());
    for joint in &topology.joints {
        out.push(if written(&joint.name) {
            let x = c.get(&format!("{}_x", joint.name))?;
            let y = c.get(&format!("{}_y", joint.name))?;
            keep.iter().map(|&k| (x[k], y[k])).unzip()
        } else {
            posed
                .iter()
                .map(|p| pin(&joint.connection, p).into())
                .unzip()
        });
    }
    Ok(out)
}

/// Each body's coordinate at every sample, by the model's declared columns: the first its
/// body declares in the coordinate's unit, rad for a bar's angle (`theta2`, `theta3`,
/// `theta4`, `theta_<name>`), m for a block's position (`slider_position`,
/// `<name>_position`).
fn coordinates<'c, V: AsRef<[f64]>>(
    c: &Columns<'c, V>,
    topology: &Topology,
    declared: &[Declared],
) -> Result<Vec<&'c [f64]>, SceneError> {
    let column = |name: &str, kind: BodyKind| {
        let (unit, what) = match kind {
            BodyKind::Bar { .. } => ("rad", "angle"),
            BodyKind::Block => ("m", "position"),
        };
        let by = format!("body {name}");
        let found = declared.iter().find(|d| d.by == by && d.unit == unit);
        let found = found.ok_or_else(|| {
            SceneError(format!("the run declares no {what} column of body {name}"))
        })?;
        c.get(&found.name)
    };
    (topology.bodies.iter())
        .map(|b| column(&b.name, b.kind))
        .collect()
}

/// A body's frame: its origin (m) and its axis's angle (rad).
#[derive(Clone, Copy, Debug, Default)]
struct Pose {
    origin: [f64; 2],
    angle: f64,
}

impl Pose {
    /// The point `p` of the body (in its frame) in the world: `origin + R(θ) p` (m).
    fn point(&self, p: [f64; 2]) -> [f64; 2] {
        let (s, c) = self.angle.sin_cos();
        let [x, y] = self.origin;
        [x + p[0] * c - p[1] * s, y + p[0] * s + p[1] * c]
    }
}

/// An anchor's point in the world at the poses `poses` (m).
fn anchor(a: &Anchor, poses: &[Pose]) -> [f64; 2] {
    match a {
        Anchor::Ground(p) => [p.x, p.y],
        Anchor::Body { body, point } => poses[*body].point([point.x, point.y]),
    }
}

/// A joint's pin in the poses: a revolute joint's journal point, a prismatic joint's
/// block (m).
fn pin(connection: &Connection, poses: &[Pose]) -> [f64; 2] {
    match connection {
        Connection::Revolute { journal, .. } => anchor(journal, poses),
        Connection::Prismatic { body, .. } => poses[*body].origin,
    }
}

/// Every body's pose at sample `k`, down the spanning tree from the ground: each body at
/// its coordinate, placed by its tree joint ([`placed`]).
fn poses(
    topology: &Topology,
    coordinates: &[&[f64]],
    eccentrics: &[Eccentric<'_>],
    k: usize,
) -> Vec<Pose> {
    let mut poses = vec![Pose::default(); topology.bodies.len()];
    for node in &topology.tree {
        let connection = &topology.joints[node.joint].connection;
        let eps = epsilon(eccentrics, node.joint, k);
        let coordinate = coordinates[node.body][k];
        poses[node.body] = placed(connection, node.body, (coordinate, eps), &poses);
    }
    poses
}

/// The pose of `body` at `coordinate` that `connection` gives it, with its joint's `ε`
/// and the poses of the bodies before it: a block on its guide through `O` at `φ`,
/// `origin = O + s e(φ) + e n(φ)`; a bar at angle θ with its point `p` where the joint's
/// other side puts it (a bearing at the journal + ε, a journal at the bearing − ε),
/// `origin = P − R(θ) p`.
fn placed(
    connection: &Connection,
    body: usize,
    (coordinate, eps): (f64, [f64; 2]),
    poses: &[Pose],
) -> Pose {
    match *connection {
        Connection::Prismatic {
            origin,
            angle,
            offset,
            ..
        } => {
            let on_line = Pose {
                origin: [origin.x, origin.y],
                angle,
            };
            Pose {
                origin: on_line.point([coordinate, offset]),
                angle,
            }
        }
        Connection::Revolute { journal, bearing } => {
            let (own, other, sign) = if bearing.body() == Some(body) {
                (bearing, journal, 1.0)
            } else {
                (journal, bearing, -1.0)
            };
            // origin = (P_other ± ε) − R(θ) p: the point −p from the placed point.
            let p = anchor(&other, poses);
            let local = match own {
                Anchor::Body { point, .. } => [-point.x, -point.y],
                Anchor::Ground(_) => [0.0; 2],
            };
            let at = Pose {
                origin: [p[0] + sign * eps[0], p[1] + sign * eps[1]],
                angle: coordinate,
            };
            Pose {
                origin: at.point(local),
                angle: coordinate,
            }
        }
    }
}

/// The drawn joints, in the description's order: each at its pin, fixed where it has a
/// ground side, and the bearing of the joint `primary` models apart at the pin + ε
/// (`<joint>'`); and per joint, where its journal side and its bearing side are drawn.
fn drawn_joints(
    description: &[JointDescription],
    pins: &[Track],
    primary: Option<&Eccentric<'_>>,
    keep: &[usize],
) -> (Vec<Joint>, Vec<(usize, usize)>) {
    let mut joints = Vec::new();
    let mut sides = Vec::new();
    for (index, (j, (x, y))) in description.iter().zip(pins).enumerate() {
        let ground = j.kind == JointType::Revolute
            && [&j.journal, &j.bearing]
                .iter()
                .any(|a| a.as_ref().is_some_and(|a| a.body == "ground"));
        joints.push(if ground {
            fixed(&j.name, (x[0], y[0]), keep.len())
        } else {
            moving(&j.name, x.clone(), y.clone())
        });
        let journal = joints.len() - 1;
        let bearing = match primary.filter(|e| e.joint == index) {
            Some(e) => {
                let side =
                    |p: &[f64], eps: &[f64]| keep.iter().zip(p).map(|(&k, p)| p + eps[k]).collect();
                joints.push(moving(
                    &format!("{}'", j.name),
                    side(x, &e.ex),
                    side(y, &e.ey),
                ));
                joints.len() - 1
            }
            None => journal,
        };
        sides.push((journal, bearing));
    }
    (joints, sides)
}

/// A moving joint at the positions `x`, `y` (one per frame).
fn moving(name: &str, x: Vec<f64>, y: Vec<f64>) -> Joint {
    Joint {
        name: name.into(),
        ground: false,
        x,
        y,
    }
}

/// The drawn bodies and the mechanism's size (its longest bar, m): each bar as its chord
/// from its joint at `[0, 0]` to its joint at `[L, 0]`, and from its first drawn joint a
/// rigid edge (`<body>'`) to each other joint on it (a ternary link's third, a block's).
fn drawn_bodies<V: AsRef<[f64]>>(
    c: &Columns<'_, V>,
    description: &Description<'_>,
    sides: &[(usize, usize)],
    keep: &[usize],
) -> Result<(Vec<Body>, f64), SceneError> {
    let mut bodies = Vec::new();
    let mut size: f64 = 0.0;
    for b in description.bodies.iter() {
        let points = points_on(b, &description.joints, sides);
        let length = b.length.unwrap_or(0.0);
        size = size.max(length);
        let find = |x: f64| {
            points
                .iter()
                .find(|(_, p)| (p[0] - x).abs() <= 1e-12 * length.max(1e-300) && p[1] == 0.0)
                .map(|(k, _)| *k)
        };
        let chord = match b.kind {
            BodyType::Bar => find(0.0).zip(find(length)),
            BodyType::Block => None,
        };
        let first = chord
            .map(|(from, _)| from)
            .or(points.first().map(|(k, _)| *k));
        if let Some((from, to)) = chord {
            bodies.push(body(c, &b.name, (from, to), keep)?);
        }
        let first_point = points.first().map(|(_, p)| *p);
        if let Some(first) = first {
            for &(k, p) in &points {
                // An edge to a joint at the first one's point would have no length.
                let apart = chord.is_some() || Some(p) != first_point;
                if k != first && apart && chord.is_none_or(|(_, to)| k != to) {
                    bodies.push(body(c, &format!("{}'", b.name), (first, k), keep)?);
                }
            }
        }
    }
    Ok((bodies, size))
}

/// The drawn joints on body `b`, with their points in its frame: each joint's journal or
/// bearing side on it, and a prismatic joint's block at its origin.
fn points_on(
    b: &BodySpec,
    joints: &[JointDescription],
    sides: &[(usize, usize)],
) -> Vec<(usize, [f64; 2])> {
    let on = |a: &Option<AnchorSpec>| a.as_ref().is_some_and(|a| a.body == b.name);
    let mut points = Vec::new();
    for (j, &(journal, bearing)) in joints.iter().zip(sides) {
        if on(&j.journal) {
            points.push((journal, j.journal.as_ref().map_or([0.0; 2], |a| a.point)));
        } else if on(&j.bearing) {
            points.push((bearing, j.bearing.as_ref().map_or([0.0; 2], |a| a.point)));
        } else if j.kind == JointType::Prismatic && j.body.as_deref() == Some(&b.name) {
            points.push((journal, [0.0; 2]));
        }
    }
    points
}

/// A prismatic joint's guide and block, drawn: the block as a bar of [`BLOCK`] `size`
/// along the guide from its pin (drawn as joint `pin`) to its front (`<block>+`), and the
/// guide line's two fixed ends (`<joint>-`, `<joint>+`), a block's length beyond the
/// block's travel over the run.
struct Guide<'a> {
    block: &'a str,
    pin: usize,
    ends: [Joint; 2],
    front: Joint,
}

/// A block's drawn length, in units of the mechanism's size.
const BLOCK: f64 = 0.15;

/// Each prismatic joint's [`Guide`], with `sides` where each joint is drawn.
fn guides<'a>(
    joints: &'a [JointDescription],
    drawn: &[Joint],
    sides: &[(usize, usize)],
    size: f64,
) -> Vec<Guide<'a>> {
    let frames = drawn.first().map_or(0, |j| j.x.len());
    let prismatic = joints.iter().zip(sides);
    prismatic
        .filter(|(j, _)| j.kind == JointType::Prismatic)
        .map(|(j, &(pin, _))| {
            let origin = j.origin.unwrap_or([0.0; 2]);
            let (s, co) = j.angle.unwrap_or(0.0).sin_cos();
            let e = j.offset.unwrap_or(0.0);
            let line = |d: f64| (origin[0] + d * co - e * s, origin[1] + d * s + e * co);
            let block = j.body.as_deref().unwrap_or(&j.name);
            let length = BLOCK * size.max(1e-3);
            let at = &drawn[pin];
            // The pin's position along the guide, at every frame.
            let along = at.x.iter().zip(&at.y);
            let along = along.map(|(x, y)| (x - origin[0]) * co + (y - origin[1]) * s);
            let (low, high) = along.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), d| {
                (l.min(d), h.max(d))
            });
            let front = moving(
                &format!("{block}+"),
                at.x.iter().map(|x| x + length * co).collect(),
                at.y.iter().map(|y| y + length * s).collect(),
            );
            let ends = [
                fixed(&format!("{}-", j.name), line(low - length), frames),
                fixed(&format!("{}+", j.name), line(high + 2.0 * length), frames),
            ];
            Guide {
                block,
                pin,
                ends,
                front,
            }
        })
        .collect()
}

/// The insets of the clearance joints, each at its drawn joint: the one `joint.*` models
/// at its bearing (`at` drawn as `bearing`), the others at their pins.
fn insets<V: AsRef<[f64]>>(
    c: &Columns<'_, V>,
    eccentrics: &[Eccentric<'_>],
    (at, bearing): (usize, usize),
    joints: &[Joint],
    keep: &[usize],
) -> Result<Vec<Clearance>, SceneError> {
    let drawn = |e: &Eccentric<'_>| {
        if e.joint == at {
            bearing
        } else {
            joints.iter().position(|j| j.name == e.name).unwrap_or(0)
        }
    };
    (eccentrics.iter())
        .map(|e| inset(c, e, drawn(e), keep))
        .collect()
}

/// The clearance inset of `e`, drawn as joint `index`: the journal relative to the
/// bearing, `−ε / c`, and a contact's force.
fn inset<V: AsRef<[f64]>>(
    c: &Columns<'_, V>,
    e: &Eccentric<'_>,
    index: usize,
    keep: &[usize],
) -> Result<Clearance, SceneError> {
    let contact = e.spec.model == JointKind::Contact;
    let clearance = e.spec.clearance;
    Ok(Clearance {
        name: e.name.to_string(),
        joint: index,
        model: if contact { "contact" } else { "clearance-link" }.into(),
        clearance,
        x: keep.iter().map(|&k| -e.ex[k] / clearance).collect(),
        y: keep.iter().map(|&k| -e.ey[k] / clearance).collect(),
        force: if contact {
            let f = c.get(&e.columns.force)?;
            keep.iter().map(|&k| f[k]).collect()
        } else {
            Vec::new()
        },
    })
}

/// The page's title: the mechanism, its clearance joints (`at`: the one `joint.*`
/// models), its bars' stiffness and the run's span: "four-bar, contact joint A (c = 0.2
/// mm), crank rigid, coupler EI = 2.37e3 N m², rocker rigid, 2 s", "custom mechanism (5
/// bodies), contact joint E (c = 0.1 mm), link EI = 50 N m², 0.5 s".
fn title(scenario: &Scenario, bodies: &[BodySpec], at: &str, duration: f64) -> String {
    let stiffness = |b: &BodySpec| {
        let ei = b.flexural_rigidity.unwrap_or(0.0);
        (b.modes > 0).then(|| format!("{} EI = {ei:e} N m²", b.name))
    };
    let (noun, links) = match scenario.mechanism.kind {
        MechanismType::Custom => {
            let flexible: Vec<String> = bodies.iter().filter_map(stiffness).collect();
            let words = if flexible.is_empty() {
                "rigid bodies".to_string()
            } else {
                flexible.join(", ")
            };
            (format!("custom mechanism ({} bodies)", bodies.len()), words)
        }
        kind => {
            let bars = bodies.iter().filter(|b| b.kind == BodyType::Bar);
            let words: Vec<String> = bars
                .map(|b| stiffness(b).unwrap_or_else(|| format!("{} rigid", b.name)))
                .collect();
            (kind.noun().to_string(), words.join(", "))
        }
    };
    format!(
        "{noun}, {}{}, {links}, {duration} s",
        joint_words(&scenario.joint, at),
        other_joints(scenario)
    )
}
