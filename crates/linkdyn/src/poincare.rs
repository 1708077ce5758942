//! The Poincaré (stroboscopic) section of a run and what it says about the response:
//! periodic with k points, quasi-periodic, or chaotic.
//!
//! A run records its outputs each time the crank passes `analysis.poincare_angle`
//! (mod 2π), after `analysis.discard_cycles` revolutions of transient. The classifier
//! works on the state part of the section (crank rate, current, the joint's coordinates,
//! the modal coordinates), each coordinate scaled by its range over the whole run, so
//! that the test is relative to the size of the motion:
//!
//! 1. **periodic-k**: the smallest `k ≤ n/3` for which every point repeats after `k`
//!    revolutions, `max_i |p_{i+k} − p_i| ≤ tol`, with `tol` = [`PERIODIC_TOLERANCE`] of
//!    each coordinate's range (the integrator's default tolerance is 1e-8 of the state's
//!    scale: a periodic orbit repeats far inside `tol`; an impact sequence that does not
//!    repeat leaves points apart by a sizeable share of the range).
//! 2. otherwise the **0–1 test for chaos** of Gottwald and Melbourne (2004; the
//!    implementation of 2009: the correlation method with the oscillatory term removed,
//!    the median over 100 frequencies c ∈ (π/5, 4π/5)) on the section's first principal
//!    observable (the coordinate of largest scaled spread): `K` near 1 for chaotic
//!    dynamics, near 0 for regular (quasi-periodic) ones; `K > `[`CHAOS_THRESHOLD`] is
//!    **chaotic**, else **quasi-periodic**. It needs [`MIN_POINTS_01`] points or more;
//!    with fewer the response is **undetermined** (a run too short for the question).

use serde::Serialize;

/// Largest distance, as a share of each coordinate's range over the run, between points
/// that count as the same.
pub const PERIODIC_TOLERANCE: f64 = 1e-3;

/// `K` of the 0–1 test above which the response is chaotic.
pub const CHAOS_THRESHOLD: f64 = 0.5;

/// Fewest section points for the 0–1 test.
pub const MIN_POINTS_01: usize = 40;

/// Largest period looked for.
pub const MAX_PERIOD: usize = 64;

/// The response read from a Poincaré section.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Response {
    /// `periodic-k`, `quasi-periodic`, `chaotic` or `undetermined`.
    pub class: String,
    /// `k` of a periodic response.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub period: Option<usize>,
    /// Section points used (after the transient).
    pub points: usize,
    /// `K` of the 0–1 test, when it ran.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub zero_one_k: Option<f64>,
    /// Largest distance between a point and the one `period` revolutions later, as a
    /// share of the coordinates' ranges (for a periodic response).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub closure: Option<f64>,
}

/// Classify the section `points` (each a vector of coordinates already scaled by their
/// ranges, see the module docs).
pub fn classify(points: &[Vec<f64>]) -> Response {
    let n = points.len();
    let distance = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
    };
    for k in 1..=MAX_PERIOD.min(n / 3) {
        let closure = (0..n - k)
            .map(|i| distance(&points[i], &points[i + k]))
            .fold(0.0f64, f64::max);
        if closure <= PERIODIC_TOLERANCE {
            return Response {
                class: format!("periodic-{k}"),
                period: Some(k),
                points: n,
                zero_one_k: None,
                closure: Some(closure),
            };
        }
    }
    if n < MIN_POINTS_01 {
        return Response {
            class: "undetermined".into(),
            period: None,
            points: n,
            zero_one_k: None,
            closure: None,
        };
    }
    let dims = points.first().map_or(0, Vec::len);
    let spread = |d: usize| {
        let (lo, hi) = points
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| {
                (l.min(p[d]), h.max(p[d]))
            });
        hi - lo
    };
    let main = (0..dims)
        .max_by(|a, b| spread(*a).total_cmp(&spread(*b)))
        .unwrap_or(0);
    let series: Vec<f64> = points.iter().map(|p| p[main]).collect();
    let k = zero_one_test(&series);
    Response {
        class: if k > CHAOS_THRESHOLD {
            "chaotic".into()
        } else {
            "quasi-periodic".into()
        },
        period: None,
        points: n,
        zero_one_k: Some(k),
        closure: None,
    }
}

/// The 0–1 test's `K` of a scalar series (Gottwald & Melbourne 2009): the median over
/// 100 frequencies `c` of the correlation of `n` with the modified mean-square
/// displacement `D_c(n)` of the translation variables, `n ≤ N/10`.
pub fn zero_one_test(phi: &[f64]) -> f64 {
    let big_n = phi.len();
    let n_cut = (big_n / 10).max(2);
    let mean = phi.iter().sum::<f64>() / big_n as f64;
    let e2 = mean * mean;
    let mut ks: Vec<f64> = (0..100)
        .map(|m| {
            // Deterministic frequencies spread over (π/5, 4π/5), avoiding resonances.
            let c =
                std::f64::consts::PI * (0.2 + 0.6 * ((m as f64 + 0.5) * 0.618_033_988_75).fract());
            let (mut p, mut q) = (vec![0.0; big_n + 1], vec![0.0; big_n + 1]);
            for j in 0..big_n {
                let a = (j + 1) as f64 * c;
                p[j + 1] = p[j] + phi[j] * a.cos();
                q[j + 1] = q[j] + phi[j] * a.sin();
            }
            let ns: Vec<f64> = (1..=n_cut).map(|n| n as f64).collect();
            let d: Vec<f64> = (1..=n_cut)
                .map(|n| {
                    let count = big_n - n;
                    let msd = (1..=count)
                        .map(|j| {
                            let dp = p[j + n] - p[j];
                            let dq = q[j + n] - q[j];
                            dp * dp + dq * dq
                        })
                        .sum::<f64>()
                        / count as f64;
                    let v_osc = e2 * (1.0 - (n as f64 * c).cos()) / (1.0 - c.cos());
                    msd - v_osc
                })
                .collect();
            correlation(&ns, &d)
        })
        .collect();
    ks.sort_by(f64::total_cmp);
    ks[ks.len() / 2]
}

fn correlation(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (a, b) in x.iter().zip(y) {
        sxy += (a - mx) * (b - my);
        sxx += (a - mx) * (a - mx);
        syy += (b - my) * (b - my);
    }
    if sxx == 0.0 || syy == 0.0 {
        return 0.0;
    }
    sxy / (sxx * syy).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn logistic(r: f64, n: usize) -> Vec<Vec<f64>> {
        let mut x = 0.3;
        for _ in 0..1000 {
            x = r * x * (1.0 - x);
        }
        (0..n)
            .map(|_| {
                x = r * x * (1.0 - x);
                vec![x]
            })
            .collect()
    }

    /// The logistic map: chaotic at r = 4 and 3.9, period 2 at 3.2, 4 at 3.5 (its
    /// bifurcation sequence), and a quasi-periodic rotation by the golden ratio is
    /// regular: K near 0.
    #[test]
    fn the_classifier_knows_periodic_quasi_periodic_and_chaotic() {
        for r in [4.0, 3.9] {
            let c = classify(&logistic(r, 500));
            assert_eq!(c.class, "chaotic", "r = {r}: {c:?}");
            assert!(c.zero_one_k.unwrap() > 0.9, "r = {r}: {c:?}");
        }
        assert_eq!(classify(&logistic(3.2, 200)).class, "periodic-2");
        assert_eq!(classify(&logistic(3.5, 200)).class, "periodic-4");
        assert_eq!(classify(&logistic(2.8, 200)).class, "periodic-1");
        let golden = 0.618_033_988_749_895;
        let rotation: Vec<Vec<f64>> = (0..500)
            .map(|j| {
                let a = 2.0 * std::f64::consts::PI * golden * j as f64;
                vec![a.cos(), 0.5 * a.sin()]
            })
            .collect();
        let c = classify(&rotation);
        assert_eq!(c.class, "quasi-periodic", "{c:?}");
        assert!(c.zero_one_k.unwrap() < 0.2, "{c:?}");
        // A constructed 5-periodic sequence with noise far below the tolerance.
        let five: Vec<Vec<f64>> = (0..100)
            .map(|j| vec![[0.1, 0.7, 0.3, 0.9, 0.5][j % 5] + 1e-9 * (j as f64).sin()])
            .collect();
        let c = classify(&five);
        assert_eq!((c.class.as_str(), c.period), ("periodic-5", Some(5)));
        assert!(classify(&logistic(4.0, 20)).class == "undetermined");
    }
}
