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

use linkdyn::scenario::{JointKind, JointSpec, Scenario, LINK_NAMES};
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

/// The clearance joint's journal, for the inset: its centre relative to the bearing's,
/// in units of the clearance, and the contact force on it.
#[derive(Clone, Debug, PartialEq)]
pub struct Clearance {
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
    pub clearance: Option<Clearance>,
    pub plots: Vec<Plot>,
    /// Deflection magnification: the largest deflection drawn as 5 % of the mechanism's
    /// size (1 when nothing bends).
    pub magnification: f64,
}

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

/// `ε = B − A` at every sample: 0 for the ideal joint, `c e(α2)` for the clearance link,
/// `(ex, ey)` for the contact.
fn eccentricity<V: AsRef<[f64]>>(
    c: &Columns<'_, V>,
    joint: &JointSpec,
    samples: usize,
) -> Result<(Vec<f64>, Vec<f64>), SceneError> {
    Ok(match joint.model {
        JointKind::Ideal => (vec![0.0; samples], vec![0.0; samples]),
        JointKind::ClearanceLink => c
            .get("alpha2")?
            .iter()
            .map(|a| (joint.clearance * a.cos(), joint.clearance * a.sin()))
            .unzip(),
        JointKind::Contact => (c.get("ex")?.to_vec(), c.get("ey")?.to_vec()),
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

/// The plots of current, torque and (where the run has it) contact force.
fn plots<V: AsRef<[f64]>>(c: &Columns<'_, V>, keep: &[usize]) -> Result<Vec<Plot>, SceneError> {
    let mut plots = Vec::new();
    for (name, unit) in [("current", "A"), ("torque", "N m"), ("contact_force", "N")] {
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

/// The scene of a four-bar run (the only mechanism linkdyn builds today) from its columns
/// (owned or borrowed) and scenario, with at most `max_frames` frames.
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
    let (ex, ey) = eccentricity(&c, joint, t.len())?;
    let ground = |name: &str, x: f64, y: f64| Joint {
        name: name.into(),
        ground: true,
        x: vec![x; keep.len()],
        y: vec![y; keep.len()],
    };
    let moving = |name: &str, at: &dyn Fn(usize) -> (f64, f64)| {
        let (x, y) = keep.iter().map(|&k| at(k)).unzip();
        Joint {
            name: name.into(),
            ground: false,
            x,
            y,
        }
    };
    let a = |k: usize| (l2 * theta2[k].cos(), l2 * theta2[k].sin());
    let b = |k: usize| (a(k).0 + ex[k], a(k).1 + ey[k]);
    let (sin1, cos1) = m.ground_angle.sin_cos();
    let mut joints = vec![
        ground("O2", 0.0, 0.0),
        ground("O4", m.ground_length * cos1, m.ground_length * sin1),
        moving("A", &a),
    ];
    // The ideal joint has no B apart from A.
    let b_index = if joint.model == JointKind::Ideal {
        2
    } else {
        joints.push(moving("B", &b));
        3
    };
    joints.push(moving("C", &|k| {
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
    let clearance = match joint.model {
        JointKind::Ideal => None,
        model => Some(Clearance {
            joint: b_index,
            model: match model {
                JointKind::Contact => "contact".into(),
                _ => "clearance-link".into(),
            },
            clearance: joint.clearance,
            // The journal (on the crank, at A) relative to the bearing (B): −ε.
            x: keep.iter().map(|&k| -ex[k] / joint.clearance).collect(),
            y: keep.iter().map(|&k| -ey[k] / joint.clearance).collect(),
            force: if model == JointKind::Contact {
                let f = c.get("contact_force")?;
                keep.iter().map(|&k| f[k]).collect()
            } else {
                Vec::new()
            },
        }),
    };
    Ok(Scene {
        title: title(scenario, t.last().copied().unwrap_or(0.0)),
        t: keep.iter().map(|&k| t[k]).collect(),
        plots: plots(&c, &keep)?,
        samples: keep,
        joints,
        bodies,
        clearance,
        magnification: if largest > 0.0 {
            0.05 * size / largest
        } else {
            1.0
        },
    })
}

/// "four-bar, contact joint (c = 0.2 mm), coupler EI = 2.37e3 N m², crank and rocker
/// rigid, 2 s".
fn title(scenario: &Scenario, duration: f64) -> String {
    let links = &scenario.links;
    let joint = &scenario.joint;
    let joint = match joint.model {
        JointKind::Ideal => "ideal joint".to_string(),
        JointKind::ClearanceLink => {
            format!("clearance-link joint (c = {} mm)", joint.clearance * 1e3)
        }
        JointKind::Contact => format!("contact joint (c = {} mm)", joint.clearance * 1e3),
    };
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
    format!("four-bar, {joint}, {}, {duration} s", stiffness.join(", "))
}
