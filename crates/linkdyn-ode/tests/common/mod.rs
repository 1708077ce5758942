//! Systems and helpers that the integration tests of the Radau IIA solvers share (and the
//! benchmark `radau`): a system given by closures, tolerances, a run to an end time, Van
//! der Pol's oscillator, a forced linear equation with an analytic Jacobian and a chain of
//! oscillators. Each test crate uses some of them.
#![allow(dead_code)]

use linkdyn_ode::{OdeSystem, Radau5, RadauOptions, SolverError, SolverStats};
use nalgebra::{DMatrix, DVector};

/// A system given by closures.
pub struct FnSystem<F> {
    pub n: usize,
    pub f: F,
}

impl<F> OdeSystem for FnSystem<F>
where
    F: FnMut(f64, &DVector<f64>, &mut DVector<f64>) -> Result<(), String>,
{
    fn dimension(&self) -> usize {
        self.n
    }
    fn rhs(&mut self, t: f64, x: &DVector<f64>, dxdt: &mut DVector<f64>) -> Result<(), String> {
        (self.f)(t, x, dxdt)
    }
}

pub fn sys<F>(n: usize, f: F) -> FnSystem<F>
where
    F: FnMut(f64, &DVector<f64>, &mut DVector<f64>) -> Result<(), String>,
{
    FnSystem { n, f }
}

pub fn opts(rtol: f64, atol: f64) -> RadauOptions {
    RadauOptions {
        rtol,
        atol,
        ..RadauOptions::default()
    }
}

pub fn run_to<S: OdeSystem>(s: &mut Radau5<S>, t_end: f64) -> Result<(), SolverError> {
    while s.t() < t_end {
        s.step(t_end)?;
    }
    Ok(())
}

/// Van der Pol in Hairer's scaled form, eps = 1e-6 (mu = 1000), y(0) = (2, 0),
/// on [0, 2].
pub fn van_der_pol(rtol: f64, atol: f64) -> (DVector<f64>, SolverStats) {
    let eps = 1e-6;
    let system = sys(2, move |_, y, d| {
        d[0] = y[1];
        d[1] = ((1.0 - y[0] * y[0]) * y[1] - y[0]) / eps;
        Ok(())
    });
    let o = RadauOptions {
        initial_step: Some(1e-6),
        ..opts(rtol, atol)
    };
    let mut s = Radau5::new(system, 0.0, DVector::from_vec(vec![2.0, 0.0]), o).unwrap();
    run_to(&mut s, 2.0).unwrap();
    (s.state().clone(), s.stats())
}

/// y' = -y + sin t with an analytic Jacobian.
#[derive(Default)]
pub struct Forced {
    pub jac_calls: usize,
}
impl OdeSystem for Forced {
    fn dimension(&self) -> usize {
        1
    }
    fn rhs(&mut self, t: f64, x: &DVector<f64>, d: &mut DVector<f64>) -> Result<(), String> {
        d[0] = -x[0] + t.sin();
        Ok(())
    }
    fn jacobian(
        &mut self,
        _: f64,
        _: &DVector<f64>,
        _: &DVector<f64>,
        j: &mut DMatrix<f64>,
    ) -> bool {
        self.jac_calls += 1;
        j[(0, 0)] = -1.0;
        true
    }
}

/// Chain of 10 unit masses between walls with springs k_j (stiffness ratio ~1e4),
/// undamped: 20 states, frequencies from ~3 to ~900 rad/s.
pub struct Chain {
    pub k: Vec<f64>,
}
impl Chain {
    pub fn new() -> Self {
        Chain {
            k: (0..11)
                .map(|j| 10.0 * 10f64.powf(4.0 * j as f64 / 10.0))
                .collect(),
        }
    }
}
impl OdeSystem for Chain {
    fn dimension(&self) -> usize {
        20
    }
    fn rhs(&mut self, _: f64, x: &DVector<f64>, d: &mut DVector<f64>) -> Result<(), String> {
        let m = 10;
        for i in 0..m {
            let left = if i == 0 { 0.0 } else { x[i - 1] };
            let right = if i + 1 == m { 0.0 } else { x[i + 1] };
            d[i] = x[m + i];
            d[m + i] = self.k[i] * (left - x[i]) + self.k[i + 1] * (right - x[i]);
        }
        Ok(())
    }
}
