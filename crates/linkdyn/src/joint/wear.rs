//! Archard wear of a contact joint's bearing (docs/model.md, section 3c).
//!
//! The bearing's surface is worn by `w(φ)` at the angle `φ` in the bearing body's frame
//! (the bearing turns with its body): its radius there is `R_b + w(φ)`, and the contact's
//! penetration `δ = |ε| − c − w(φ)` at the angle of `ε` in that frame. The profile is held
//! at the centres `φ_j = (j + ½) Δ`, `Δ = 2π/N`, of `N` equal bins, and interpolated
//! between them by the periodic cubic Hermite (Catmull–Rom) rule: a surface with a
//! continuous normal (a piecewise-linear one has corners, where the contact's normal
//! jumps and a journal resting in a corner has no tangential stiffness).
//!
//! Archard's law removes the volume `dV = (k/H) F_n |v_t| dt` (k the dimensionless wear
//! coefficient, H the softer surface's hardness, v_t the sliding speed). It is spread
//! uniformly over the Hertz line contact's width `2a`, `a = √(4 F_n R* / (π L E*))`
//! (L the bearing's axial length, `R* = R_j R_b / c`, `E* = 3 K / (4 √R*)` from the
//! contact's stiffness `K`), so that the depth grows at `k p v_t / H` with the mean
//! pressure `p = F_n / (2 a L)`; each bin's depth grows by its share of `dV` over its area
//! `L R_b Δ`.

use std::f64::consts::PI;

use super::JointLoad;

/// A worn bearing and, when `rate > 0`, its wear law.
#[derive(Clone, Debug, PartialEq)]
pub struct Wear {
    /// Archard's coefficient over the hardness, `k/H` (1/Pa); 0 for a worn geometry that
    /// does not wear further.
    pub rate: f64,
    /// The bearing's axial length `L` (m; 0 where it does not wear).
    pub length: f64,
    /// The wear depth at the bins' centres `(j + ½) 2π/N` in the bearing body's frame (m).
    pub profile: Vec<f64>,
}

/// What wear a run did at one joint: the volume and the depth it removed in each bin.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct WearTally {
    /// The worn volume `(k/H) ∫ F_n |v_t| dt` (m³).
    pub volume: f64,
    /// The depth removed in each bin (m).
    pub depth: Vec<f64>,
}

/// The most critical points of the reach that a contact takes ([`Wear::reaches`]): six
/// flanks and the five minima between them. Beyond them a contact takes its deepest point
/// alone, and where two flanks are nearly as deep that choice flips from step to step:
/// the force jumps in direction and the run stalls. Five were too few on the worn profile
/// of a 10-hour wear block of docs/wear.md's worked example (the journal between two worn
/// bands: 131 000 steps for its first 0.995 s, then `simulation.max_steps`; with eleven,
/// 53 000, and the 6-revolution block in 189 000 steps with an energy residual of 3.9e-9;
/// nine left 2.2e-7), three on a measured profile (an energy residual of 2.5e-6). Each
/// one beyond the first is a [`super::ContactPoint`] in every [`super::JointLoad`]: eleven
/// cost round bearings 1.3 % more instructions than five (rigid contact, 5 revolutions).
pub const MAX_CRITICAL: usize = 11;

/// A critical point of a journal's reach past the worn surface, `f(φ) = ρ cos(α − φ) −
/// w(φ)`: its angle (rad, bearing frame), `f` there (m), and whether it is a maximum (a
/// contact point) or a minimum between two.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Critical {
    /// The angle `φ` (rad, bearing frame).
    pub angle: f64,
    /// The reach `f(φ)` (m): the penetration is `f − c`.
    pub reach: f64,
    /// A maximum of `f` (else a minimum).
    pub maximum: bool,
}

/// Where a journal reaches past the worn surface ([`Wear::reaches`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reaches {
    /// The deepest maximum `(φ, f)` (Newton's root from `α` where no scan ran or found
    /// none): the penetration, in contact or not.
    pub deepest: (f64, f64),
    /// The critical points past the clearance (`f > c`), in angle order.
    pub points: [Critical; MAX_CRITICAL],
    /// How many of [`Self::points`] there are.
    pub count: usize,
}

impl Reaches {
    /// Add a critical point; false (and nothing added) when full.
    fn push(&mut self, angle: f64, reach: f64, maximum: bool) -> bool {
        if self.count == MAX_CRITICAL {
            return false;
        }
        self.points[self.count] = Critical {
            angle,
            reach,
            maximum,
        };
        self.count += 1;
        true
    }

    /// The critical points past the clearance.
    pub fn points(&self) -> &[Critical] {
        &self.points[..self.count]
    }
}

impl Wear {
    /// Number of bins `N`.
    pub fn bins(&self) -> usize {
        self.profile.len()
    }

    /// The bins' width `Δ = 2π/N` (rad).
    pub fn bin_width(&self) -> f64 {
        2.0 * PI / self.bins() as f64
    }

    /// Whether the joint wears in a run (else only its geometry is worn).
    pub fn accumulates(&self) -> bool {
        self.rate > 0.0
    }

    /// A depth the profile stays above everywhere (m): the bins' least less the cubic's
    /// largest excursion from the chord, `(16/27) max |p_{j+1} − p_j|` (each end slope is
    /// off the chord's by at most twice the largest step, times `max |h10| = 4/27`); a
    /// constant profile's own depth. The worn bearing's radius is at least `R_b + least`
    /// everywhere, so a contact can begin only beyond it.
    pub fn least(&self) -> f64 {
        let n = self.bins();
        let step = (0..n)
            .map(|j| (self.profile[(j + 1) % n] - self.profile[j]).abs())
            .fold(0.0, f64::max);
        self.profile.iter().copied().fold(f64::INFINITY, f64::min) - 16.0 / 27.0 * step
    }

    /// The largest depth of the profile's bins (m).
    pub fn largest(&self) -> f64 {
        self.profile.iter().copied().fold(0.0, f64::max)
    }

    /// The depth `w(φ)` at `phi` (rad, bearing frame), its slope `dw/dφ` (m/rad) and its
    /// curvature `d²w/dφ²`: the cubic Hermite between the bins' centres with the slopes
    /// `(p_{j+1} − p_{j−1}) / 2Δ` there (periodic).
    pub fn depth(&self, phi: f64) -> (f64, f64, f64) {
        let n = self.bins() as isize;
        let width = self.bin_width();
        let x = phi.rem_euclid(2.0 * PI) / width - 0.5;
        let j = x.floor();
        let t = x - j;
        let p = |k: isize| self.profile[(j as isize + k).rem_euclid(n) as usize];
        let (p0, p1) = (p(0), p(1));
        let (m0, m1) = (0.5 * (p1 - p(-1)), 0.5 * (p(2) - p0));
        let (t2, t3) = (t * t, t * t * t);
        let w = (2.0 * t3 - 3.0 * t2 + 1.0) * p0
            + (t3 - 2.0 * t2 + t) * m0
            + (-2.0 * t3 + 3.0 * t2) * p1
            + (t3 - t2) * m1;
        let dw = (6.0 * t2 - 6.0 * t) * p0
            + (3.0 * t2 - 4.0 * t + 1.0) * m0
            + (-6.0 * t2 + 6.0 * t) * p1
            + (3.0 * t2 - 2.0 * t) * m1;
        let ddw = (12.0 * t - 6.0) * p0
            + (6.0 * t - 4.0) * m0
            + (-12.0 * t + 6.0) * p1
            + (6.0 * t - 2.0) * m1;
        (w, dw / width, ddw / (width * width))
    }

    /// Where a journal whose centre is `rho` from the bearing's at the angle `alpha` (in
    /// the bearing's frame) comes closest to the worn surface: the angle `φ*` that
    /// maximises `f(φ) = ρ cos(α − φ) − w(φ)`, and `f(φ*)` (m), so that the penetration is
    /// `f(φ*) − c` and the contact's normal `e(φ*)`. `φ*` solves `ρ sin(α − φ) = w'(φ)`
    /// (the surface's normal through the journal's centre), by Newton's method from `α`
    /// (to 1e-14 rad; `f` is concave near `α` while the profile's curvature `|w''|` stays
    /// below `ρ`); where it fails, `α`. One maximum only: [`Wear::reaches`] finds them all.
    pub fn closest(&self, rho: f64, alpha: f64) -> (f64, f64) {
        let (phi, reach, _) = self.newton(rho, alpha);
        (phi, reach)
    }

    /// [`Wear::closest`], and whether Newton's method converged (else `α`).
    fn newton(&self, rho: f64, alpha: f64) -> (f64, f64, bool) {
        let reach = |phi: f64| rho * (alpha - phi).cos() - self.depth(phi).0;
        let mut phi = alpha;
        for _ in 0..50 {
            let (_, dw, ddw) = self.depth(phi);
            let g = rho * (alpha - phi).sin() - dw;
            if g == 0.0 {
                return (phi, reach(phi), true);
            }
            let slope = -rho * (alpha - phi).cos() - ddw;
            if slope >= 0.0 {
                break;
            }
            let next = phi - g / slope;
            if (next - alpha).abs() > 0.5 * PI {
                break;
            }
            let done = (next - phi).abs() < 1e-14;
            phi = next;
            if done {
                return (phi, reach(phi), true);
            }
        }
        (alpha, reach(alpha), false)
    }

    /// Every place where a journal whose centre is `rho` from the bearing's at the angle
    /// `alpha` (bearing frame) reaches past the worn surface of a bearing of clearance
    /// `clearance`: the local maxima of `f(φ) = ρ cos(α − φ) − w(φ)` with `f > c` (each a
    /// contact point), the local minima between them with `f > c` (where two contact
    /// points' Hertz zones overlap), and the deepest maximum (the penetration `f − c`,
    /// also out of contact). `f > c` is possible only in the window `|α − φ| ≤ W`,
    /// `cos W = (c + least)/ρ`. Where `f` is concave over the window (`ρ cos W + min w'' >
    /// 0`, the profile's curvature on the window's pieces) and Newton's method from `α`
    /// converged inside it, its root is the only maximum (exactly [`Wear::closest`]);
    /// else the window is scanned piece by piece (split where `f''` changes sign, so that
    /// `g = f'` is monotone between the samples) for sign changes of `g`, each refined by
    /// Newton's method kept inside its bracket (bisection where it leaves it) to 1e-14 rad.
    /// A groove narrower than the journal, `c + w + w'' < 0` at its bottom, has two
    /// maxima (its flanks) and a minimum between. Beyond [`MAX_CRITICAL`] critical points,
    /// the deepest maximum alone.
    pub fn reaches(&self, rho: f64, alpha: f64, clearance: f64) -> Reaches {
        let (phi, reach, converged) = self.newton(rho, alpha);
        let mut out = Reaches {
            deepest: (phi, reach),
            points: [Critical::default(); MAX_CRITICAL],
            count: 0,
        };
        let floor = clearance + self.least();
        if rho <= floor {
            return out;
        }
        let half = (floor / rho).clamp(-1.0, 1.0).acos();
        if converged && (phi - alpha).abs() <= half && self.concave(rho, alpha, half) {
            if reach > clearance {
                out.push(phi, reach, true);
            }
            return out;
        }
        self.scan(rho, alpha, half, clearance, &mut out);
        out
    }

    /// [`Wear::closest`] as [`Reaches`] without points: the penetration alone.
    pub fn nearest(&self, rho: f64, alpha: f64) -> Reaches {
        Reaches {
            deepest: self.closest(rho, alpha),
            points: [Critical::default(); MAX_CRITICAL],
            count: 0,
        }
    }

    /// Whether `f(φ) = ρ cos(α − φ) − w(φ)` is strictly concave over `|α − φ| ≤ half`:
    /// `ρ cos(half) + w'' > 0` with the least curvature of the pieces there (linear on each
    /// piece, so at its ends).
    fn concave(&self, rho: f64, alpha: f64, half: f64) -> bool {
        let n = self.bins() as isize;
        let width = self.bin_width();
        let (first, last) = if half >= PI {
            (0, n - 1)
        } else {
            let lo = ((alpha - half) / width - 0.5).floor() as isize;
            let hi = ((alpha + half) / width - 0.5).floor() as isize;
            (lo, hi.min(lo + n - 1))
        };
        let bound = rho * half.min(PI).cos();
        (first..=last).all(|j| {
            let (start, end) = self.piece_curvature(j);
            bound + start.min(end) > 0.0
        })
    }

    /// The curvature `w''` at the two ends of the cubic piece from bin centre `j` to
    /// `j + 1` (periodic): linear between them.
    fn piece_curvature(&self, j: isize) -> (f64, f64) {
        let n = self.bins() as isize;
        let p = |k: isize| self.profile[(j + k).rem_euclid(n) as usize];
        let (p0, p1) = (p(0), p(1));
        let (m0, m1) = (0.5 * (p1 - p(-1)), 0.5 * (p(2) - p0));
        let scale = 1.0 / (self.bin_width() * self.bin_width());
        (
            (-6.0 * p0 - 4.0 * m0 + 6.0 * p1 - 2.0 * m1) * scale,
            (6.0 * p0 + 2.0 * m0 - 6.0 * p1 + 4.0 * m1) * scale,
        )
    }

    /// A depth the cubic piece from bin centre `j` to `j + 1` stays above (m): its ends'
    /// least less `4/27` of each end slope (times the bin), `max |h10| = max |h11| = 4/27`.
    fn piece_floor(&self, j: isize) -> f64 {
        let n = self.bins() as isize;
        let p = |k: isize| self.profile[(j + k).rem_euclid(n) as usize];
        let (p0, p1) = (p(0), p(1));
        let (m0, m1) = (0.5 * (p1 - p(-1)), 0.5 * (p(2) - p0));
        p0.min(p1) - 4.0 / 27.0 * (m0.abs() + m1.abs())
    }

    /// The scan of [`Wear::reaches`] over `|α − φ| ≤ half`.
    fn scan(&self, rho: f64, alpha: f64, half: f64, clearance: f64, out: &mut Reaches) {
        let width = self.bin_width();
        let slope = |phi: f64| rho * (alpha - phi).sin() - self.depth(phi).1;
        let (start, end) = (alpha - half, alpha + half);
        let mut x = start;
        // g at x; unknown (NaN) after pieces skipped.
        let mut gx = f64::NAN;
        let mut deepest: Option<(f64, f64)> = None;
        let mut overflow = false;
        while x < end {
            // The piece holding x, and its end (a bin centre) or the window's.
            let mut j = (x / width - 0.5).floor();
            if (j + 1.5) * width <= x {
                j += 1.0;
            }
            let y = ((j + 1.5) * width).min(end);
            // A piece where f stays below c holds no point: skipped (f ≤ ρ cos(α − φ) −
            // min w, the cubic no lower than its ends less 4/27 of each end slope's step).
            let near = if alpha < x {
                x
            } else if alpha > y {
                y
            } else {
                alpha
            };
            if rho * (alpha - near).cos() - self.piece_floor(j as isize) <= clearance {
                x = y;
                gx = f64::NAN;
                continue;
            }
            if gx.is_nan() {
                gx = slope(x);
            }
            let (c0, c1) = self.piece_curvature(j as isize);
            let curvature = |phi: f64| {
                let t = (phi / width - 0.5 - j).clamp(0.0, 1.0);
                -rho * (alpha - phi).cos() - (c0 + t * (c1 - c0))
            };
            let (hx, hy) = (curvature(x), curvature(y));
            let split = if (hx > 0.0) != (hy > 0.0) {
                Some(x + (y - x) * hx / (hx - hy))
            } else {
                None
            };
            for z in split.into_iter().chain(std::iter::once(y)) {
                if z <= x {
                    continue;
                }
                let gz = slope(z);
                let maximum = gx > 0.0 && gz <= 0.0;
                if maximum || (gx < 0.0 && gz >= 0.0) {
                    let (phi, reach) = self.refine(rho, alpha, (x, z), maximum);
                    if maximum && deepest.is_none_or(|d| reach > d.1) {
                        deepest = Some((phi, reach));
                    }
                    if reach > clearance {
                        overflow |= !out.push(phi, reach, maximum);
                    }
                }
                x = z;
                gx = gz;
            }
        }
        if let Some(d) = deepest {
            out.deepest = d;
        }
        // A lone minimum (without maxima either side past c) carries nothing.
        if overflow || !out.points[..out.count].iter().any(|p| p.maximum) {
            out.count = 0;
            if out.deepest.1 > clearance {
                out.push(out.deepest.0, out.deepest.1, true);
            }
        }
    }

    /// The root of `g(φ) = ρ sin(α − φ) − w'(φ)` in `bracket`, where `g` falls through 0
    /// (`maximum`: a maximum of `f`) or rises: Newton's method, bisecting where a step
    /// leaves the bracket, to 1e-14 rad; the root and `f` there.
    fn refine(&self, rho: f64, alpha: f64, bracket: (f64, f64), maximum: bool) -> (f64, f64) {
        let (mut lo, mut hi) = bracket;
        let mut phi = 0.5 * (lo + hi);
        for _ in 0..200 {
            let (_, dw, ddw) = self.depth(phi);
            let g = rho * (alpha - phi).sin() - dw;
            if g == 0.0 {
                break;
            }
            if (g > 0.0) == maximum {
                lo = phi;
            } else {
                hi = phi;
            }
            let slope = -rho * (alpha - phi).cos() - ddw;
            let newton = phi - g / slope;
            let next = if newton > lo && newton < hi {
                newton
            } else {
                0.5 * (lo + hi)
            };
            let done = (next - phi).abs() < 1e-14 || hi - lo < 1e-14;
            phi = next;
            if done {
                break;
            }
        }
        (phi, rho * (alpha - phi).cos() - self.depth(phi).0)
    }

    /// Half-width `a` of the Hertz line contact carrying `force` (N) between a journal of
    /// radius `rj` and a bearing `c` larger, of contact stiffness `stiffness` (N/m^1.5):
    /// `a = √(4 F R* / (π L E*))`, `R* = R_j R_b / c`, `E* = 3 K / (4 √R*)` (m).
    pub fn half_width(&self, force: f64, stiffness: f64, rj: f64, c: f64) -> f64 {
        let effective = rj * (rj + c) / c;
        let modulus = 3.0 * stiffness / (4.0 * effective.sqrt());
        (4.0 * force.max(0.0) * effective / (PI * self.length * modulus)).sqrt()
    }

    /// Spread `volume` (m³) uniformly over the arc `[φ − β, φ + β]` of a bearing of radius
    /// `rb` (β at most π): each bin's depth in `depth` grows by its share over its area
    /// `L R_b Δ`. The shares sum to one, so the depths hold the whole volume.
    pub fn deposit(&self, depth: &mut [f64], phi: f64, beta: f64, volume: f64, rb: f64) {
        let n = self.bins();
        let width = self.bin_width();
        let area = self.length * rb * width;
        let centre = phi.rem_euclid(2.0 * PI) / width;
        let half = beta.min(PI) / width;
        let (lo, hi) = (centre - half, centre + half);
        if hi <= lo {
            let k = (lo.floor() as isize).rem_euclid(n as isize) as usize;
            depth[k] += volume / area;
            return;
        }
        let mut k = lo.floor();
        while k < hi {
            let overlap = hi.min(k + 1.0) - lo.max(k);
            let bin = (k as isize).rem_euclid(n as isize) as usize;
            depth[bin] += volume * overlap / (hi - lo) / area;
            k += 1.0;
        }
    }
}

/// The depth at the centres of `bins` equal bins from a profile's points `(angle, depth)`
/// (rad, m; in any order, angles taken modulo 2π): linear between the points, periodic
/// across 2π (one point: a constant depth).
pub fn resample(points: &[(f64, f64)], bins: usize) -> Vec<f64> {
    let mut sorted: Vec<(f64, f64)> = points
        .iter()
        .map(|&(a, d)| (a.rem_euclid(2.0 * PI), d))
        .collect();
    sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
    let n = sorted.len();
    let width = 2.0 * PI / bins as f64;
    (0..bins)
        .map(|j| {
            let phi = (j as f64 + 0.5) * width;
            // The points either side of φ, the last one wrapping below 0 and the first
            // above 2π.
            let after = sorted.partition_point(|p| p.0 <= phi);
            let (a0, d0) = if after == 0 {
                (sorted[n - 1].0 - 2.0 * PI, sorted[n - 1].1)
            } else {
                sorted[after - 1]
            };
            let (a1, d1) = if after == n {
                (sorted[0].0 + 2.0 * PI, sorted[0].1)
            } else {
                sorted[after]
            };
            if a1 > a0 {
                d0 + (phi - a0) / (a1 - a0) * (d1 - d0)
            } else {
                d0
            }
        })
        .collect()
}

impl WearTally {
    /// An empty tally of `bins` bins.
    pub fn new(bins: usize) -> Self {
        WearTally {
            volume: 0.0,
            depth: vec![0.0; bins],
        }
    }
}

/// The Archard volume rate `(k/H) Σ F_n |v_t|` of a load (m³/s), over its contact points
/// (a minimum between two, of negative force, takes back its overlap).
pub fn volume_rate(wear: &Wear, load: &JointLoad) -> f64 {
    load.points()
        .map(|p| wear.rate * p.normal_force * p.sliding_speed.abs())
        .fold(
            wear.rate * load.normal_force * load.sliding_speed.abs(),
            |a, b| a + b,
        )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wear(profile: Vec<f64>) -> Wear {
        Wear {
            rate: 1e-15,
            length: 0.01,
            profile,
        }
    }

    /// The depth is the bins' value at their centres, a smooth cubic between (exact for a
    /// constant, and close to a sampled sine), periodic across 2π; the bound `least` holds.
    #[test]
    fn the_profile_interpolates_between_bin_centres() {
        let w = wear(vec![0.0, 1.0, 2.0, 3.0]);
        let d = w.bin_width();
        assert!((w.depth(0.5 * d).0 - 0.0).abs() < 1e-15);
        assert!((w.depth(1.5 * d).0 - 1.0).abs() < 1e-12);
        assert!((w.depth(-2.0 * PI + 1.5 * d).0 - 1.0).abs() < 1e-12);
        assert_eq!(w.largest(), 3.0);
        let flat = wear(vec![2e-5; 10]);
        let (v, dv, ddv) = flat.depth(1.234);
        assert!((v - 2e-5).abs() < 1e-20 && dv == 0.0 && ddv == 0.0);
        assert_eq!(flat.least(), 2e-5);
        let n = 90;
        let sine = wear(
            (0..n)
                .map(|j| (1.0 + ((j as f64 + 0.5) * 2.0 * PI / n as f64).sin()) * 1e-5)
                .collect(),
        );
        for phi in [0.0, 0.31, 2.0, 4.4, 6.2] {
            let (v, dv, ddv) = sine.depth(phi);
            assert!((v - (1.0 + phi.sin()) * 1e-5).abs() < 1e-9, "{phi}");
            assert!((dv - phi.cos() * 1e-5).abs() < 1e-8, "{phi}");
            assert!((ddv + phi.sin() * 1e-5).abs() < 1e-6, "{phi}");
            assert!(v >= sine.least());
        }
    }

    /// Resampling hits a linear profile's values between its points, wraps across 2π, and
    /// keeps a constant one.
    #[test]
    fn a_profile_resamples_onto_the_bins() {
        let d = resample(&[(0.0, 1.0), (PI, 3.0)], 4);
        let width = PI / 2.0;
        for (j, v) in d.iter().enumerate() {
            let phi = (j as f64 + 0.5) * width;
            let expected = if phi < PI {
                1.0 + 2.0 * phi / PI
            } else {
                3.0 - 2.0 * (phi - PI) / PI
            };
            assert!((v - expected).abs() < 1e-12, "{j}: {v} {expected}");
        }
        assert_eq!(resample(&[(7.0, 2e-5)], 3), vec![2e-5; 3]);
    }

    /// The closest point: on a uniform profile along ε; on a worn oval one where the
    /// surface's normal passes through the journal's centre, the maximum that a
    /// brute-force search over a fine grid finds.
    #[test]
    fn the_closest_point_is_the_surfaces_foot() {
        let uniform = wear(vec![3e-5; 36]);
        let (phi, reach) = uniform.closest(2e-4, 1.0);
        assert_eq!(phi, 1.0);
        assert!((reach - (2e-4 - 3e-5)).abs() < 1e-19);
        let oval = wear(
            (0..72)
                .map(|j| 5e-5 * (1.0 + (2.0 * (j as f64 + 0.5) * PI / 36.0).cos()))
                .collect(),
        );
        for alpha in [0.3, 1.0, 2.5, 4.0, 6.1] {
            let (phi, reach) = oval.closest(2.5e-4, alpha);
            let brute = (0..200_000)
                .map(|i| {
                    let p = alpha - 1.0 + 2.0 * i as f64 / 200_000.0;
                    2.5e-4 * (alpha - p).cos() - oval.depth(p).0
                })
                .fold(f64::NEG_INFINITY, f64::max);
            assert!(reach >= brute - 1e-16, "{alpha}: {reach} < {brute}");
            assert!(reach - brute < 1e-12, "{alpha}: {reach} ≫ {brute}");
            let (_, dw, _) = oval.depth(phi);
            assert!((2.5e-4 * (alpha - phi).sin() - dw).abs() < 1e-15, "{alpha}");
        }
    }

    /// A deposit keeps its volume, across 2π too, and a point deposit fills one bin.
    #[test]
    fn a_deposit_keeps_its_volume() {
        let w = wear(vec![0.0; 36]);
        let rb = 0.0101;
        let area = w.length * rb * w.bin_width();
        for (phi, beta) in [(0.3, 0.05), (0.01, 0.2), (6.2, 0.3), (1.0, 0.0), (2.0, 4.0)] {
            let mut depth = vec![0.0; 36];
            w.deposit(&mut depth, phi, beta, 2e-12, rb);
            let volume: f64 = depth.iter().map(|d| d * area).sum();
            assert!(
                (volume - 2e-12).abs() < 1e-12 * 2e-12,
                "{phi} {beta}: {volume}"
            );
            assert!(depth.iter().all(|d| *d >= 0.0));
        }
        // Uniform over the arc: a bin inside it gets volume / (2 β R_b L).
        let mut depth = vec![0.0; 36];
        w.deposit(&mut depth, 1.0, 0.4, 2e-12, rb);
        let inside = (1.0 / w.bin_width()).floor() as usize;
        let expected = 2e-12 / (0.8 * rb * w.length);
        assert!((depth[inside] - expected).abs() < 1e-12 * expected);
    }
}
