//! What a fit compares: statistics of the current over each crank revolution that do not
//! depend on where in the revolution the record starts, nor on a constant offset of the
//! sensor, and that converge where single impacts do not (docs/contact-convergence.md):
//! with `m` the revolution's mean current and `a = |i − m|`, the rms of `a` and its 50, 90
//! and 99 % quantiles.

/// The statistics of one revolution: rms, p50, p90, p99 of `|i − mean|` (A).
pub type Stats = [f64; 4];

/// Their names, in [`Stats`] order.
pub const NAMES: [&str; 4] = ["rms", "p50", "p90", "p99"];

/// The statistics of each whole revolution of the samples `current` (every `dt` s)
/// after the first `skip` s, a revolution lasting `period` s.
pub fn per_revolution(current: &[f64], dt: f64, period: f64, skip: f64) -> Vec<Stats> {
    let per = (period / dt).round() as usize;
    let first = (skip / dt).round() as usize;
    if per < 4 || first >= current.len() {
        return Vec::new();
    }
    current[first..]
        .chunks_exact(per)
        .map(revolution_stats)
        .collect()
}

fn revolution_stats(window: &[f64]) -> Stats {
    let mean = window.iter().sum::<f64>() / window.len() as f64;
    let mut a: Vec<f64> = window.iter().map(|i| (i - mean).abs()).collect();
    let rms = (a.iter().map(|x| x * x).sum::<f64>() / a.len() as f64).sqrt();
    a.sort_by(f64::total_cmp);
    let q = |p: f64| a[((p * a.len() as f64).ceil() as usize).clamp(1, a.len()) - 1];
    [rms, q(0.5), q(0.9), q(0.99)]
}

/// The mean and the covariance of a sample of statistics.
pub fn moments(sample: &[Stats]) -> (Stats, [[f64; 4]; 4]) {
    let n = sample.len().max(1) as f64;
    let mut mean = [0.0; 4];
    for s in sample {
        for k in 0..4 {
            mean[k] += s[k] / n;
        }
    }
    let mut cov = [[0.0; 4]; 4];
    let dof = (sample.len().max(2) - 1) as f64;
    for s in sample {
        for a in 0..4 {
            for b in 0..4 {
                cov[a][b] += (s[a] - mean[a]) * (s[b] - mean[b]) / dof;
            }
        }
    }
    (mean, cov)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A sine of amplitude A: rms A/√2, median |sin| A sin(π/4), whatever the phase and
    /// the offset of the window.
    #[test]
    fn a_sines_statistics_are_its_closed_forms_at_any_phase_and_offset() {
        let (dt, period, amplitude) = (1e-4, 0.5, 3.0);
        for (phase, offset) in [(0.0, 0.0), (1.1, 0.7), (2.9, -5.0)] {
            let i: Vec<f64> = (0..20_000)
                .map(|k| {
                    offset
                        + amplitude
                            * (2.0 * std::f64::consts::PI * k as f64 * dt / period + phase).sin()
                })
                .collect();
            let s = per_revolution(&i, dt, period, 0.0);
            assert_eq!(s.len(), 4);
            for r in &s {
                assert!((r[0] - amplitude / 2f64.sqrt()).abs() < 1e-9, "{r:?}");
                let median = amplitude * (std::f64::consts::PI / 4.0).sin();
                assert!((r[1] - median).abs() < 2e-3, "{r:?}");
                assert!((r[3] - amplitude).abs() < 2e-3, "{r:?}");
            }
        }
    }
}
