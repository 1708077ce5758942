#![allow(missing_docs, clippy::all)]
//! What the viewer draws, as plain data: joints with a position per frame, bodies between
//! two joints with their modal deflection, the clearance joint's journal, and the plots.
//!
//! The page knows nothing of four-bars: it draws joints and bodies. This module is the one
//! place that maps a run's outputs onto them, from the run's own columns and scenario:
//!
//! ```text
//! O2 = 0,  O4 = L1 e(θ1),  A = L2 e(θ2),  B = A + ε,  C = B + L3 e(θ3)  (= O4 + L4 e(θ4))
//! ```
//!
//! with `ε = (ex, ey)` for the contact joint, `c e(α2)` for the clearance link and 0 for
//! the ideal joint; a flexible link bends by `w(ξ) = Σ_i q_i sin(iπξ)` along the normal of
//! its chord, `ξ ∈ [0, 1]` from its first joint to its second.

use linkdyn::scenario::{
    AnchorSpec, BodyType, JointKind, JointSpec, JointType, MechanismType, Scenario, LINK_NAMES,
};

// TEMPORARY copy of the old builders, for the comparison test.
use crate::scene::{Body, Clearance, Joint, Plot, Scene, SceneError, NODES};

/// A run's columns by name.
struct Columns<'a, V>(&'a [(String, V)]);

impl<V: AsRef<[f64]>> Columns<'_, V> {
    fn get(&self, name: &str) -> Result<&[f64], SceneError> {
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

/// The scene of a run of any built-in mechanism, from its columns (owned or borrowed) and
/// scenario, with at most `max_frames` frames.
pub fn of_run<V: AsRef<[f64]>>(
    columns: &[(String, V)],
    scenario: &Scenario,
    max_frames: usize,
) -> Result<Scene, SceneError> {
    let model = check_run(columns, scenario)?;
    match scenario.mechanism.kind {
        MechanismType::FourBar => four_bar(columns, scenario, max_frames),
        MechanismType::SliderCrank => slider_crank(columns, scenario, max_frames),
        MechanismType::Custom => custom(columns, scenario, &model, max_frames),
    }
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

/// A moving joint at the frames `keep`.
fn moving(name: &str, keep: &[usize], at: &dyn Fn(usize) -> (f64, f64)) -> Joint {
    let (x, y) = keep.iter().map(|&k| at(k)).unzip();
    Joint {
        name: name.into(),
        ground: false,
        x,
        y,
    }
}

/// The insets of the clearance joints: `joint.*`'s (named `name`, drawn as joint `index`,
/// eccentricity `ecc`), then each `[clearances.<joint>]` table's, at the drawn joint of its
/// name.
fn insets<V: AsRef<[f64]>>(
    c: &Columns<'_, V>,
    scenario: &Scenario,
    (name, index, ecc): (&str, usize, (&[f64], &[f64])),
    joints: &[Joint],
    keep: &[usize],
) -> Result<Vec<Clearance>, SceneError> {
    let first = (name, &scenario.joint, index);
    let mut out: Vec<Clearance> = inset(c, first, ecc, &LawColumns::of(None), keep)?
        .into_iter()
        .collect();
    let samples = c.get("t")?.len();
    for (name, joint) in &scenario.clearances {
        let names = LawColumns::of(Some(name));
        let (ex, ey) = eccentricity(c, joint, samples, &names)?;
        let index = joints.iter().position(|j| j.name == *name).unwrap_or(0);
        out.extend(inset(c, (name, joint, index), (&ex, &ey), &names, keep)?);
    }
    Ok(out)
}

/// The clearance inset of joint `name`, drawn as joint `index`.
fn inset<V: AsRef<[f64]>>(
    c: &Columns<'_, V>,
    (name, joint, index): (&str, &JointSpec, usize),
    (ex, ey): (&[f64], &[f64]),
    names: &LawColumns,
    keep: &[usize],
) -> Result<Option<Clearance>, SceneError> {
    Ok(match joint.model {
        JointKind::Ideal => None,
        model => Some(Clearance {
            name: name.to_string(),
            joint: index,
            model: match model {
                JointKind::Contact => "contact".into(),
                _ => "clearance-link".into(),
            },
            clearance: joint.clearance,
            // The journal relative to the bearing: −ε.
            x: keep.iter().map(|&k| -ex[k] / joint.clearance).collect(),
            y: keep.iter().map(|&k| -ey[k] / joint.clearance).collect(),
            force: if model == JointKind::Contact {
                let f = c.get(&names.force)?;
                keep.iter().map(|&k| f[k]).collect()
            } else {
                Vec::new()
            },
        }),
    })
}

/// The scene of a slider-crank run: the crank O → A, the rod from its bearing at A (A + ε
/// with the clearance there) to its pin B, the slider block at its bearing S on the guide
/// (S = B + ε with the clearance at B, the default), drawn as a short bar along the guide,
/// and the guide itself.
pub fn slider_crank<V: AsRef<[f64]>>(
    columns: &[(String, V)],
    scenario: &Scenario,
    max_frames: usize,
) -> Result<Scene, SceneError> {
    let c = Columns(columns);
    let t = c.get("t")?;
    let keep = frames(t.len(), max_frames.max(2));
    let (m, links, joint) = (&scenario.mechanism, &scenario.links, &scenario.joint);
    let rod = links
        .rod
        .as_ref()
        .ok_or_else(|| SceneError("the slider-crank scenario has no links.rod".into()))?;
    let (l2, l3) = (links.crank.length, rod.length);
    let (theta2, theta3) = (c.get("theta2")?, c.get("theta3")?);
    let slide = c.get("slider_position")?;
    let (ex, ey) = eccentricity(&c, joint, t.len(), &LawColumns::of(None))?;
    let at_a = joint.at.as_deref() == Some("A");
    let guide = m.guide_angle.unwrap_or(0.0);
    let offset = m.offset.unwrap_or(0.0);
    let (sg, cg) = guide.sin_cos();
    let a = |k: usize| (l2 * theta2[k].cos(), l2 * theta2[k].sin());
    let eps_a = |k: usize| if at_a { (ex[k], ey[k]) } else { (0.0, 0.0) };
    let start = |k: usize| (a(k).0 + eps_a(k).0, a(k).1 + eps_a(k).1);
    let b = |k: usize| {
        let s = start(k);
        (s.0 + l3 * theta3[k].cos(), s.1 + l3 * theta3[k].sin())
    };
    let pin = |k: usize| (slide[k] * cg - offset * sg, slide[k] * sg + offset * cg);
    let block = 0.3 * l2;
    let n = keep.len();
    let reach = (l2 + l3) * 1.1;
    let mut joints = vec![fixed("O", (0.0, 0.0), n), moving("A", &keep, &a)];
    let rod_start = if at_a && joint.model != JointKind::Ideal {
        joints.push(moving("A'", &keep, &start));
        joints.len() - 1
    } else {
        1
    };
    joints.push(moving("B", &keep, &b));
    let b_index = joints.len() - 1;
    let slider_index = if !at_a && joint.model != JointKind::Ideal {
        joints.push(moving("S", &keep, &pin));
        joints.len() - 1
    } else {
        b_index
    };
    joints.push(moving("S'", &keep, &|k| {
        let p = pin(k);
        (p.0 + block * cg, p.1 + block * sg)
    }));
    let front = joints.len() - 1;
    let line = |s: f64| (s * cg - offset * sg, s * sg + offset * cg);
    joints.push(fixed("G", line(l3 - l2 - block), n));
    joints.push(fixed("G'", line(reach), n));
    let g = joints.len() - 2;
    let mut bodies = vec![
        body(&c, "crank", (0, 1), &keep)?,
        body(&c, "rod", (rod_start, b_index), &keep)?,
        body(&c, "slider", (slider_index, front), &keep)?,
        body(&c, "guide", (g, g + 1), &keep)?,
    ];
    bodies.retain(|b| b.from != b.to);
    let largest = largest_deflection(&bodies, keep.len());
    let size = l2.max(l3);
    let clearance_joint = if at_a { rod_start } else { slider_index };
    let name = if at_a { "A" } else { "B" };
    let first = (name, clearance_joint, (&ex[..], &ey[..]));
    let clearances = insets(&c, scenario, first, &joints, &keep)?;
    let describe = |name: &str, l: &linkdyn::scenario::LinkSpec| {
        if l.modes == 0 {
            format!("{name} rigid")
        } else {
            format!("{name} EI = {:e} N m²", l.flexural_rigidity)
        }
    };
    let duration = t.last().copied().unwrap_or(0.0);
    Ok(Scene {
        title: format!(
            "slider-crank, {}{}, {}, {}, {duration} s",
            joint_words(joint, if at_a { "A" } else { "B" }),
            other_joints(scenario),
            describe("crank", &links.crank),
            describe("rod", rod)
        ),
        t: keep.iter().map(|&k| t[k]).collect(),
        plots: plots(&c, &keep)?,
        samples: keep,
        joints,
        bodies,
        clearances,
        magnification: magnification(size, largest),
    })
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

/// The scene of a four-bar run from its columns (owned or borrowed) and scenario, with
/// at most `max_frames` frames.
pub fn four_bar<V: AsRef<[f64]>>(
    columns: &[(String, V)],
    scenario: &Scenario,
    max_frames: usize,
) -> Result<Scene, SceneError> {
    let c = Columns(columns);
    let t = c.get("t")?;
    let keep = frames(t.len(), max_frames.max(2));
    let (m, links, joint) = (&scenario.mechanism, &scenario.links, &scenario.joint);
    let (l2, l3) = (links.crank.length, links.coupler.length);
    let (theta2, theta3) = (c.get("theta2")?, c.get("theta3")?);
    let (ex, ey) = eccentricity(&c, joint, t.len(), &LawColumns::of(None))?;
    let a = |k: usize| (l2 * theta2[k].cos(), l2 * theta2[k].sin());
    let b = |k: usize| (a(k).0 + ex[k], a(k).1 + ey[k]);
    let (sin1, cos1) = m.ground_angle.sin_cos();
    let n = keep.len();
    let mut joints = vec![
        fixed("O2", (0.0, 0.0), n),
        fixed("O4", (m.ground_length * cos1, m.ground_length * sin1), n),
        moving("A", &keep, &a),
    ];
    // The ideal joint has no B apart from A.
    if joint.at.as_deref().is_some_and(|at| at != "A") {
        return Err(SceneError(format!(
            "the viewer draws the four-bar's clearance at A only (this run has it at {})",
            joint.at.as_deref().unwrap_or("A")
        )));
    }
    let b_index = if joint.model == JointKind::Ideal {
        2
    } else {
        joints.push(moving("B", &keep, &b));
        3
    };
    joints.push(moving("C", &keep, &|k| {
        (b(k).0 + l3 * theta3[k].cos(), b(k).1 + l3 * theta3[k].sin())
    }));
    let c_index = joints.len() - 1;
    let ends = [(0, 2), (b_index, c_index), (1, c_index)];
    let bodies = LINK_NAMES
        .iter()
        .zip(ends)
        .map(|(name, ends)| body(&c, name, ends, &keep))
        .collect::<Result<Vec<_>, _>>()?;
    let largest = largest_deflection(&bodies, keep.len());
    let size = m.ground_length.max(l2).max(l3).max(links.rocker.length);
    let first = ("A", b_index, (&ex[..], &ey[..]));
    let clearances = insets(&c, scenario, first, &joints, &keep)?;
    Ok(Scene {
        title: title(scenario, t.last().copied().unwrap_or(0.0)),
        t: keep.iter().map(|&k| t[k]).collect(),
        plots: plots(&c, &keep)?,
        samples: keep,
        joints,
        bodies,
        clearances,
        magnification: magnification(size, largest),
    })
}

/// "four-bar, contact joint A (c = 0.2 mm), crank rigid, coupler EI = 2.37e3 N m², rocker
/// rigid, 2 s".
fn title(scenario: &Scenario, duration: f64) -> String {
    let links = &scenario.links;
    let joint = joint_words(&scenario.joint, "A");
    let stiffness: Vec<String> = [&links.crank, &links.coupler, &links.rocker]
        .iter()
        .zip(LINK_NAMES)
        .map(|(l, name)| {
            if l.modes == 0 {
                format!("{name} rigid")
            } else {
                format!("{name} EI = {:e} N m²", l.flexural_rigidity)
            }
        })
        .collect();
    format!(
        "four-bar, {joint}{}, {}, {duration} s",
        other_joints(scenario),
        stiffness.join(", ")
    )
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

/// The scene of a custom mechanism's run, from its joint columns `<joint>_x`, `<joint>_y`
/// (each revolute joint's pin, each prismatic joint's block): a joint with a ground side is
/// fixed; the clearance joint's bearing is drawn apart from its pin (at pin + ε); each bar
/// is its chord from its joint at `[0, 0]` to its joint at `[L, 0]` (bent by its modes),
/// and a bar with more joints (a ternary link) adds a rigid edge to each of them from its
/// first one; a block is drawn at its pin, with its guide line.
pub fn custom<V: AsRef<[f64]>>(
    columns: &[(String, V)],
    scenario: &Scenario,
    model: &linkdyn::model::Model,
    max_frames: usize,
) -> Result<Scene, SceneError> {
    let c = Columns(columns);
    let t = c.get("t")?;
    let keep = frames(t.len(), max_frames.max(2));
    let joint = &scenario.joint;
    let (ex, ey) = eccentricity(&c, joint, t.len(), &LawColumns::of(None))?;
    // The joint the joint keys model, as the model resolves it (its default included).
    let at = model.mechanism.topology.joints[model.joint_at()]
        .name
        .clone();
    let mut joints = Vec::new();
    // Per joint: where its journal side and its bearing side are drawn.
    let mut sides = Vec::new();
    for j in &scenario.joints {
        let (x, y) = (
            c.get(&format!("{}_x", j.name))?,
            c.get(&format!("{}_y", j.name))?,
        );
        let ground = j.kind == JointType::Revolute
            && [&j.journal, &j.bearing]
                .iter()
                .any(|a| a.as_ref().is_some_and(|a| a.body == "ground"));
        let pin = |k: usize| (x[k], y[k]);
        joints.push(if ground {
            fixed(&j.name, pin(keep[0]), keep.len())
        } else {
            moving(&j.name, &keep, &pin)
        });
        let journal = joints.len() - 1;
        let bearing = if j.name == at && joint.model != JointKind::Ideal {
            joints.push(moving(&format!("{}'", j.name), &keep, &|k| {
                (x[k] + ex[k], y[k] + ey[k])
            }));
            joints.len() - 1
        } else {
            journal
        };
        sides.push((journal, bearing));
    }
    let mut bodies = Vec::new();
    let mut size: f64 = 0.0;
    for b in &scenario.bodies {
        // The drawn joints on this body, with their points in its frame.
        let on = |a: &Option<AnchorSpec>| a.as_ref().is_some_and(|a| a.body == b.name);
        let mut points: Vec<(usize, [f64; 2])> = Vec::new();
        for (j, &(journal, bearing)) in scenario.joints.iter().zip(&sides) {
            if on(&j.journal) {
                points.push((journal, j.journal.as_ref().map_or([0.0; 2], |a| a.point)));
            } else if on(&j.bearing) {
                points.push((bearing, j.bearing.as_ref().map_or([0.0; 2], |a| a.point)));
            } else if j.kind == JointType::Prismatic && j.body.as_deref() == Some(&b.name) {
                points.push((journal, [0.0; 2]));
            }
        }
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
            bodies.push(body(&c, &b.name, (from, to), &keep)?);
        }
        if let Some(first) = first {
            for &(k, _) in &points {
                if k != first && chord.is_none_or(|(_, to)| k != to) {
                    bodies.push(body(&c, &format!("{}'", b.name), (first, k), &keep)?);
                }
            }
        }
    }
    for j in scenario
        .joints
        .iter()
        .filter(|j| j.kind == JointType::Prismatic)
    {
        let origin = j.origin.unwrap_or([0.0; 2]);
        let (s, co) = j.angle.unwrap_or(0.0).sin_cos();
        let e = j.offset.unwrap_or(0.0);
        let reach = 2.0 * size.max(1e-3);
        let line = |d: f64| (origin[0] + d * co - e * s, origin[1] + d * s + e * co);
        joints.push(fixed(&format!("{}-", j.name), line(-reach), keep.len()));
        joints.push(fixed(&format!("{}+", j.name), line(reach), keep.len()));
        let g = joints.len() - 2;
        bodies.push(body(&c, &format!("{} guide", j.name), (g, g + 1), &keep)?);
    }
    bodies.retain(|b| b.from != b.to);
    let largest = largest_deflection(&bodies, keep.len());
    let clearance_joint = scenario
        .joints
        .iter()
        .position(|j| j.name == at)
        .map_or(0, |k| sides[k].1);
    let first = (at.as_str(), clearance_joint, (&ex[..], &ey[..]));
    let clearances = insets(&c, scenario, first, &joints, &keep)?;
    let flexible: Vec<String> = scenario
        .bodies
        .iter()
        .filter(|b| b.modes > 0)
        .map(|b| {
            format!(
                "{} EI = {:e} N m²",
                b.name,
                b.flexural_rigidity.unwrap_or(0.0)
            )
        })
        .collect();
    let duration = t.last().copied().unwrap_or(0.0);
    Ok(Scene {
        title: format!(
            "custom mechanism ({} bodies), {}{}, {}, {duration} s",
            scenario.bodies.len(),
            joint_words(joint, &at),
            other_joints(scenario),
            if flexible.is_empty() {
                "rigid bodies".to_string()
            } else {
                flexible.join(", ")
            }
        ),
        t: keep.iter().map(|&k| t[k]).collect(),
        plots: plots(&c, &keep)?,
        samples: keep,
        joints,
        bodies,
        clearances,
        magnification: magnification(size, largest),
    })
}
