#![allow(clippy::needless_range_loop)]
//! Independent Newton–Euler (free-body) reference solution of a rigid planar
//! four-bar linkage with a prescribed crank motion.
//!
//! Written from first principles as test support; it deliberately shares no
//! code with the crate under test.
//!
//! Conventions (SI units, angles CCW from +x, gravity `g` along −y):
//!
//! * ground pivots `O2 = (0, 0)`, `O4 = L1 e(θ1)` with `e(a) = (cos a, sin a)`;
//! * crank (link 2): `A = L2 e(θ2)`;
//! * coupler (link 3): `C = A + L3 e(θ3)`;
//! * rocker (link 4): `C = O4 + L4 e(θ4)`;
//! * each centre of mass `G_j` is at the mid-point of its link;
//! * "open" assembly: `((O4 − A) × (C − A))_z > 0` (C left of the directed
//!   line A→O4), "crossed": `< 0`;
//! * the drive torque `τ` acts about O2, applied by the ground on the crank,
//!   so the power delivered to the mechanism is `τ ω2`.
//!
//! Notation: `e⊥(a) = (−sin a, cos a)` (= d e(a)/da), and the scalar
//! identities `e⊥(a)·e(b) = sin(b − a)`, `e(a)·e(b) = cos(a − b)`,
//! `e⊥(a)·e⊥(b) = cos(a − b)` are used throughout.

#![allow(dead_code)]

/// Rigid four-bar parameters.
#[allow(dead_code)]
#[derive(Clone, Debug)]
pub struct FourBar {
    /// L1, distance O2–O4 [m].
    pub ground_length: f64,
    /// θ1, direction of O2→O4 [rad].
    pub ground_angle: f64,
    /// [L2, L3, L4] [m].
    pub lengths: [f64; 3],
    /// [m2, m3, m4] [kg].
    pub masses: [f64; 3],
    /// Centroidal moments of inertia [I2, I3, I4] [kg m²].
    pub inertias: [f64; 3],
    /// g [m/s²], acting along −y.
    pub gravity: f64,
    /// true: open assembly, false: crossed.
    pub open: bool,
}

/// Full kinematic + kinetostatic solution at one instant.
#[allow(dead_code)]
#[derive(Clone, Debug)]
pub struct NewtonEulerSolution {
    pub theta3: f64,
    pub theta4: f64,
    pub omega3: f64,
    pub omega4: f64,
    pub alpha3: f64,
    pub alpha4: f64,
    /// Drive torque on the crank (applied by the ground) [N m].
    pub torque: f64,
    /// Force of ground on crank at O2 [N].
    pub force_o2: [f64; 2],
    /// Force of crank on coupler at A [N].
    pub force_a: [f64; 2],
    /// Force of rocker on coupler at C [N].
    pub force_c: [f64; 2],
    /// Force of ground on rocker at O4 [N].
    pub force_o4: [f64; 2],
    /// Total kinetic energy [J].
    pub kinetic_energy: f64,
    /// Gravity potential energy, zero at y = 0 [J].
    pub potential_energy: f64,
}

type V2 = [f64; 2];

fn e(a: f64) -> V2 {
    [a.cos(), a.sin()]
}
fn e_perp(a: f64) -> V2 {
    [-a.sin(), a.cos()]
}
fn add(a: V2, b: V2) -> V2 {
    [a[0] + b[0], a[1] + b[1]]
}
fn sub(a: V2, b: V2) -> V2 {
    [a[0] - b[0], a[1] - b[1]]
}
fn scale(s: f64, a: V2) -> V2 {
    [s * a[0], s * a[1]]
}
fn dot(a: V2, b: V2) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}
/// z-component of the planar cross product a × b.
fn cross(a: V2, b: V2) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

/// Position analysis by intersecting the circle of radius L3 about A with
/// the circle of radius L4 about O4. Returns (θ3, θ4).
///
/// With `d = O4 − A`, `r = |d|`, `u = d / r` and `n = (−u_y, u_x)` (u turned
/// +90°, i.e. pointing to the left of A→O4), the intersection points are
/// `C = A + p u ± h n` with `p = (L3² − L4² + r²) / (2 r)` and
/// `h = sqrt(L3² − p²)`. Since `(d × (C − A))_z = ±h r`, the open assembly
/// takes `+h`, the crossed one `−h`.
///
/// Panics if the loop cannot be closed at this crank angle.
#[allow(dead_code)]
pub fn position(fb: &FourBar, theta2: f64) -> (f64, f64) {
    let [l2, l3, l4] = fb.lengths;
    let o4 = scale(fb.ground_length, e(fb.ground_angle));
    let a = scale(l2, e(theta2));
    let d = sub(o4, a);
    let r = dot(d, d).sqrt();
    assert!(r > 0.0, "A coincides with O4: position undefined");
    let u = scale(1.0 / r, d);
    let n = [-u[1], u[0]];
    let p = (l3 * l3 - l4 * l4 + r * r) / (2.0 * r);
    let h2 = l3 * l3 - p * p;
    assert!(
        h2 >= 0.0,
        "four-bar cannot be assembled at theta2 = {theta2} (h^2 = {h2})"
    );
    let h = if fb.open { h2.sqrt() } else { -h2.sqrt() };
    let c = add(a, add(scale(p, u), scale(h, n)));
    let ac = sub(c, a);
    let o4c = sub(c, o4);
    (ac[1].atan2(ac[0]), o4c[1].atan2(o4c[0]))
}

/// Solves the dense n×n system `m x = b` in place by Gaussian elimination
/// with partial (row) pivoting followed by back substitution.
fn gauss_solve<const N: usize>(mut m: [[f64; N]; N], mut b: [f64; N]) -> [f64; N] {
    for k in 0..N {
        // pivot: largest |m[i][k]| for i >= k
        let mut piv = k;
        for i in (k + 1)..N {
            if m[i][k].abs() > m[piv][k].abs() {
                piv = i;
            }
        }
        assert!(m[piv][k] != 0.0, "singular Newton–Euler system");
        if piv != k {
            m.swap(piv, k);
            b.swap(piv, k);
        }
        for i in (k + 1)..N {
            let f = m[i][k] / m[k][k];
            if f != 0.0 {
                for j in k..N {
                    m[i][j] -= f * m[k][j];
                }
                b[i] -= f * b[k];
            }
        }
    }
    let mut x = [0.0; N];
    for k in (0..N).rev() {
        let mut s = b[k];
        for j in (k + 1)..N {
            s -= m[k][j] * x[j];
        }
        x[k] = s / m[k][k];
    }
    x
}

/// Kinematics and Newton–Euler kinetostatics at crank angle `theta2`,
/// crank rate `omega2` and crank angular acceleration `alpha2`.
#[allow(dead_code)]
pub fn solve(fb: &FourBar, theta2: f64, omega2: f64, alpha2: f64) -> NewtonEulerSolution {
    let [l2, l3, l4] = fb.lengths;
    let [m2, m3, m4] = fb.masses;
    let [i2, i3, i4] = fb.inertias;
    let g = fb.gravity;
    let (t2, w2, a2) = (theta2, omega2, alpha2);

    // ---------------------------------------------------------------- position
    let (t3, t4) = position(fb, t2);

    // ---------------------------------------------------------------- velocity
    // Loop: L2 e(θ2) + L3 e(θ3) − L4 e(θ4) − L1 e(θ1) = 0.
    // d/dt: L2 ω2 e⊥(θ2) + L3 ω3 e⊥(θ3) − L4 ω4 e⊥(θ4) = 0.
    // · e(θ4) (kills ω4): L2 ω2 sin(θ4−θ2) + L3 ω3 sin(θ4−θ3) = 0
    //     ⇒ ω3 = L2 ω2 sin(θ4−θ2) / (L3 sin(θ3−θ4)).
    // · e(θ3) (kills ω3): L2 ω2 sin(θ3−θ2) − L4 ω4 sin(θ3−θ4) = 0
    //     ⇒ ω4 = L2 ω2 sin(θ3−θ2) / (L4 sin(θ3−θ4)).
    let s34 = (t3 - t4).sin();
    assert!(
        s34 != 0.0,
        "coupler and rocker aligned (toggle): velocities undefined"
    );
    let w3 = l2 * w2 * (t4 - t2).sin() / (l3 * s34);
    let w4 = l2 * w2 * (t3 - t2).sin() / (l4 * s34);

    // ------------------------------------------------------------ acceleration
    // d²/dt²: L2 (α2 e⊥2 − ω2² e2) + L3 (α3 e⊥3 − ω3² e3)
    //         − L4 (α4 e⊥4 − ω4² e4) = 0.
    // · e(θ4):
    //   L2 α2 sin(θ4−θ2) − L2 ω2² cos(θ2−θ4) + L3 α3 sin(θ4−θ3)
    //   − L3 ω3² cos(θ3−θ4) + L4 ω4² = 0
    //   ⇒ α3 = [L2 α2 sin(θ4−θ2) − L2 ω2² cos(θ2−θ4)
    //            − L3 ω3² cos(θ3−θ4) + L4 ω4²] / (L3 sin(θ3−θ4)).
    // · e(θ3):
    //   L2 α2 sin(θ3−θ2) − L2 ω2² cos(θ2−θ3) − L3 ω3²
    //   − L4 α4 sin(θ3−θ4) + L4 ω4² cos(θ4−θ3) = 0
    //   ⇒ α4 = [L2 α2 sin(θ3−θ2) − L2 ω2² cos(θ2−θ3)
    //            − L3 ω3² + L4 ω4² cos(θ3−θ4)] / (L4 sin(θ3−θ4)).
    let c34 = (t3 - t4).cos();
    let a3 = (l2 * a2 * (t4 - t2).sin() - l2 * w2 * w2 * (t2 - t4).cos() - l3 * w3 * w3 * c34
        + l4 * w4 * w4)
        / (l3 * s34);
    let a4 = (l2 * a2 * (t3 - t2).sin() - l2 * w2 * w2 * (t2 - t3).cos() - l3 * w3 * w3
        + l4 * w4 * w4 * c34)
        / (l4 * s34);

    // ------------------------------------------------------- points and COMs
    let o2: V2 = [0.0, 0.0];
    let o4 = scale(fb.ground_length, e(fb.ground_angle));
    let pa = scale(l2, e(t2));
    let pc = add(pa, scale(l3, e(t3)));
    let g2 = scale(0.5 * l2, e(t2));
    let g3 = add(pa, scale(0.5 * l3, e(t3)));
    let g4 = add(o4, scale(0.5 * l4, e(t4)));

    // Velocities: v_P = v_joint + ω k × r, with k × (ρ e(a)) = ρ e⊥(a).
    let v_a = scale(l2 * w2, e_perp(t2));
    let v_g2 = scale(0.5 * l2 * w2, e_perp(t2));
    let v_g3 = add(v_a, scale(0.5 * l3 * w3, e_perp(t3)));
    let v_g4 = scale(0.5 * l4 * w4, e_perp(t4));

    // Accelerations: a_G = a_joint + α k × r − ω² r.
    let acc = |rho: f64, t: f64, w: f64, al: f64| -> V2 {
        sub(scale(rho * al, e_perp(t)), scale(rho * w * w, e(t)))
    };
    let a_a = acc(l2, t2, w2, a2);
    let a_g2 = acc(0.5 * l2, t2, w2, a2);
    let a_g3 = add(a_a, acc(0.5 * l3, t3, w3, a3));
    let a_g4 = acc(0.5 * l4, t4, w4, a4);

    // -------------------------------------------------------- Newton–Euler
    // Unknowns x = [F_O2x, F_O2y, F_Ax, F_Ay, F_Cx, F_Cy, F_O4x, F_O4y, τ].
    // F_A acts +on coupler / −on crank, F_C +on coupler / −on rocker.
    // Moments about each COM; (r × F)_z = r_x F_y − r_y F_x.
    //
    // crank:   F_O2 − F_A + m2 g⃗ = m2 a_G2
    //          (O2−G2)×F_O2 − (A−G2)×F_A + τ = I2 α2
    // coupler: F_A + F_C + m3 g⃗ = m3 a_G3
    //          (A−G3)×F_A + (C−G3)×F_C = I3 α3
    // rocker:  F_O4 − F_C + m4 g⃗ = m4 a_G4
    //          (O4−G4)×F_O4 − (C−G4)×F_C = I4 α4
    // with g⃗ = (0, −g).
    let mut m = [[0.0f64; 9]; 9];
    let mut b = [0.0f64; 9];
    // moment row helper: adds sign * (r × F) for F at columns (cx, cx+1)
    fn moment(row: &mut [f64; 9], r: V2, col: usize, sign: f64) {
        row[col] += -sign * r[1];
        row[col + 1] += sign * r[0];
    }
    // crank
    m[0][0] = 1.0;
    m[0][2] = -1.0;
    b[0] = m2 * a_g2[0];
    m[1][1] = 1.0;
    m[1][3] = -1.0;
    b[1] = m2 * a_g2[1] + m2 * g;
    moment(&mut m[2], sub(o2, g2), 0, 1.0);
    moment(&mut m[2], sub(pa, g2), 2, -1.0);
    m[2][8] = 1.0;
    b[2] = i2 * a2;
    // coupler
    m[3][2] = 1.0;
    m[3][4] = 1.0;
    b[3] = m3 * a_g3[0];
    m[4][3] = 1.0;
    m[4][5] = 1.0;
    b[4] = m3 * a_g3[1] + m3 * g;
    moment(&mut m[5], sub(pa, g3), 2, 1.0);
    moment(&mut m[5], sub(pc, g3), 4, 1.0);
    b[5] = i3 * a3;
    // rocker
    m[6][6] = 1.0;
    m[6][4] = -1.0;
    b[6] = m4 * a_g4[0];
    m[7][7] = 1.0;
    m[7][5] = -1.0;
    b[7] = m4 * a_g4[1] + m4 * g;
    moment(&mut m[8], sub(o4, g4), 6, 1.0);
    moment(&mut m[8], sub(pc, g4), 4, -1.0);
    b[8] = i4 * a4;

    let x = gauss_solve(m, b);

    // ------------------------------------------------------------- energies
    let kinetic_energy = 0.5
        * (m2 * dot(v_g2, v_g2)
            + m3 * dot(v_g3, v_g3)
            + m4 * dot(v_g4, v_g4)
            + i2 * w2 * w2
            + i3 * w3 * w3
            + i4 * w4 * w4);
    let potential_energy = g * (m2 * g2[1] + m3 * g3[1] + m4 * g4[1]);

    NewtonEulerSolution {
        theta3: t3,
        theta4: t4,
        omega3: w3,
        omega4: w4,
        alpha3: a3,
        alpha4: a4,
        torque: x[8],
        force_o2: [x[0], x[1]],
        force_a: [x[2], x[3]],
        force_c: [x[4], x[5]],
        force_o4: [x[6], x[7]],
        kinetic_energy,
        potential_energy,
    }
}
