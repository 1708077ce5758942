//! The closed-form fast path of the loop closure: a loop of two dependent bodies placed by
//! points that do not move with it (an RRR or an RRP dyad), solved exactly.

use super::{
    perp, rotate, tree_anchor, BodyFrame, Eccentricity, KinematicsError, Linkage, MAX_KINEMATIC,
};
use crate::closure::check_reach;
use crate::link::frame;
use crate::mechanism::{Anchor, BodyKind, Connection, Topology, TreeCoordinate};
use nalgebra::{Vector2, Vector3};

/// The closed form of a mechanism with one loop whose two dependent bodies are placed by
/// points that do not move with the loop: two bars (an RRR dyad, the four-bar's coupler
/// and rocker: two circles intersect) or a bar and a block (an RRP dyad, the
/// slider-crank's rod and slider: a circle meets the guide line). Exact to round-off and
/// independent of the last solution.
#[derive(Clone, Copy, Debug)]
pub(super) struct Dyad {
    /// The journal side and the bearing side of the loop joint.
    pub(super) sides: [DyadSide; 2],
    /// The loop joint.
    pub(super) joint: usize,
    /// The branch: +1 or −1 (0 before the start is known).
    pub(super) side: f64,
}

/// One body of a [`Dyad`].
#[derive(Clone, Copy, Debug)]
pub(super) struct DyadSide {
    pub(super) body: usize,
    /// The joint that places it, and its own point there (body frame).
    tree_joint: usize,
    tree_point: Vector2<f64>,
    /// Its point at the loop joint (body frame).
    loop_point: Vector2<f64>,
    /// `loop_point − tree_point`, its length and direction `(cos α, sin α)`.
    arm: Vector2<f64>,
    reach: f64,
    direction: Vector2<f64>,
    /// A block (on its guide) rather than a bar.
    block: bool,
    /// A bar's pivot: the other side of its tree joint (the ground or the crank), and the
    /// sign of the tree joint's eccentricity from that side to the bar's.
    pivot: Anchor,
    pivot_sign: f64,
}

/// `R(−α) v` for the direction `(cos α, sin α)`.
fn unrotate(direction: Vector2<f64>, v: Vector2<f64>) -> Vector2<f64> {
    Vector2::new(
        direction.x * v.x + direction.y * v.y,
        -direction.y * v.x + direction.x * v.y,
    )
}

impl Dyad {
    /// The dyad of a single-loop topology, if it is one.
    pub(super) fn find(topology: &Topology) -> Option<Dyad> {
        let [joint] = topology.loops[..] else {
            return None;
        };
        let Connection::Revolute { journal, bearing } = topology.joints[joint].connection else {
            return None;
        };
        let side = |anchor: Anchor| -> Option<DyadSide> {
            let Anchor::Body { body, point } = anchor else {
                return None;
            };
            let node = *topology.tree.iter().find(|n| n.body == body)?;
            let TreeCoordinate::Dependent(_) = node.coordinate else {
                return None;
            };
            let block = topology.bodies[body].kind == BodyKind::Block;
            let (mut pivot, mut pivot_sign) = (Anchor::Ground(Vector2::zeros()), 0.0);
            let tree_point = match topology.joints[node.joint].connection {
                Connection::Prismatic { .. } => Vector2::zeros(),
                Connection::Revolute { journal, bearing } => {
                    let (own, other) = if bearing.body() == Some(body) {
                        (bearing, journal)
                    } else {
                        (journal, bearing)
                    };
                    pivot = other;
                    pivot_sign = if bearing.body() == Some(body) {
                        1.0
                    } else {
                        -1.0
                    };
                    // The tree point must not move with the loop: the ground or the crank.
                    if let Some(p) = other.body() {
                        let parent = topology.tree.iter().find(|n| n.body == p)?;
                        if parent.coordinate != TreeCoordinate::Driven {
                            return None;
                        }
                    }
                    let Anchor::Body { point, .. } = own else {
                        return None;
                    };
                    point
                }
            };
            let arm = point - tree_point;
            let reach = arm.norm();
            Some(DyadSide {
                body,
                tree_joint: node.joint,
                tree_point,
                loop_point: point,
                arm,
                reach,
                direction: if reach > 0.0 {
                    arm / reach
                } else {
                    Vector2::x()
                },
                block,
                pivot,
                pivot_sign,
            })
        };
        let sides = [side(journal)?, side(bearing)?];
        if sides[0].block == sides[1].block && sides[0].block {
            return None;
        }
        if sides.iter().any(|s| !s.block && s.reach == 0.0) {
            return None;
        }
        Some(Dyad {
            sides,
            joint,
            side: 0.0,
        })
    }

    /// World position of a bar's tree point, from the bodies that place it (placed
    /// already).
    fn pivot(linkage: &Linkage, side: &DyadSide, ecc: &[Eccentricity]) -> Vector2<f64> {
        linkage.anchor_point(&side.pivot) + ecc[side.tree_joint].offset * side.pivot_sign
    }

    /// The guide of a block: its axis, normal, origin and offset.
    fn guide(
        linkage: &Linkage,
        side: &DyadSide,
    ) -> (Vector2<f64>, Vector2<f64>, Vector2<f64>, f64) {
        let Connection::Prismatic {
            origin,
            angle,
            offset,
            ..
        } = linkage.topology.joints[side.tree_joint].connection
        else {
            unreachable!("a block rides on a guide")
        };
        let (e, n) = frame(angle);
        (e, n, origin, offset)
    }

    /// Set a bar's frame from its pivot and the world direction of its arm.
    fn place_bar(
        linkage: &mut Linkage,
        side: &DyadSide,
        pivot: Vector2<f64>,
        arm_unit: Vector2<f64>,
    ) {
        let axis = unrotate(side.direction, arm_unit);
        let f = &mut linkage.frames[side.body];
        f.axis = axis;
        f.origin = pivot - rotate(axis, side.tree_point);
    }

    /// Solve for both bodies' frames (the bodies that place them placed already); at the
    /// start (`side = 0`) only report the branch of the present positions.
    pub(super) fn solve(
        &self,
        linkage: &mut Linkage,
        crank_angle: f64,
        ecc: &[Eccentricity],
    ) -> Result<f64, KinematicsError> {
        let eps = ecc[self.joint].offset;
        let [j, b] = &self.sides;
        if !j.block && !b.block {
            // X (the journal's loop point) on the circle about the journal bar's pivot,
            // X + ε on the circle about the bearing bar's pivot.
            let (qj, qb) = (Self::pivot(linkage, j, ecc), Self::pivot(linkage, b, ecc));
            let (r1, r2) = (j.reach, b.reach);
            let to = qb - eps - qj;
            let d = to.norm();
            check_reach(crank_angle, d, (r1 - r2).abs(), r1 + r2)?;
            let u = to / d;
            let a = (r1 * r1 - r2 * r2 + d * d) / (2.0 * d);
            let h = (r1 * r1 - a * a).max(0.0).sqrt();
            if self.side == 0.0 {
                let x = linkage.frames[j.body].point(j.loop_point);
                let rel = x - qj;
                return Ok((to.x * rel.y - to.y * rel.x).signum());
            }
            let x = qj + u * a + perp(u) * (self.side * h);
            Self::place_bar(linkage, j, qj, (x - qj) / r1);
            Self::place_bar(linkage, b, qb, (x + eps - qb) / r2);
            return Ok(self.side);
        }
        // A bar and a block: the bar's loop point, shifted by ±ε, on the block's guide.
        let (bar, block, sign) = if b.block { (j, b, 1.0) } else { (b, j, -1.0) };
        let q = Self::pivot(linkage, bar, ecc);
        let (e, n, origin, offset) = Self::guide(linkage, block);
        // Block loop point: origin + s e + offset n + R_g p_block; bar loop point
        // q + R(θ) arm; the block's minus the bar's is σ ε.
        let fixed = q + eps * sign - origin - rotate(e, block.loop_point);
        let r = bar.reach;
        let w = offset - n.dot(&fixed);
        if w.is_nan() || w.abs() >= r * (1.0 - 1e-9) {
            return Err(KinematicsError::CannotReachGuide {
                crank_angle,
                distance: w.abs(),
                reach: r,
            });
        }
        if self.side == 0.0 {
            let arm = linkage.frames[bar.body].point(bar.loop_point) - q;
            return Ok(e.dot(&arm).signum());
        }
        // The arm's world direction is (cos ψ) e + (sin ψ) n with sin ψ = w / r; the
        // branch is the sign of cos ψ.
        let sin_psi = w / r;
        let cos_psi = self.side * (1.0 - sin_psi * sin_psi).max(0.0).sqrt();
        let arm_unit = e * cos_psi + n * sin_psi;
        Self::place_bar(linkage, bar, q, arm_unit);
        let slide = e.dot(&(fixed + arm_unit * r));
        let f = &mut linkage.frames[block.body];
        f.axis = e;
        f.origin = origin + e * slide + n * offset;
        f.slide[0] = slide;
        Ok(self.side)
    }

    /// The force at the loop joint on its bearing side: the multiplier of the loop
    /// equation, `[c_j c_b]ᵀ λ = (R_j, R_b)`, with `c` the loop equation's columns
    /// (`−v_j`, `v_b`) and `R` each body's residual on its own coordinate less the applied
    /// moment.
    pub(super) fn loop_force(
        &self,
        frames: &[BodyFrame],
        residuals: &[Vector3<f64>],
        moments: &[f64],
    ) -> Vector2<f64> {
        let mut c = [Vector2::zeros(); 2];
        let mut r = [0.0; 2];
        for (i, side) in self.sides.iter().enumerate() {
            let f = &frames[side.body];
            let res = residuals[side.body];
            let force = Vector2::new(res.x, res.y);
            let sign = if i == 0 { -1.0 } else { 1.0 };
            if side.block {
                c[i] = f.axis * sign;
                r[i] = f.axis.dot(&force);
            } else {
                c[i] = perp(rotate(f.axis, side.arm)) * sign;
                let back = perp(rotate(f.axis, side.tree_point));
                r[i] = -back.dot(&force) + res.z - moments[side.body];
            }
        }
        let det = c[0].x * c[1].y - c[0].y * c[1].x;
        Vector2::new(
            (r[0] * c[1].y - r[1] * c[0].y) / det,
            (c[0].x * r[1] - c[1].x * r[0]) / det,
        )
    }

    /// Rates, Jacobians and convective accelerations of the crank and both bodies: the
    /// loop's velocity equation `−v_j w_j + v_b w_b = ε̇ + Q̇_j − Q̇_b` (w a bar's rate or a
    /// block's slide rate, v its point's velocity per unit w, Q a body's tree point), a
    /// 2 × 2 system solved by Cramer's rule for each kinematic coordinate and for the
    /// velocity products.
    pub(super) fn rates(&self, linkage: &mut Linkage, ecc: &[Eccentricity], z_rates: &[f64]) {
        let nz = linkage.nz;
        let n_rates = z_rates.len().min(nz);
        let omega = z_rates.first().copied().unwrap_or(0.0);
        let crank = linkage.topology.tree[0].body;
        let crank_tree = tree_anchor(&linkage.topology, linkage.topology.tree[0].joint, crank);
        // The crank: origin G − R s_c turning about the ground pivot.
        let (c_axis, c_origin) = (linkage.frames[crank].axis, linkage.frames[crank].origin);
        let _ = c_origin;
        {
            let f = &mut linkage.frames[crank];
            let arm = rotate(c_axis, crank_tree);
            for k in 0..nz {
                f.jacobian[k] = Vector3::zeros();
            }
            f.jacobian[0] = Vector3::new(arm.y, -arm.x, 1.0);
            f.rate = omega;
            f.origin_velocity = Vector2::new(arm.y, -arm.x) * omega;
            let conv = arm * (omega * omega);
            f.convective = Vector3::new(conv.x, conv.y, 0.0);
        }
        // Each side's tree point Q: its columns on ż and its convective acceleration.
        // As plain pairs: zeroed in place (an array of vectors is copied from a template).
        let mut dq = [[[0.0; 2]; MAX_KINEMATIC]; 2];
        let at = |dq: &[[[f64; 2]; MAX_KINEMATIC]; 2], i: usize, k: usize| Vector2::from(dq[i][k]);
        let mut q_conv = [Vector2::zeros(); 2];
        let mut v = [Vector2::zeros(); 2];
        let mut v_conv = [Vector2::zeros(); 2];
        for (i, side) in self.sides.iter().enumerate() {
            let f = &linkage.frames[side.body];
            if side.block {
                v[i] = f.axis;
                continue;
            }
            let reach = rotate(f.axis, side.arm);
            v[i] = perp(reach);
            v_conv[i] = reach;
            let sign = side.pivot_sign;
            if let Anchor::Body { point, .. } = side.pivot {
                // A point of the crank: perp(R_c (p − s_c)) per unit θ̇2.
                let r = rotate(c_axis, point - crank_tree);
                dq[i][0] = perp(r).into();
                q_conv[i] = -r * (omega * omega);
            }
            let (start, count) = linkage.joint_coordinates[side.tree_joint];
            let e = &ecc[side.tree_joint];
            for c in 0..count {
                dq[i][start + c] = (at(&dq, i, start + c) + e.jacobian[c] * sign).into();
            }
            q_conv[i] += e.convective * sign;
        }
        let [cj, cb] = [-v[0], v[1]];
        let det = cj.x * cb.y - cb.x * cj.y;
        let solve = |r: Vector2<f64>| -> (f64, f64) {
            (
                (r.x * cb.y - cb.x * r.y) / det,
                (cj.x * r.y - r.x * cj.y) / det,
            )
        };
        let (start, count) = linkage.joint_coordinates[self.joint];
        let loop_ecc = &ecc[self.joint];
        let mut w = [[0.0; MAX_KINEMATIC]; 2];
        let mut rate = [0.0; 2];
        for k in 0..nz {
            let mut r = at(&dq, 0, k) - at(&dq, 1, k);
            if k >= start && k < start + count {
                r += loop_ecc.jacobian[k - start];
            }
            let (a, b) = solve(r);
            w[0][k] = a;
            w[1][k] = b;
            if k < n_rates {
                rate[0] += a * z_rates[k];
                rate[1] += b * z_rates[k];
            }
        }
        // Velocity products: ε^c + (Q̈_j^c − w_j² R_j a_j) − (Q̈_b^c − w_b² R_b a_b).
        let r = loop_ecc.convective + (q_conv[0] - v_conv[0] * (rate[0] * rate[0]))
            - (q_conv[1] - v_conv[1] * (rate[1] * rate[1]));
        let (wc0, wc1) = solve(r);
        let w_conv = [wc0, wc1];
        for (i, side) in self.sides.iter().enumerate() {
            let f = &mut linkage.frames[side.body];
            if side.block {
                let e = f.axis;
                let mut velocity = Vector2::zeros();
                for k in 0..nz {
                    f.jacobian[k] = Vector3::new(e.x * w[i][k], e.y * w[i][k], 0.0);
                    if k < n_rates {
                        velocity += e * (w[i][k] * z_rates[k]);
                    }
                }
                f.origin_velocity = velocity;
                f.rate = 0.0;
                f.slide[1] = rate[i];
                let c = e * w_conv[i];
                f.convective = Vector3::new(c.x, c.y, 0.0);
                continue;
            }
            // Origin = Q − R s_tree.
            let back = rotate(f.axis, side.tree_point);
            let back_perp = perp(back);
            let mut velocity = Vector2::zeros();
            for k in 0..nz {
                let d = at(&dq, i, k) - back_perp * w[i][k];
                f.jacobian[k] = Vector3::new(d.x, d.y, w[i][k]);
                if k < n_rates {
                    velocity += d * z_rates[k];
                }
            }
            f.origin_velocity = velocity;
            f.rate = rate[i];
            let c = q_conv[i] - back_perp * w_conv[i] + back * (rate[i] * rate[i]);
            f.convective = Vector3::new(c.x, c.y, w_conv[i]);
        }
    }
}
