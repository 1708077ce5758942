//! A mechanism from its description: bodies and joints, checked key by key and turned
//! into a [`Mechanism`] by the one builder, [`build`].
//!
//! A custom mechanism's description is the scenario's `[[bodies]]` and `[[joints]]`
//! (`mechanism.type = "custom"`, [`custom`]); a template's (the four-bar, the
//! slider-crank) is generated from its `links.*` and geometry keys by
//! [`super::templates`]. Every rule names the key (`bodies.<name>.<field>` or a
//! template's `links.<name>.<field>`, `joints.<name>.<field>`), the value and what was
//! expected; what the topology itself gets wrong (a body not connected, the wrong number
//! of degrees of freedom) comes from [`Topology::new`] and names the joints.

use super::{build_link_at, check, checked, invalid, show, ModelError};
use crate::kinematics::{Eccentricity, Linkage};
use crate::link::Link;
use crate::mechanism::{
    Anchor, BodyGeometry, BodyKind, Connection, JointGeometry, Mechanism, Template, Topology,
    TreeCoordinate,
};
use crate::scenario::{
    AnchorSpec, BodySpec, BodyType, JointDescription, JointType, MechanismType, Scenario,
};
use nalgebra::Vector2;
use std::borrow::Cow;

/// The name that stands for the ground in a joint's anchor.
pub const GROUND: &str = "ground";

use crate::schema::MAX_COORDINATE;

/// A mechanism as data: its bodies and joints (in the keys' form), the drive, and the
/// template it comes from.
#[derive(Clone, Debug, PartialEq)]
pub struct Description<'a> {
    /// The moving bodies; each but the driven one with its `start`.
    pub bodies: Cow<'a, [BodySpec]>,
    /// The joints.
    pub joints: Cow<'a, [JointDescription]>,
    /// The drive joint's name (the first joint when `None`).
    pub drive: Option<String>,
    /// [`Template::Custom`] for the scenario's own `[[bodies]]` and `[[joints]]`, whose
    /// every field is a key; a template's closed-form geometry otherwise, whose bodies are
    /// its `links.<name>` keys and whose joints and starts it derives from checked keys.
    pub template: Template,
}

/// The description of a custom scenario: its `[[bodies]]`, `[[joints]]` and
/// `mechanism.drive`.
pub(crate) fn custom(scenario: &Scenario) -> Description<'_> {
    Description {
        bodies: Cow::Borrowed(&scenario.bodies),
        joints: Cow::Borrowed(&scenario.joints),
        drive: scenario.mechanism.drive.clone(),
        template: Template::Custom,
    }
}

/// The description of any scenario's mechanism, the one [`crate::model::Model::new`]
/// builds: a custom scenario's own `[[bodies]]` and `[[joints]]`, a template's generated
/// from its `links.*` and geometry keys, its bodies' starts the closed-form assembly at
/// `drive.initial_angle`. For what reads a run by its bodies and joints (the viewer); it
/// checks the template's keys it reads, not the scenario (a scenario that
/// [`crate::model::Model::new`] accepts has one).
pub fn of(scenario: &Scenario) -> Result<Description<'_>, ModelError> {
    at(scenario, scenario.drive.initial_angle)
}

/// The description of a scenario's mechanism, a template's assembled at `crank_angle`.
pub(crate) fn at(scenario: &Scenario, crank_angle: f64) -> Result<Description<'_>, ModelError> {
    Ok(match scenario.mechanism.kind {
        MechanismType::Custom => custom(scenario),
        MechanismType::FourBar => super::templates::four_bar(scenario, crank_angle)?,
        MechanismType::SliderCrank => super::templates::slider_crank(scenario, crank_angle)?,
    })
}

/// The mechanism of a description (its loops not yet checked over the run).
pub(crate) fn build(description: Description<'_>) -> Result<Mechanism, ModelError> {
    let given = description.template == Template::Custom;
    let table = if given { "bodies" } else { "links" };
    if description.bodies.is_empty() {
        return Err(invalid(
            "bodies",
            "[]",
            "a custom mechanism needs its moving bodies: one [[bodies]] table each (docs/mechanisms.md)",
        ));
    }
    check_names(
        "bodies",
        description.bodies.iter().map(|b| b.name.as_str()),
        true,
    )?;
    check_names(
        "joints",
        description.joints.iter().map(|j| j.name.as_str()),
        false,
    )?;
    let names: Vec<&str> = description.bodies.iter().map(|b| b.name.as_str()).collect();
    let mut geometry = Vec::with_capacity(names.len());
    let mut links = Vec::with_capacity(names.len());
    for body in description.bodies.iter() {
        let (g, link) = build_body(table, body)?;
        geometry.push(g);
        links.push(link);
    }
    let sides = Sides {
        names: &names,
        links: &links,
        given,
    };
    let joints = description
        .joints
        .iter()
        .map(|j| build_joint_geometry(j, &sides))
        .collect::<Result<Vec<_>, _>>()?;
    if joints.is_empty() {
        return Err(invalid(
            "joints",
            "[]",
            "a custom mechanism needs its joints: one [[joints]] table each (docs/mechanisms.md)",
        ));
    }
    let drive = match &description.drive {
        None => 0,
        Some(name) => joints.iter().position(|j| &j.name == name).ok_or_else(|| {
            invalid(
                "mechanism.drive",
                format!("{name:?}"),
                format!("names no joint (the joints: {})", joint_names(&joints)),
            )
        })?,
    };
    let topology = Topology::new(geometry, joints, drive).map_err(ModelError::Topology)?;
    let start = starts(&topology, &description.bodies, given)?;
    Ok(Mechanism {
        topology,
        bodies: links,
        start,
        template: description.template,
    })
}

/// A name as an error message shows it: quoted, with its control and invisible
/// characters escaped (`\n`, `\u{202e}`), and cut after 40 characters.
fn quoted(name: &str) -> String {
    const SHOWN: usize = 40;
    let head: String = name.chars().take(SHOWN).collect();
    if name.chars().nth(SHOWN).is_some() {
        format!("{head:?}… ({} characters)", name.chars().count())
    } else {
        format!("{head:?}")
    }
}

/// Names of a list of bodies or joints: words (letters, digits, `-` or `_`), unique, not
/// the ground's.
fn check_names<'a>(
    table: &str,
    names: impl Iterator<Item = &'a str>,
    bodies: bool,
) -> Result<(), ModelError> {
    let mut seen: Vec<&str> = Vec::new();
    for (k, name) in names.enumerate() {
        let key = format!("{table}[{k}].name");
        let word = !name.is_empty()
            && name
                .chars()
                .all(|c| c.is_alphanumeric() || c == '-' || c == '_');
        if !word {
            return Err(invalid(
                &key,
                quoted(name),
                "must be a word (letters, digits, - or _): it names keys and output columns",
            ));
        }
        if bodies && name == GROUND {
            return Err(invalid(
                &key,
                quoted(name),
                "\"ground\" is the fixed frame's name in the joints; give the body another",
            ));
        }
        if seen.contains(&name) {
            return Err(invalid(
                &key,
                quoted(name),
                "is given twice: names must be unique",
            ));
        }
        seen.push(name);
    }
    Ok(())
}

/// A body's geometry and mass properties from its keys, `<table>.<name>.<field>`.
fn build_body(table: &str, body: &BodySpec) -> Result<(BodyGeometry, Link), ModelError> {
    let prefix = format!("{table}.{}", body.name);
    let key = |field: &str| format!("{prefix}.{field}");
    match body.kind {
        BodyType::Bar => {
            let needed = |field: &str, value: Option<f64>| {
                value.ok_or_else(|| invalid(&key(field), "(missing)", "a bar needs it"))
            };
            needed("length", body.length)?;
            needed("inertia", body.inertia)?;
            if body.modes > 0 {
                needed("flexural_rigidity", body.flexural_rigidity).map_err(|_| {
                    invalid(
                        &key("flexural_rigidity"),
                        "(missing)",
                        format!("a flexible bar (modes = {}) needs it", body.modes),
                    )
                })?;
            }
            let mut spec = body.as_link();
            if body.flexural_rigidity.is_none() {
                // A rigid bar: the stiffness is not used; any positive value passes.
                spec.flexural_rigidity = 1.0;
            }
            let link = build_link_at(&prefix, &spec)?;
            let geometry = BodyGeometry {
                name: body.name.clone(),
                kind: BodyKind::Bar {
                    length: link.length,
                },
            };
            Ok((geometry, link))
        }
        BodyType::Block => {
            for (field, given) in [
                ("length", body.length.is_some()),
                ("inertia", body.inertia.is_some()),
                ("flexural_rigidity", body.flexural_rigidity.is_some()),
                ("modal_damping", body.modal_damping.is_some()),
                ("modes", body.modes > 0),
            ] {
                if given {
                    return Err(invalid(
                        &key(field),
                        "(set)",
                        "a block is a rigid point mass at its pin: it has no such key",
                    ));
                }
            }
            let mass = checked(&key("mass"), body.mass)?;
            let geometry = BodyGeometry {
                name: body.name.clone(),
                kind: BodyKind::Block,
            };
            Ok((geometry, Link::block(mass)))
        }
    }
}

fn joint_names(joints: &[JointGeometry]) -> String {
    joints
        .iter()
        .map(|j| j.name.as_str())
        .collect::<Vec<_>>()
        .join(", ")
}

/// What a joint's anchors refer to: the bodies' names and links, and whether the joints'
/// fields are keys (a custom mechanism's) or derived from checked keys (a template's).
struct Sides<'a> {
    names: &'a [&'a str],
    links: &'a [Link],
    given: bool,
}

impl Sides<'_> {
    /// A coordinate of a joint's point or guide: finite and within [`MAX_COORDINATE`]
    /// (a key's; a template's derived coordinate as it is).
    fn coordinate(&self, key: &str, v: f64) -> Result<f64, ModelError> {
        if !self.given {
            return Ok(v);
        }
        check(key, v, v.abs() <= MAX_COORDINATE, "must be within ±1e6 m")
    }

    /// A number checked by its key's rule (a template's derived number as it is).
    fn checked(&self, key: &str, v: f64) -> Result<f64, ModelError> {
        if self.given {
            checked(key, v)
        } else {
            Ok(v)
        }
    }
}

/// One anchor: a named body's point, or the ground's.
fn anchor(key: &str, spec: &AnchorSpec, sides: &Sides<'_>) -> Result<Anchor, ModelError> {
    let Sides { names, links, .. } = *sides;
    let x = sides.coordinate(&format!("{key}.point"), spec.point[0])?;
    let y = sides.coordinate(&format!("{key}.point"), spec.point[1])?;
    let point = Vector2::new(x, y);
    if spec.body == GROUND {
        return Ok(Anchor::Ground(point));
    }
    let body = names.iter().position(|n| *n == spec.body).ok_or_else(|| {
        invalid(
            &format!("{key}.body"),
            format!("{:?}", spec.body),
            format!(
                "names no body (the bodies: {}, or \"ground\")",
                names.join(", ")
            ),
        )
    })?;
    let link = &links[body];
    if link.modes() > 0 {
        // The pinned–pinned modes vanish at the chord's ends only: a joint anywhere
        // else would move with the deflection, which the loop equations do not see.
        let at_end =
            |s: f64| (x - s).abs() <= 1e-12 * link.length && y.abs() <= 1e-12 * link.length;
        if !at_end(0.0) && !at_end(link.length) {
            return Err(invalid(
                &format!("{key}.point"),
                format!("[{}, {}]", show(x), show(y)),
                format!(
                    "is not an end of the flexible bar {} ([0, 0] or [{}, 0]): its pinned–pinned modes vanish only there; join it at an end or make it rigid (modes = 0)",
                    spec.body,
                    show(link.length)
                ),
            ));
        }
    }
    Ok(Anchor::Body { body, point })
}

/// A joint's connection from its keys.
fn build_joint_geometry(
    joint: &JointDescription,
    sides: &Sides<'_>,
) -> Result<JointGeometry, ModelError> {
    let names = sides.names;
    let prefix = format!("joints.{}", joint.name);
    let key = |field: &str| format!("{prefix}.{field}");
    let not_for = |field: &str, given: bool, kind: &str| {
        if given {
            Err(invalid(
                &key(field),
                "(set)",
                format!("is not a key of a {kind} joint"),
            ))
        } else {
            Ok(())
        }
    };
    let connection = match joint.kind {
        JointType::Revolute => {
            not_for("body", joint.body.is_some(), "revolute")?;
            not_for("origin", joint.origin.is_some(), "revolute")?;
            not_for("angle", joint.angle.is_some(), "revolute")?;
            not_for("offset", joint.offset.is_some(), "revolute")?;
            let side = |field: &str, spec: &Option<AnchorSpec>| {
                match spec {
                Some(a) => anchor(&key(field), a, sides),
                None => Err(invalid(
                    &key(field),
                    "(missing)",
                    "a revolute joint needs its journal and its bearing: { body = \"name\" or \"ground\", point = [x, y] }",
                )),
            }
            };
            Connection::Revolute {
                journal: side("journal", &joint.journal)?,
                bearing: side("bearing", &joint.bearing)?,
            }
        }
        JointType::Prismatic => {
            not_for("journal", joint.journal.is_some(), "prismatic")?;
            not_for("bearing", joint.bearing.is_some(), "prismatic")?;
            let name = joint.body.as_ref().ok_or_else(|| {
                invalid(
                    &key("body"),
                    "(missing)",
                    "a prismatic joint guides a block: name it",
                )
            })?;
            let body = names.iter().position(|n| n == name).ok_or_else(|| {
                invalid(
                    &key("body"),
                    format!("{name:?}"),
                    format!("names no body (the bodies: {})", names.join(", ")),
                )
            })?;
            let origin = joint.origin.ok_or_else(|| {
                invalid(
                    &key("origin"),
                    "(missing)",
                    "a prismatic joint needs a point of its guide line, [x, y] m",
                )
            })?;
            let angle = joint.angle.unwrap_or(0.0);
            Connection::Prismatic {
                body,
                origin: Vector2::new(
                    sides.coordinate(&key("origin"), origin[0])?,
                    sides.coordinate(&key("origin"), origin[1])?,
                ),
                angle: sides.checked(&key("angle"), angle)?,
                offset: sides.checked(&key("offset"), joint.offset.unwrap_or(0.0))?,
            }
        }
    };
    Ok(JointGeometry {
        name: joint.name.clone(),
        connection,
    })
}

/// The dependent coordinates' start from the bodies' `start` keys (each body placed by a
/// dependent coordinate needs one; the driven body's angle is `drive.initial_angle`);
/// `given`: whether they are keys (a template's are its closed-form assembly).
fn starts(topology: &Topology, bodies: &[BodySpec], given: bool) -> Result<Vec<f64>, ModelError> {
    let mut start = vec![0.0; topology.dependent()];
    for node in &topology.tree {
        let body = &bodies[node.body];
        let key = format!("bodies.{}.start", body.name);
        match (node.coordinate, body.start) {
            (TreeCoordinate::Driven, Some(v)) => {
                return Err(invalid(
                    &key,
                    show(v),
                    "is the driven body's: its angle is drive.initial_angle",
                ))
            }
            (TreeCoordinate::Driven, None) => {}
            (TreeCoordinate::Dependent(_), None) => {
                return Err(invalid(
                    &key,
                    "(missing)",
                    "the body's angle (a bar, rad) or guide coordinate (a block, m) at t = 0, roughly: Newton's method on the loop equations starts there and so picks the assembly branch",
                ))
            }
            (TreeCoordinate::Dependent(k), Some(v)) => {
                start[k] = if given { checked(&key, v)? } else { v };
            }
        }
    }
    Ok(start)
}

/// The loops close at every crank angle (joints centred): Newton's method followed from
/// the start, on its branch, at each of the `angles` in turn.
pub(crate) fn check_custom_assembly(
    mechanism: &Mechanism,
    angles: impl Iterator<Item = f64>,
) -> Result<(), crate::kinematics::KinematicsError> {
    let topology = &mechanism.topology;
    let joints = topology.joints.len();
    let mut angles = angles.peekable();
    let first = angles.peek().copied().unwrap_or(0.0);
    let mut linkage = Linkage::new(
        topology.clone(),
        &vec![0; joints],
        mechanism.start.clone(),
        first,
    );
    let centred = vec![Eccentricity::default(); joints];
    for theta in angles {
        linkage.solve_into(theta, &centred, &[0.0])?;
    }
    Ok(())
}
