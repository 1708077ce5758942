//! The mechanism as data: bodies, the joints between them and the ground, and the drive.
//!
//! A planar mechanism is a set of moving bodies connected by joints:
//!
//! - a **bar** has a frame whose origin is its first joint point and whose axis points to
//!   its second joint point, a chord of length `L` (a link, rigid or a flexible beam whose
//!   pinned–pinned modes vanish at both joints, so that the chord is the kinematic body);
//! - a **block** (a slider) is a rigid body whose frame origin is its pin and whose angle
//!   is the angle of its guide.
//!
//! A **revolute** joint joins a point of one body (the journal, or pin) to a point of
//! another body or of the ground (the bearing). With clearance the bearing's centre sits
//! at the journal's centre plus the joint's eccentricity `ε` (zero for an ideal joint):
//!
//! ```text
//! P_bearing = P_journal + ε
//! ```
//!
//! A **prismatic** joint keeps a block on a ground line through `origin` at `angle`,
//! `offset` to its left: the block's origin is `origin + s e(angle) + offset n(angle)` and
//! its angle is `angle`; `s` is its coordinate.
//!
//! The **drive** is a revolute joint between the ground and a bar: its angle is the crank
//! angle `θ2`, the one degree of freedom of the mechanism.
//!
//! [`Topology::new`] finds a spanning tree from the ground (the drive first, then the other
//! ground joints, then outwards): every body gets one coordinate, its absolute angle (a
//! bar) or its slider coordinate `s` (a block); the joints left out of the tree close the
//! loops, two equations each. The mechanism has one degree of freedom exactly when the
//! bodies outnumber twice the loops by one; [`crate::kinematics::Linkage`] solves the loop
//! equations for the dependent coordinates.

use crate::output::{BodyColumns, Declared};
use nalgebra::Vector2;
use std::fmt;

/// What kind of body a body is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum BodyKind {
    /// A bar of chord length `L` (m): frame origin at its first joint point, axis towards
    /// the second at `(L, 0)`.
    Bar {
        /// Chord length (m).
        length: f64,
    },
    /// A rigid slider block: frame origin at its pin, angle that of its guide.
    Block,
}

/// A moving body of the mechanism's kinematics.
#[derive(Clone, Debug, PartialEq)]
pub struct BodyGeometry {
    /// Name, as used in scenario keys and output columns.
    pub name: String,
    /// Bar or block.
    pub kind: BodyKind,
}

/// Where a joint attaches.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Anchor {
    /// A fixed point of the ground (m).
    Ground(Vector2<f64>),
    /// A point of a body, in the body's frame (m).
    Body {
        /// Index of the body.
        body: usize,
        /// The point in the body's frame (m).
        point: Vector2<f64>,
    },
}

impl Anchor {
    /// The body the anchor is on (`None` for the ground).
    pub fn body(&self) -> Option<usize> {
        match self {
            Anchor::Ground(_) => None,
            Anchor::Body { body, .. } => Some(*body),
        }
    }
}

/// How a joint connects.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Connection {
    /// Revolute joint: `P_bearing = P_journal + ε`.
    Revolute {
        /// The pin.
        journal: Anchor,
        /// The bearing (the hole).
        bearing: Anchor,
    },
    /// A block on a ground line.
    Prismatic {
        /// The block.
        body: usize,
        /// A point of the guide line (m).
        origin: Vector2<f64>,
        /// Direction of the guide line (rad).
        angle: f64,
        /// Distance of the block's origin from the line, to its left (m).
        offset: f64,
    },
}

/// A joint of the mechanism.
#[derive(Clone, Debug, PartialEq)]
pub struct JointGeometry {
    /// Name, as used in output columns (`<name>_ex`, …).
    pub name: String,
    /// What it connects.
    pub connection: Connection,
}

/// How a body's tree coordinate is set.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TreeCoordinate {
    /// The crank angle `θ2`, the independent coordinate.
    Driven,
    /// The `k`-th dependent coordinate `u_k`, found by the loop equations.
    Dependent(usize),
}

/// One body's place in the spanning tree.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TreeNode {
    /// The body.
    pub body: usize,
    /// The joint that places it (to the ground or to an earlier body).
    pub joint: usize,
    /// Its coordinate.
    pub coordinate: TreeCoordinate,
}

/// Why a description is not a mechanism with one degree of freedom.
#[derive(Clone, Debug, PartialEq)]
pub enum TopologyError {
    /// A joint refers to a body that does not exist, or joins a body to itself.
    BadJoint {
        /// The joint's name.
        joint: String,
        /// What is wrong.
        reason: String,
    },
    /// A body no chain of joints connects to the ground.
    Unconnected {
        /// The body's name.
        body: String,
    },
    /// The bodies and loops give a number of degrees of freedom other than one.
    Mobility {
        /// Degrees of freedom (bodies − 2 × loops).
        dof: isize,
        /// Moving bodies.
        bodies: usize,
        /// Joints that close a loop (two equations each).
        loops: Vec<String>,
    },
}

impl fmt::Display for TopologyError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TopologyError::BadJoint { joint, reason } => write!(f, "joint {joint}: {reason}"),
            TopologyError::Unconnected { body } => write!(
                f,
                "body {body} is not connected to the ground by any chain of joints"
            ),
            TopologyError::Mobility { dof, bodies, loops } => write!(
                f,
                "the mechanism has {dof} degrees of freedom ({bodies} moving bodies, one coordinate each, less 2 loop-closure equations for each of the {} joint(s) that close a loop: {}); it needs exactly 1, the crank's",
                loops.len(),
                if loops.is_empty() { "none".to_string() } else { loops.join(", ") }
            ),
        }
    }
}

impl std::error::Error for TopologyError {}

/// Bodies, joints and the drive, with the spanning tree that [`crate::kinematics`] uses.
#[derive(Clone, Debug, PartialEq)]
pub struct Topology {
    /// Moving bodies.
    pub bodies: Vec<BodyGeometry>,
    /// Joints (the drive among them).
    pub joints: Vec<JointGeometry>,
    /// Index of the drive joint: revolute, ground bearing, a bar's first point as journal.
    pub drive: usize,
    /// The bodies in tree order (each after the body that places it).
    pub tree: Vec<TreeNode>,
    /// The joints that close loops.
    pub loops: Vec<usize>,
}

impl Topology {
    /// Check a description and build its spanning tree.
    pub fn new(
        bodies: Vec<BodyGeometry>,
        joints: Vec<JointGeometry>,
        drive: usize,
    ) -> Result<Topology, TopologyError> {
        let n = bodies.len();
        let bad = |j: &JointGeometry, reason: String| TopologyError::BadJoint {
            joint: j.name.clone(),
            reason,
        };
        for j in &joints {
            match j.connection {
                Connection::Revolute { journal, bearing } => {
                    for b in [journal.body(), bearing.body()].into_iter().flatten() {
                        if b >= n {
                            return Err(bad(j, format!("no body {b}")));
                        }
                    }
                    if journal.body() == bearing.body() {
                        return Err(bad(j, "joins a body to itself".into()));
                    }
                }
                Connection::Prismatic { body, .. } => {
                    if body >= n {
                        return Err(bad(j, format!("no body {body}")));
                    }
                    if bodies[body].kind != BodyKind::Block {
                        return Err(bad(
                            j,
                            format!(
                                "a prismatic joint guides a block, and {} is a bar",
                                bodies[body].name
                            ),
                        ));
                    }
                }
            }
        }
        let drive_joint = &joints[drive];
        let driven = match drive_joint.connection {
            Connection::Revolute {
                journal: Anchor::Body { body, .. },
                bearing: Anchor::Ground(_),
            }
            | Connection::Revolute {
                journal: Anchor::Ground(_),
                bearing: Anchor::Body { body, .. },
            } if matches!(bodies[body].kind, BodyKind::Bar { .. }) => body,
            _ => {
                return Err(bad(
                    drive_joint,
                    "the drive must be a revolute joint between the ground and a bar".into(),
                ))
            }
        };
        let mut placed = vec![false; n];
        let mut used = vec![false; joints.len()];
        let mut tree = vec![TreeNode {
            body: driven,
            joint: drive,
            coordinate: TreeCoordinate::Driven,
        }];
        placed[driven] = true;
        used[drive] = true;
        let mut dependent = 0;
        let mut place = |body: usize, joint: usize, tree: &mut Vec<TreeNode>| {
            tree.push(TreeNode {
                body,
                joint,
                coordinate: TreeCoordinate::Dependent(dependent),
            });
            dependent += 1;
        };
        // Ground joints first (prismatic guides place their blocks), then outwards.
        for (k, j) in joints.iter().enumerate() {
            let body = match j.connection {
                Connection::Prismatic { body, .. } => Some(body),
                Connection::Revolute { journal, bearing } => match (journal, bearing) {
                    (Anchor::Ground(_), Anchor::Body { body, .. })
                    | (Anchor::Body { body, .. }, Anchor::Ground(_)) => Some(body),
                    _ => None,
                },
            };
            if let Some(b) = body {
                if !used[k]
                    && !placed[b]
                    && (bodies[b].kind == BodyKind::Block)
                        == matches!(j.connection, Connection::Prismatic { .. })
                {
                    placed[b] = true;
                    used[k] = true;
                    place(b, k, &mut tree);
                }
            }
        }
        let mut grew = true;
        while grew {
            grew = false;
            for (k, j) in joints.iter().enumerate() {
                if used[k] {
                    continue;
                }
                if let Connection::Revolute { journal, bearing } = j.connection {
                    let (a, b) = (journal.body(), bearing.body());
                    let placed_of = |x: Option<usize>| x.is_none_or(|i| placed[i]);
                    let next = match (placed_of(a), placed_of(b)) {
                        (true, false) => b,
                        (false, true) => a,
                        _ => None,
                    };
                    if let Some(body) = next {
                        if bodies[body].kind == BodyKind::Block {
                            // A block's pose comes from its guide.
                            continue;
                        }
                        placed[body] = true;
                        used[k] = true;
                        place(body, k, &mut tree);
                        grew = true;
                    }
                }
            }
        }
        if let Some(b) = (0..n).find(|&b| !placed[b]) {
            return Err(TopologyError::Unconnected {
                body: bodies[b].name.clone(),
            });
        }
        let loops: Vec<usize> = (0..joints.len()).filter(|&k| !used[k]).collect();
        if let Some(&k) = loops
            .iter()
            .find(|&&k| matches!(joints[k].connection, Connection::Prismatic { .. }))
        {
            return Err(bad(
                &joints[k],
                "a second guide on a block fixes it (a block takes one prismatic joint)".into(),
            ));
        }
        let dof = n as isize - 2 * loops.len() as isize;
        if dof != 1 {
            return Err(TopologyError::Mobility {
                dof,
                bodies: n,
                loops: loops.iter().map(|&k| joints[k].name.clone()).collect(),
            });
        }
        Ok(Topology {
            bodies,
            joints,
            drive,
            tree,
            loops,
        })
    }

    /// Number of dependent coordinates (every body's but the crank's).
    pub fn dependent(&self) -> usize {
        self.bodies.len() - 1
    }

    /// The body driven by the drive joint (the crank).
    pub fn driven_body(&self) -> usize {
        self.tree[0].body
    }

    /// Index of the joint named `name`.
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// Index of the body named `name`.
    pub fn body_index(&self, name: &str) -> Option<usize> {
        self.bodies.iter().position(|b| b.name == name)
    }
}

/// The template a mechanism was built from: which closed-form checks and column names
/// apply. Every mechanism, a template's too, is built from a description of its bodies
/// and joints ([`crate::model::description`]).
#[derive(Clone, Debug, PartialEq)]
pub enum Template {
    /// The four-bar, with its two-circle closure.
    FourBar(crate::closure::FourBarGeometry),
    /// The slider-crank.
    SliderCrank {
        /// Distance of the guide line from the crank pivot, to its left (m).
        offset: f64,
        /// Direction of the guide line (rad).
        guide_angle: f64,
    },
    /// A mechanism described body by body and joint by joint (`[[bodies]]`, `[[joints]]`):
    /// no closed-form checks; its loops are closed by Newton's method.
    Custom,
}

/// A validated mechanism: topology, the body of each topology body, the start of the
/// assembly branch.
#[derive(Clone, Debug, PartialEq)]
pub struct Mechanism {
    /// Bodies, joints, tree and loops.
    pub topology: Topology,
    /// Mass and elasticity of each body (a block is a point mass at its pin).
    pub bodies: Vec<crate::link::Link>,
    /// Dependent coordinates at the initial crank angle (the branch followed).
    pub start: Vec<f64>,
    /// The template.
    pub template: Template,
}

impl Mechanism {
    /// The scenario table of body `j`'s keys: `links.<name>` for a template's body,
    /// `bodies.<name>` for a custom one.
    pub fn body_key(&self, j: usize) -> String {
        let name = &self.topology.bodies[j].name;
        match self.template {
            Template::Custom => format!("bodies.{name}"),
            _ => format!("links.{name}"),
        }
    }

    /// The largest length of the mechanism: bars and ground distances (m).
    pub fn size(&self) -> f64 {
        let mut size = self.bodies.iter().map(|b| b.length).fold(0.0, f64::max);
        for j in &self.topology.joints {
            match j.connection {
                Connection::Revolute { journal, bearing } => {
                    for a in [journal, bearing] {
                        if let Anchor::Ground(p) = a {
                            size = size.max(p.norm());
                        }
                    }
                }
                Connection::Prismatic { origin, offset, .. } => {
                    size = size.max(origin.norm()).max(offset.abs());
                }
            }
        }
        size
    }

    /// The journal and bearing bodies of revolute joint `k` (`None` for the ground).
    pub fn joint_bodies(&self, k: usize) -> (Option<usize>, Option<usize>) {
        match self.topology.joints[k].connection {
            Connection::Revolute { journal, bearing } => (journal.body(), bearing.body()),
            Connection::Prismatic { body, .. } => (None, Some(body)),
        }
    }

    /// The chord coordinate of the journal's and the bearing's points of revolute joint `k`
    /// on their bodies (m; `None` for the ground).
    pub fn joint_chord_points(&self, k: usize) -> (Option<f64>, Option<f64>) {
        let s = |a: Anchor| match a {
            Anchor::Ground(_) => None,
            Anchor::Body { point, .. } => Some(point.x),
        };
        match self.topology.joints[k].connection {
            Connection::Revolute { journal, bearing } => (s(journal), s(bearing)),
            Connection::Prismatic { .. } => (None, None),
        }
    }
}

/// The slider-crank's own columns, in order: name, unit, meaning.
const SLIDER_CRANK_COLUMNS: [(&str, &str, &str); 5] = [
    ("w_rod_mid", "m", "mid-span deflection of the rod"),
    ("slider_position", "m", "slider position along the guide"),
    ("slider_velocity", "m/s", "slider velocity along the guide"),
    (
        "slider_acceleration",
        "m/s²",
        "slider acceleration along the guide",
    ),
    (
        "guide_force",
        "N",
        "force of the guide on the slider, normal to the guide",
    ),
];

impl Mechanism {
    /// The bodies' output columns ([`crate::output`]); `flexible(j)`: whether body `j` has
    /// modes (integrated or condensed). Each body's coordinate (a bar's angle, a block's
    /// position) is the first column it declares (`by` = `body <name>`) in its unit, rad
    /// or m: a reader finds a body's pose by that rule (the viewer does).
    ///
    /// Every mechanism: the crank angle `theta2` and rate `omega2`. The four-bar: the
    /// coupler and rocker chord angles and rates `theta3`, `theta4`, `omega3`, `omega4`,
    /// the mid-span deflections `w_crank_mid`, `w_coupler_mid`, `w_rocker_mid`. The
    /// slider-crank: the rod's `theta3`, `omega3`, the crank's `w_crank_mid`, and its own
    /// `w_rod_mid`, `slider_position`, `slider_velocity`, `slider_acceleration`,
    /// `guide_force`. A custom mechanism, per body in body order: a bar other than the
    /// driven one `theta_<name>`, `omega_<name>`; a flexible bar `w_<name>_mid`; a block
    /// `<name>_position`, `<name>_velocity`, `<name>_acceleration` along its guide; then
    /// per joint its point `<name>_x`, `<name>_y` (a revolute joint's pin, a prismatic
    /// joint's block) and force `<name>_force_x`, `<name>_force_y` (the journal side's on
    /// the bearing side; a prismatic joint's: the guide's on its block).
    pub fn body_columns(&self, flexible: impl Fn(usize) -> bool) -> BodyColumns {
        let name_of = |j: usize| self.topology.bodies[j].name.as_str();
        let named = |name: &str, unit, meaning: &str, j: usize| {
            Declared::named(name, unit, meaning, &format!("body {}", name_of(j)))
        };
        let own = |name: String, unit, meaning: String, by: &str| {
            Declared::extra(name, unit, meaning, by.to_string())
        };
        // The crank's columns are the driven body's (a custom mechanism's need not be first).
        let crank = self.topology.driven_body();
        let mut columns = BodyColumns {
            common: vec![
                named("theta2", "rad", "crank angle θ2", crank),
                named("omega2", "rad/s", "crank rate θ̇2", crank),
            ],
            ..BodyColumns::default()
        };
        let w_crank = || named("w_crank_mid", "m", "mid-span deflection of the crank", 0);
        match self.template {
            Template::FourBar(_) => {
                columns.common.extend([
                    named("theta3", "rad", "coupler chord angle θ3", 1),
                    named("theta4", "rad", "rocker chord angle θ4", 2),
                    named("omega3", "rad/s", "coupler chord rate θ̇3", 1),
                    named("omega4", "rad/s", "rocker chord rate θ̇4", 2),
                ]);
                columns.deflections = vec![
                    w_crank(),
                    named(
                        "w_coupler_mid",
                        "m",
                        "mid-span deflection of the coupler",
                        1,
                    ),
                    named("w_rocker_mid", "m", "mid-span deflection of the rocker", 2),
                ];
            }
            Template::SliderCrank { .. } => {
                columns.common.extend([
                    named("theta3", "rad", "rod chord angle θ3", 1),
                    named("omega3", "rad/s", "rod chord rate θ̇3", 1),
                ]);
                columns.deflections = vec![w_crank()];
                columns.own = SLIDER_CRANK_COLUMNS
                    .iter()
                    .enumerate()
                    .map(|(k, (name, unit, meaning))| {
                        let body = if k == 0 { "body rod" } else { "body slider" };
                        own(name.to_string(), unit, meaning.to_string(), body)
                    })
                    .collect();
            }
            Template::Custom => {
                for (j, body) in self.topology.bodies.iter().enumerate() {
                    let name = &body.name;
                    let by = format!("body {name}");
                    let mut push = |column: &str, unit, meaning: String| {
                        columns
                            .own
                            .push(own(column.to_string(), unit, meaning, &by));
                    };
                    match body.kind {
                        BodyKind::Bar { .. } => {
                            if j != crank {
                                push(
                                    &format!("theta_{name}"),
                                    "rad",
                                    format!("chord angle of {name}"),
                                );
                                push(
                                    &format!("omega_{name}"),
                                    "rad/s",
                                    format!("chord rate of {name}"),
                                );
                            }
                            if flexible(j) {
                                push(
                                    &format!("w_{name}_mid"),
                                    "m",
                                    format!("mid-span deflection of {name}"),
                                );
                            }
                        }
                        BodyKind::Block => {
                            for (what, unit) in [
                                ("position", "m"),
                                ("velocity", "m/s"),
                                ("acceleration", "m/s²"),
                            ] {
                                push(
                                    &format!("{name}_{what}"),
                                    unit,
                                    format!("{what} of {name} along its guide"),
                                );
                            }
                        }
                    }
                }
                for joint in &self.topology.joints {
                    let name = &joint.name;
                    let by = format!("joint {name}");
                    for (column, unit, meaning) in [
                        ("x", "m", "point, x (a revolute joint's pin, a prismatic joint's block)"),
                        ("y", "m", "point, y"),
                        ("force_x", "N", "force of the journal side on the bearing side (a prismatic joint's: of the guide on its block), x"),
                        ("force_y", "N", "force, y"),
                    ] {
                        columns.own.push(own(format!("{name}_{column}"), unit, meaning.to_string(), &by));
                    }
                }
                columns.has_joint_forces = true;
            }
        }
        columns
    }
}
