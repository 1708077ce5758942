//! Dense linear algebra of the Radau IIA solvers, the bottom layer: the unit roundoff, the
//! vector helpers of the error and Newton tests (finiteness, sums, RMS norms), a small
//! in-place dense LU and [`Factors`], the factorised Newton matrices of a step. It uses
//! nalgebra's storage types and nothing of this crate (the benchmark `radau` compiles it
//! on its own).
//!
//! The two iteration matrices are factorised with a small in-place dense LU with partial
//! pivoting (LINPACK's DGEFA/DGESL, column-major), real for gamma/h I - J and complex for
//! (alpha + i beta)/h I - J, so that the step loop does not allocate. The complex matrix is
//! stored split (real and imaginary parts in separate arrays, as Hairer's DECC), which
//! vectorises better than interleaved `nalgebra::Complex<f64>`. Measured for n = 20 (then a
//! test, now the benchmark `cargo bench -p linkdyn-ode --bench radau -- lu`, 2-vCPU AMD
//! EPYC VM): factor / solve 3.4 / 0.54 us for the split complex LU, 5.2 / 0.75 us
//! interleaved `Complex<f64>`, 10.6 / 0.97 us for the equivalent real 2n x 2n system
//! `[[alpha/h I - J, -beta/h I], [beta/h I, alpha/h I - J]]`, 6.5 us for nalgebra's
//! (allocating) complex `lu()` + solve. The split complex LU is kept.

use std::ops::{AddAssign, Div, Mul, Neg};

use nalgebra::{Complex, DMatrix, DVector};

/// Unit roundoff as RADAU5's UROUND.
pub(super) const UROUND: f64 = f64::EPSILON;

pub(super) fn all_finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}

/// out = a + b.
pub(super) fn add(out: &mut [f64], a: &[f64], b: &[f64]) {
    for ((o, &a), &b) in out.iter_mut().zip(a).zip(b) {
        *o = a + b;
    }
}

/// RMS norm of v_i / scal_i.
pub(super) fn rms(v: &DVector<f64>, scal: &DVector<f64>) -> f64 {
    let sum: f64 = v
        .iter()
        .zip(scal.iter())
        .map(|(a, s)| (a / s) * (a / s))
        .sum();
    (sum / v.len() as f64).sqrt()
}

/// RMS norm of w_i v_i / scal_i.
pub(super) fn weighted_rms(v: &DVector<f64>, scal: &DVector<f64>, w: &DVector<f64>) -> f64 {
    let sum: f64 = v
        .iter()
        .zip(scal.iter())
        .zip(w.iter())
        .map(|((a, s), w)| (w * a / s) * (w * a / s))
        .sum();
    (sum / v.len() as f64).sqrt()
}

/// The LU factors of the two Newton matrices `E1 = γ I − J` (real, γ = GAMMA/h) and
/// `E2 = (α + iβ) I − J` (complex).
///
/// For a second-order system (the first `m1` components obey `x_i' = x_{m1+i}`,
/// [`OdeSystem::second_order`](crate::OdeSystem::second_order)) the top `m1` rows of J are `[0 | I 0]` and each system
/// `(c I − J) z = r` (c = γ or α + iβ) reduces to its lower `m = n − m1` rows (RADAU5's
/// M1 structure): with `z = (z_y, z_l)`, `r = (r_y, r_l)`, `J_ly`, `J_ll` the lower
/// blocks of J and `P z_l` the first `m1` entries of `z_l`,
///
/// ```text
/// (c I − J_ll − J_ly P / c) z_l = r_l + J_ly r_y / c,    z_y = (r_y + P z_l) / c,
/// ```
///
/// so the factorised matrices are m × m instead of n × n (a quarter of the storage, an
/// eighth of the factorisation work, about a third of a solve's).
#[derive(Clone, Debug)]
pub struct Factors {
    n: usize,
    m1: usize,
    /// `c` of E1, and `(α, β)` of E2, of the current factors.
    gamma: f64,
    alpha: f64,
    beta: f64,
    e1: Vec<f64>,
    piv1: Vec<usize>,
    e2r: Vec<f64>,
    e2i: Vec<f64>,
    piv2: Vec<usize>,
    /// `J_ly` (m × m1, column-major) of the current factors.
    jly: Vec<f64>,
}

impl Factors {
    pub(super) fn new(n: usize, m1: usize) -> Self {
        let m = n - m1;
        Factors {
            n,
            m1,
            gamma: f64::NAN,
            alpha: f64::NAN,
            beta: f64::NAN,
            e1: vec![0.0; m * m],
            piv1: vec![0; m],
            e2r: vec![0.0; m * m],
            e2i: vec![0.0; m * m],
            piv2: vec![0; m],
            jly: vec![0.0; m * m1],
        }
    }

    /// Forms and factorises E1 = γ I − J and E2 = (α + iβ) I − J.
    pub(super) fn factorize(
        &mut self,
        jac: &DMatrix<f64>,
        gamma: f64,
        alpha: f64,
        beta: f64,
    ) -> bool {
        let (n, m1) = (self.n, self.m1);
        let m = n - m1;
        self.gamma = gamma;
        for j in 0..m {
            for i in 0..m {
                self.e1[j * m + i] = -jac[(m1 + i, m1 + j)];
            }
        }
        for j in 0..m1 {
            for i in 0..m {
                // − J_ly / c in the first m1 columns.
                self.e1[j * m + i] -= jac[(m1 + i, j)] / gamma;
            }
        }
        for i in 0..m {
            self.e1[i * m + i] += gamma;
        }
        lu_factor(m, &mut self.e1, &mut self.piv1) && self.factorize_complex(jac, alpha, beta)
    }

    /// Forms and factorises E2 = (α + iβ) I − J alone (E1 is left as it was; a five-stage
    /// method's second complex pair).
    pub(super) fn factorize_complex(&mut self, jac: &DMatrix<f64>, alpha: f64, beta: f64) -> bool {
        let (n, m1) = (self.n, self.m1);
        let m = n - m1;
        (self.alpha, self.beta) = (alpha, beta);
        let norm = alpha * alpha + beta * beta;
        let (inv_r, inv_i) = (alpha / norm, -beta / norm);
        for j in 0..m {
            for i in 0..m {
                self.e2r[j * m + i] = -jac[(m1 + i, m1 + j)];
                self.e2i[j * m + i] = 0.0;
            }
        }
        for j in 0..m1 {
            for i in 0..m {
                let jly = jac[(m1 + i, j)];
                self.jly[j * m + i] = jly;
                self.e2r[j * m + i] -= jly * inv_r;
                self.e2i[j * m + i] -= jly * inv_i;
            }
        }
        for i in 0..m {
            let d = i * m + i;
            self.e2r[d] += alpha;
            self.e2i[d] += beta;
        }
        lu_factor_split(m, &mut self.e2r, &mut self.e2i, &mut self.piv2)
    }

    /// Solves `E1 z = b` in place (b of length n).
    pub(super) fn solve_real(&self, b: &mut [f64]) {
        let (m1, m) = (self.m1, self.n - self.m1);
        let (ry, rl) = b.split_at_mut(m1);
        for (j, &y) in ry.iter().enumerate() {
            let t = y / self.gamma;
            for (v, &a) in rl.iter_mut().zip(&self.jly[j * m..(j + 1) * m]) {
                *v += a * t;
            }
        }
        lu_solve(m, &self.e1, &self.piv1, rl);
        for (y, &z) in ry.iter_mut().zip(rl.iter()) {
            *y = (*y + z) / self.gamma;
        }
    }

    /// Solves `E2 z = b` in place, b = br + i bi (each of length n).
    pub(super) fn solve_complex(&self, br: &mut [f64], bi: &mut [f64]) {
        let (m1, m) = (self.m1, self.n - self.m1);
        let norm = self.alpha * self.alpha + self.beta * self.beta;
        let (inv_r, inv_i) = (self.alpha / norm, -self.beta / norm);
        let (yr, lr) = br.split_at_mut(m1);
        let (yi, li) = bi.split_at_mut(m1);
        for j in 0..m1 {
            // (r_y / c)_j
            let tr = yr[j] * inv_r - yi[j] * inv_i;
            let ti = yr[j] * inv_i + yi[j] * inv_r;
            for ((vr, vi), &a) in lr
                .iter_mut()
                .zip(li.iter_mut())
                .zip(&self.jly[j * m..(j + 1) * m])
            {
                *vr += a * tr;
                *vi += a * ti;
            }
        }
        lu_solve_split(m, &self.e2r, &self.e2i, &self.piv2, lr, li);
        for j in 0..m1 {
            let (sr, si) = (yr[j] + lr[j], yi[j] + li[j]);
            yr[j] = sr * inv_r - si * inv_i;
            yi[j] = sr * inv_i + si * inv_r;
        }
    }
}

/// Scalar for the generic in-place LU: f64 (the solver), Complex<f64> (the tests and the
/// benchmark `radau` only).
pub(super) trait LuScalar:
    Copy + Mul<Output = Self> + Div<Output = Self> + Neg<Output = Self> + AddAssign
{
    fn one() -> Self;
    /// Pivoting magnitude (|re| + |im| for complex numbers, as Hairer's DECC).
    fn magnitude(self) -> f64;
}

impl LuScalar for f64 {
    fn one() -> Self {
        1.0
    }
    fn magnitude(self) -> f64 {
        self.abs()
    }
}

impl LuScalar for Complex<f64> {
    fn one() -> Self {
        Complex::new(1.0, 0.0)
    }
    fn magnitude(self) -> f64 {
        self.re.abs() + self.im.abs()
    }
}

/// In-place LU factorisation with partial pivoting of the column-major n x n matrix `a`
/// (LINPACK DGEFA: the multipliers are stored negated below the diagonal). Returns false
/// on a zero or non-finite pivot.
pub(super) fn lu_factor<T: LuScalar>(n: usize, a: &mut [T], piv: &mut [usize]) -> bool {
    for k in 0..n {
        let ck = k * n;
        let mut p = k;
        let mut pmax = a[ck + k].magnitude();
        for i in k + 1..n {
            let m = a[ck + i].magnitude();
            if m > pmax {
                p = i;
                pmax = m;
            }
        }
        piv[k] = p;
        if !(pmax > 0.0 && pmax.is_finite()) {
            return false;
        }
        if p != k {
            a.swap(ck + p, ck + k);
        }
        let inv = T::one() / a[ck + k];
        let (left, right) = a.split_at_mut(ck + n);
        let mult = &mut left[ck + k + 1..];
        for v in mult.iter_mut() {
            *v = -(*v * inv);
        }
        let mult = &*mult;
        for col in right.chunks_exact_mut(n) {
            if p != k {
                col.swap(p, k);
            }
            let t = col[k];
            for (v, &m) in col[k + 1..].iter_mut().zip(mult) {
                *v += t * m;
            }
        }
    }
    true
}

/// Solves A x = b in place with the factors of [`lu_factor`] (LINPACK DGESL).
pub(super) fn lu_solve<T: LuScalar>(n: usize, a: &[T], piv: &[usize], b: &mut [T]) {
    for k in 0..n {
        let p = piv[k];
        if p != k {
            b.swap(p, k);
        }
        let t = b[k];
        let col = &a[k * n + k + 1..k * n + n];
        for (v, &m) in b[k + 1..n].iter_mut().zip(col) {
            *v += t * m;
        }
    }
    for k in (0..n).rev() {
        b[k] = b[k] / a[k * n + k];
        let t = -b[k];
        let col = &a[k * n..k * n + k];
        for (v, &m) in b[..k].iter_mut().zip(col) {
            *v += t * m;
        }
    }
}

/// In-place complex LU with partial pivoting in split storage: real parts in `ar`, imaginary
/// parts in `ai`, both column-major n x n (as Hairer's DECC). The split layout lets the
/// compiler vectorise the rank-1 updates, which interleaved `Complex<f64>` does not. The
/// multipliers are stored negated below the diagonal and the diagonal holds the reciprocal
/// pivots. Returns false on a zero or non-finite pivot.
pub(super) fn lu_factor_split(n: usize, ar: &mut [f64], ai: &mut [f64], piv: &mut [usize]) -> bool {
    for k in 0..n {
        let ck = k * n;
        let mut p = k;
        let mut pmax = ar[ck + k].abs() + ai[ck + k].abs();
        for i in k + 1..n {
            let m = ar[ck + i].abs() + ai[ck + i].abs();
            if m > pmax {
                p = i;
                pmax = m;
            }
        }
        piv[k] = p;
        if !(pmax > 0.0 && pmax.is_finite()) {
            return false;
        }
        if p != k {
            ar.swap(ck + p, ck + k);
            ai.swap(ck + p, ck + k);
        }
        // Reciprocal of the pivot, scaled against overflow of re^2 + im^2.
        let (pr, pi) = (ar[ck + k] / pmax, ai[ck + k] / pmax);
        let den = (pr * pr + pi * pi) * pmax;
        let (ir, ii) = (pr / den, -pi / den);
        ar[ck + k] = ir;
        ai[ck + k] = ii;
        let (lr, rr) = ar.split_at_mut(ck + n);
        let (li, ri) = ai.split_at_mut(ck + n);
        let mr = &mut lr[ck + k + 1..];
        let mi = &mut li[ck + k + 1..];
        for (vr, vi) in mr.iter_mut().zip(mi.iter_mut()) {
            let (xr, xi) = (*vr, *vi);
            *vr = -(xr * ir - xi * ii);
            *vi = -(xr * ii + xi * ir);
        }
        let (mr, mi) = (&*mr, &*mi);
        for (cr, ci) in rr.chunks_exact_mut(n).zip(ri.chunks_exact_mut(n)) {
            if p != k {
                cr.swap(p, k);
                ci.swap(p, k);
            }
            let (tr, ti) = (cr[k], ci[k]);
            for (((vr, vi), &mr), &mi) in cr[k + 1..]
                .iter_mut()
                .zip(ci[k + 1..].iter_mut())
                .zip(mr)
                .zip(mi)
            {
                *vr += tr * mr - ti * mi;
                *vi += tr * mi + ti * mr;
            }
        }
    }
    true
}

/// Solves A (x_re + i x_im) = b_re + i b_im in place with the factors of
/// [`lu_factor_split`].
pub(super) fn lu_solve_split(
    n: usize,
    ar: &[f64],
    ai: &[f64],
    piv: &[usize],
    br: &mut [f64],
    bi: &mut [f64],
) {
    for k in 0..n {
        let p = piv[k];
        if p != k {
            br.swap(p, k);
            bi.swap(p, k);
        }
        let (tr, ti) = (br[k], bi[k]);
        let cr = &ar[k * n + k + 1..k * n + n];
        let ci = &ai[k * n + k + 1..k * n + n];
        for (((vr, vi), &mr), &mi) in br[k + 1..n]
            .iter_mut()
            .zip(bi[k + 1..n].iter_mut())
            .zip(cr)
            .zip(ci)
        {
            *vr += tr * mr - ti * mi;
            *vi += tr * mi + ti * mr;
        }
    }
    for k in (0..n).rev() {
        let (dr, di) = (ar[k * n + k], ai[k * n + k]);
        let (xr, xi) = (br[k], bi[k]);
        let (yr, yi) = (xr * dr - xi * di, xr * di + xi * dr);
        br[k] = yr;
        bi[k] = yi;
        let (tr, ti) = (-yr, -yi);
        let cr = &ar[k * n..k * n + k];
        let ci = &ai[k * n..k * n + k];
        for (((vr, vi), &mr), &mi) in br[..k].iter_mut().zip(bi[..k].iter_mut()).zip(cr).zip(ci) {
            *vr += tr * mr - ti * mi;
            *vi += tr * mi + ti * mr;
        }
    }
}

#[cfg(test)]
// Tests index several parallel arrays (solution, reference) by component.
#[allow(clippy::needless_range_loop, clippy::excessive_precision)]
mod tests {
    use super::*;

    // RADAU5's γ, α, β (`radau5.rs`), as realistic shifts of the factorised matrices: the
    // tests use nothing of the layers above (the benchmark `radau` compiles this file).
    const GAMMA: f64 = 3.637_834_252_744_495_732_208_418_513_577_775_797_946;
    const ALPHA: f64 = 2.681_082_873_627_752_133_895_790_743_211_112_101_027;
    const BETA: f64 = 3.050_430_199_247_410_569_426_377_624_787_567_904_441;

    #[test]
    fn lu_real_and_complex_match_nalgebra() {
        let n = 7;
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        let m = DMatrix::from_fn(n, n, |_, _| rnd());
        let rhs = DVector::from_fn(n, |_, _| rnd());
        let mut a = m.as_slice().to_vec();
        let mut piv = vec![0; n];
        assert!(lu_factor(n, &mut a, &mut piv));
        let mut x = rhs.as_slice().to_vec();
        lu_solve(n, &a, &piv, &mut x);
        let xr = m.clone().lu().solve(&rhs).unwrap();
        for i in 0..n {
            assert!((x[i] - xr[i]).abs() < 1e-12);
        }
        let mc = DMatrix::from_fn(n, n, |_, _| Complex::new(rnd(), rnd()));
        let rc = DVector::from_fn(n, |_, _| Complex::new(rnd(), rnd()));
        let mut a = mc.as_slice().to_vec();
        assert!(lu_factor(n, &mut a, &mut piv));
        let mut x = rc.as_slice().to_vec();
        lu_solve(n, &a, &piv, &mut x);
        let res = &mc * DVector::from_vec(x) - &rc;
        assert!(res.iter().all(|r| r.norm() < 1e-12));
        // The split-storage complex LU used by the solver.
        let mut ar: Vec<f64> = mc.iter().map(|c| c.re).collect();
        let mut ai: Vec<f64> = mc.iter().map(|c| c.im).collect();
        assert!(lu_factor_split(n, &mut ar, &mut ai, &mut piv));
        let mut br: Vec<f64> = rc.iter().map(|c| c.re).collect();
        let mut bi: Vec<f64> = rc.iter().map(|c| c.im).collect();
        lu_solve_split(n, &ar, &ai, &piv, &mut br, &mut bi);
        let x = DVector::from_fn(n, |i, _| Complex::new(br[i], bi[i]));
        let res = &mc * x - &rc;
        assert!(res.iter().all(|r| r.norm() < 1e-12), "{res}");
        let mut zr = vec![0.0; 4];
        let mut zi = vec![0.0; 4];
        assert!(!lu_factor_split(2, &mut zr, &mut zi, &mut piv));
        // Singular matrices are reported.
        let mut s = vec![1.0, 2.0, 2.0, 4.0];
        assert!(!lu_factor(2, &mut s, &mut piv));
    }

    #[test]
    fn reduced_newton_systems_equal_the_full_ones() {
        // J of a second-order system with n = 7, m1 = 3: top rows [0 | I 0].
        let (n, m1) = (7, 3);
        let mut jac = DMatrix::from_fn(n, n, |i, j| ((3 * i + 7 * j) % 11) as f64 / 5.0 - 1.0);
        for i in 0..m1 {
            for j in 0..n {
                jac[(i, j)] = if j == m1 + i { 1.0 } else { 0.0 };
            }
        }
        let (gamma, alpha, beta) = (GAMMA / 0.01, ALPHA / 0.01, BETA / 0.01);
        let mut full = Factors::new(n, 0);
        let mut reduced = Factors::new(n, m1);
        assert!(full.factorize(&jac, gamma, alpha, beta));
        assert!(reduced.factorize(&jac, gamma, alpha, beta));
        let b: Vec<f64> = (0..n).map(|i| (i as f64 * 0.7).sin()).collect();
        let c: Vec<f64> = (0..n).map(|i| (i as f64 * 1.3).cos()).collect();
        let (mut x1, mut x2) = (b.clone(), b.clone());
        full.solve_real(&mut x1);
        reduced.solve_real(&mut x2);
        let (mut r1, mut i1, mut r2, mut i2) = (b.clone(), c.clone(), b.clone(), c.clone());
        full.solve_complex(&mut r1, &mut i1);
        reduced.solve_complex(&mut r2, &mut i2);
        for k in 0..n {
            assert!(
                (x1[k] - x2[k]).abs() < 1e-12 * x1[k].abs().max(1e-3),
                "real {k}"
            );
            assert!(
                (r1[k] - r2[k]).abs() < 1e-12 * r1[k].abs().max(1e-3),
                "re {k}"
            );
            assert!(
                (i1[k] - i2[k]).abs() < 1e-12 * i1[k].abs().max(1e-3),
                "im {k}"
            );
        }
        // And they solve the systems: (γ I − J) x = b.
        let e1 = DMatrix::identity(n, n) * gamma - &jac;
        let residual = &e1 * DVector::from_vec(x2) - DVector::from_vec(b);
        assert!(residual.amax() < 1e-12 * gamma);
    }
}
