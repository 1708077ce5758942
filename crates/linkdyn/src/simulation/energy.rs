//! The energy balance: the input work, the dissipated energy and the throughput as
//! quadratures along the run (the collocation formula of each step, or Gauss–Legendre and
//! Hermite rules on the samples), and the residual `r(t)`.

use super::record::Sample;
use crate::integration::{radau_b, RADAU_C};

/// The quadrature integrands at an instant (W): the drive's input power `τ θ̇2`, the power
/// dissipated inside the mechanism (damping, friction, contact hysteresis, copper), and
/// `|τ θ̇2|`, whose integral scales the residual.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(super) struct Powers {
    pub(super) input: f64,
    pub(super) dissipated: f64,
    pub(super) magnitude: f64,
}

/// The quadratures of [`Powers`] carried along the run (J).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(super) struct Work {
    /// The input work `∫ τ θ̇2 dt` (of the drive).
    pub(super) input: f64,
    /// The dissipated energy `∫ P_diss dt`.
    pub(super) dissipated: f64,
    /// The throughput `∫ |τ θ̇2| dt` (the scale of the residual).
    pub(super) throughput: f64,
}

impl Work {
    /// The energy balance's residual `r = W_in − W_diss − ΔE`, with `gained` the
    /// mechanical energy gained since the start, `ΔE` (J): zero for an exact run.
    pub(super) fn residual(&self, gained: f64) -> f64 {
        self.input - self.dissipated - gained
    }

    /// This work plus one collocation quadrature over a step of length `h`,
    /// `h Σ_i w_i p_i`, with `weights` and `stages` the weights and powers at the step's
    /// nodes.
    pub(super) fn plus_step(&self, h: f64, weights: &[f64], stages: &[Powers]) -> Work {
        Work {
            input: self.input + quadrature(h, weights, stages, |p| p.input),
            dissipated: self.dissipated + quadrature(h, weights, stages, |p| p.dissipated),
            throughput: self.throughput + quadrature(h, weights, stages, |p| p.magnitude),
        }
    }
}

/// `h Σ_i w_i power(p_i)` over a step's nodes.
fn quadrature(h: f64, weights: &[f64], stages: &[Powers], power: impl Fn(&Powers) -> f64) -> f64 {
    h * weights
        .iter()
        .zip(stages)
        .map(|(w, p)| w * power(p))
        .sum::<f64>()
}

/// The energy bookkeeping's output columns ([`crate::output`]): the energies, the work
/// quadratures and the residual.
pub fn energy_columns() -> Vec<crate::output::Declared> {
    [
        ("kinetic_energy", "kinetic energy K"),
        (
            "elastic_energy",
            "elastic energy of the links U_el (a contact's spring energy counts in the residual, not here)",
        ),
        ("gravitational_energy", "gravitational energy U_g"),
        ("input_work", "work done by the drive on the crank, ∫ τ θ̇2 dt"),
        ("dissipated_energy", "energy dissipated inside the mechanism"),
        (
            "energy_residual",
            "energy-balance residual ∫ τ θ̇2 dt − ∫ P_diss dt − [E(t) − E(0)]",
        ),
    ]
    .into_iter()
    .map(|(name, meaning)| crate::output::Declared::named(name, "J", meaning, "energy"))
    .collect()
}

/// Most stages of the collocation methods ([`crate::integration::Collocation`]).
pub(super) const MAX_STAGES: usize = 5;

/// `∫₀^θ ℓ_i(s) ds` for the Lagrange basis on the collocation nodes `nodes` (unused
/// entries 0): in closed form on the three Radau nodes, else by 3-point Gauss–Legendre
/// on `[0, θ]`, exact for the basis of up to six nodes (degree ≤ 5).
pub(super) fn collocation_weights(nodes: &[f64], theta: f64) -> [f64; MAX_STAGES] {
    let mut w = [0.0; MAX_STAGES];
    if nodes.len() == 3 {
        let c = RADAU_C;
        for i in 0..3 {
            let (j, k) = ((i + 1) % 3, (i + 2) % 3);
            let den = (c[i] - c[j]) * (c[i] - c[k]);
            w[i] = (theta.powi(3) / 3.0 - (c[j] + c[k]) * theta * theta / 2.0
                + c[j] * c[k] * theta)
                / den;
        }
        return w;
    }
    let r = (0.6f64).sqrt();
    let gauss = [(-r, 5.0 / 9.0), (0.0, 8.0 / 9.0), (r, 5.0 / 9.0)];
    for (i, wi) in w.iter_mut().enumerate().take(nodes.len()) {
        *wi = gauss
            .iter()
            .map(|&(x, g)| {
                let s = 0.5 * theta * (x + 1.0);
                let basis: f64 = (0..nodes.len())
                    .filter(|&j| j != i)
                    .map(|j| (s - nodes[j]) / (nodes[i] - nodes[j]))
                    .product();
                0.5 * theta * g * basis
            })
            .sum();
    }
    w
}

/// The weights of a whole step (`θ = 1`): Radau IIA's `b` for three stages.
pub(super) fn step_weights(nodes: &[f64]) -> [f64; MAX_STAGES] {
    if nodes.len() == 3 {
        let b = radau_b();
        [b[0], b[1], b[2], 0.0, 0.0]
    } else {
        collocation_weights(nodes, 1.0)
    }
}

/// The quadratures of a run sampled at its output times: the two-point Hermite rule on
/// each output interval, `∫ p dt ≈ h (p₀ + p₁)/2 + h² (ṗ₀ − ṗ₁)/12` (error `h⁵ p⁗/720`:
/// below 1e-12 relative for a crank-frequency signal at the default output step), with
/// `ṗ = τ̇ θ̇2` from the flow derivative of each sample; the trapezoid for the dissipation,
/// and for |p| across a sign change.
///
/// In the momentum form (the exponential integrator's runs, whose modes ring far above the
/// output rate) the input work is `ω (Δp_θ + ∫ g dt)`, `g = τ − dp_θ/dt`
/// ([`ConstantSpeed::crank_momentum`]): the modal accelerations, which carry the ringing
/// into τ, are integrated exactly by the momentum's difference, and the Hermite rule
/// integrates the slow rest `g`, with `ġ` from the backward three-point difference of the
/// samples (the trapezoid on the first interval).
#[derive(Default)]
pub(super) struct HermiteWork {
    pub(super) total: Work,
    previous: Option<(f64, Powers, f64)>,
    /// Momentum form: p_θ(0), ∫ g dt, and the last samples `(t, g, ġ)`, newest first.
    momentum_start: f64,
    momentum_integral: f64,
    recent: Vec<(f64, f64, f64)>,
    momentum_form: bool,
}

impl HermiteWork {
    pub(super) fn momentum_form() -> Self {
        HermiteWork {
            momentum_form: true,
            ..HermiteWork::default()
        }
    }

    pub(super) fn add(&mut self, t: f64, sample: &Sample) {
        let (p, p_rate) = sample.powers();
        if let Some((t0, p0, r0)) = self.previous {
            let h = t - t0;
            // The Hermite rule of one integrand, with `slope` = ṗ₀ − ṗ₁.
            let hermite = |a: f64, b: f64, slope: f64| 0.5 * h * (a + b) + h * h / 12.0 * slope;
            let slope = r0 - p_rate;
            let magnitude_slope = if p0.input.signum() == p.input.signum() {
                p0.input.signum() * slope
            } else {
                0.0
            };
            let total = &mut self.total;
            total.input += hermite(p0.input, p.input, slope);
            total.dissipated += hermite(p0.dissipated, p.dissipated, 0.0);
            total.throughput += hermite(p0.magnitude, p.magnitude, magnitude_slope);
            // |P| ≥ 0: a Hermite correction that would make an interval's throughput
            // negative (or halve it) means the power is not resolved by the samples (a
            // mode ringing far faster than the output step); the trapezoid is kept.
            let trapezoid = 0.5 * h * (p0.magnitude + p.magnitude);
            if (h * h / 12.0 * magnitude_slope).abs() > 0.5 * trapezoid {
                total.throughput -= h * h / 12.0 * magnitude_slope;
            }
        }
        if self.momentum_form {
            self.add_momentum_form(t, sample);
        }
        self.previous = Some((t, p, p_rate));
    }

    fn add_momentum_form(&mut self, t: f64, sample: &Sample) {
        let g = sample.torque - sample.momentum_rate;
        let slope = match self.recent.as_slice() {
            [] => {
                self.momentum_start = sample.crank_momentum;
                0.0
            }
            [(t1, g1, _)] => (g - g1) / (t - t1),
            [(t1, g1, _), (t2, g2, _), ..] => {
                // Second-order backward difference on a possibly uneven grid.
                let (h1, h2) = (t - t1, t1 - t2);
                g * (2.0 * h1 + h2) / (h1 * (h1 + h2)) - g1 * (h1 + h2) / (h1 * h2)
                    + g2 * h1 / (h2 * (h1 + h2))
            }
        };
        if let Some(&(t1, g1, s1)) = self.recent.first() {
            let h = t - t1;
            let correction = if self.recent.len() >= 2 {
                h * h / 12.0 * (s1 - slope)
            } else {
                0.0
            };
            self.momentum_integral += 0.5 * h * (g1 + g) + correction;
        }
        self.recent.insert(0, (t, g, slope));
        self.recent.truncate(2);
        let omega = sample.kinematics.rates[0];
        self.total.input =
            omega * (sample.crank_momentum - self.momentum_start + self.momentum_integral);
    }
}

/// Powers (input, dissipated, |input|) of the solver's last few right-hand-side
/// evaluations, by time. The energy quadrature of a step needs them at its three stages:
/// the solver evaluated there in its last Newton iteration (at the iterate before the
/// final correction, which the Newton test keeps far below the step's error tolerance)
/// and, for the last stage, at the new state itself. Reusing them saves three evaluations
/// per step, a third of all.
#[derive(Clone, Copy, Debug)]
pub(super) struct PowerHistory {
    entries: [(f64, Powers); 8],
    next: usize,
}

impl Default for PowerHistory {
    fn default() -> Self {
        PowerHistory {
            entries: [(f64::NAN, Powers::default()); 8],
            next: 0,
        }
    }
}

impl PowerHistory {
    pub(super) fn record(&mut self, t: f64, powers: Powers) {
        self.entries[self.next] = (t, powers);
        self.next = (self.next + 1) % self.entries.len();
    }

    /// The most recent entry at exactly `t`.
    pub(super) fn find(&self, t: f64) -> Option<Powers> {
        let n = self.entries.len();
        (1..=n)
            .map(|k| self.entries[(self.next + n - k) % n])
            .find(|(te, _)| *te == t)
            .map(|(_, p)| p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integration::RADAU9_C;

    /// The weights integrate every polynomial of degree below the number of nodes exactly
    /// (`∫₀^θ s^k ds = θ^{k+1}/(k+1)`), on three and on five nodes, and the whole step's
    /// are Radau IIA's `b` on three.
    #[test]
    fn collocation_weights_integrate_the_collocation_polynomials() {
        for nodes in [&RADAU_C[..], &RADAU9_C[..]] {
            for theta in [0.3, 0.77, 1.0] {
                let w = collocation_weights(nodes, theta);
                for k in 0..nodes.len() as i32 {
                    let quadrature: f64 = nodes.iter().zip(&w).map(|(c, w)| w * c.powi(k)).sum();
                    let exact = theta.powi(k + 1) / f64::from(k + 1);
                    assert!(
                        (quadrature - exact).abs() < 1e-14,
                        "{nodes:?} θ={theta} k={k}"
                    );
                }
            }
        }
        let b = radau_b();
        let w = step_weights(&RADAU_C);
        assert_eq!(&w[..3], &b[..]);
    }

    #[test]
    fn power_history_finds_the_newest_entry_at_a_time() {
        let input = |input| Powers {
            input,
            ..Powers::default()
        };
        let mut h = PowerHistory::default();
        assert_eq!(h.find(0.0), None);
        for k in 0..20 {
            // Two evaluations at each time, the second newer.
            h.record(k as f64, input(k as f64));
            h.record(k as f64, input(k as f64 + 0.5));
        }
        // Eight entries kept: times 16..19, the newer of each pair found.
        assert_eq!(h.find(19.0), Some(input(19.5)));
        assert_eq!(h.find(16.0), Some(input(16.5)));
        assert_eq!(h.find(15.0), None);
        assert_eq!(h.find(f64::NAN), None);
    }
}
