//! Checks of the assembled equations of motion that do not involve the integrator.
use linkdyn::link::frame;
use linkdyn::mechanism::Template;
use linkdyn::model::Model;
use linkdyn::scenario::Scenario;
use linkdyn::simulation::ConstantSpeed;

/// A flexible model with different mode counts per link and some damping.
fn model() -> Model {
    let mut s = Scenario::flexible(2.37e3);
    s.links.crank.modes = 2;
    s.links.coupler.modes = 4;
    s.links.rocker.modes = 3;
    s.set_all_links(|l| l.modal_damping = 0.01);
    Model::new(&s).unwrap()
}

/// A deterministic state with large modal coordinates (mm) and rates (m/s), so that the
/// velocity-product terms are far above the tolerance of the checks.
fn state(n: usize, phase: f64) -> (Vec<f64>, Vec<f64>) {
    let y = (0..n)
        .map(|k| 3e-3 * ((k as f64 + 1.0) * 1.7 + phase).sin())
        .collect();
    let v = (0..n)
        .map(|k| 0.5 * ((k as f64 + 1.0) * 0.9 - phase).cos())
        .collect();
    (y, v)
}

/// Power balance along the flow: d(K + U)/dt = τ θ̇2 − P_diss, with d/dt taken by a
/// central difference of the energy between the states X ± h Ẋ (an O(h²) derivative,
/// h = 1e-8 s: the truncation error on the fastest mode (2e4 rad/s) is (hω)²/6 ≈ 7e-9 and
/// the round-off ≈ 1e-16 · E / h ≈ 1e-7 W, both below the 1e-7 relative tolerance). This tests every
/// velocity-product, gravity, stiffness and damping term of Q against M.
#[test]
fn energy_rate_equals_input_minus_dissipated_power() {
    let model = model();
    let mut sys = ConstantSpeed::new(&model);
    let n = sys.free_coordinates();
    for (k, t) in [0.0, 0.13, 0.41, 0.77].into_iter().enumerate() {
        let (y, v) = state(n, k as f64);
        sys.evaluate(t, &y, &v).unwrap();
        let acc = sys.accelerations().to_vec();
        let torque = sys.torque();
        let (x, xd) = sys.generalised();
        let (x, xd) = (x.to_vec(), xd.to_vec());
        let mut eom = linkdyn::dynamics::EquationsOfMotion::new(&model);
        let e_here = eom.energies(&x, &xd).unwrap();
        let input = torque * model.drive.speed - e_here.dissipation;
        let h = 1e-8;
        let mut energy_at = |sign: f64| {
            let yp: Vec<f64> = y.iter().zip(&v).map(|(a, b)| a + sign * h * b).collect();
            let vp: Vec<f64> = v.iter().zip(&acc).map(|(a, b)| a + sign * h * b).collect();
            sys.evaluate(t + sign * h, &yp, &vp).unwrap();
            let (x, xd) = sys.generalised();
            eom.energies(x, xd).unwrap().mechanical()
        };
        let rate = (energy_at(1.0) - energy_at(-1.0)) / (2.0 * h);
        let scale = input.abs().max(torque.abs() * model.drive.speed.abs());
        assert!(
            (rate - input).abs() < 1e-7 * scale,
            "t = {t}: dE/dt = {rate}, τω − P = {input}"
        );
    }
}

/// The assembled mass matrix equals Σ_j ∫ μ (∂r/∂x)ᵀ(∂r/∂x) ds + Σ_j (I_j − m_j L_j²/12)
/// (∂θ_j/∂x)ᵀ(∂θ_j/∂x), with ∂r/∂x from central differences of material-point positions
/// and 24-point Gauss–Legendre quadrature in s: independent of the closed-form shape
/// integrals and of the analytic chord Jacobians.
#[test]
fn mass_matrix_matches_quadrature_of_material_points() {
    let model = model();
    let mut sys = ConstantSpeed::new(&model);
    let n = sys.free_coordinates();
    let (y, v) = state(n, 0.3);
    sys.evaluate(0.2, &y, &v).unwrap();
    let (x, _) = sys.generalised();
    let x = x.to_vec();
    let mass = sys.equations().mass.clone();
    let layout = sys.equations().layout().clone();
    let dim = layout.len;

    // Positions of a material point of link j at chord fraction u, and the chord angle.
    let point = |xs: &[f64], j: usize, u: f64| -> (nalgebra::Vector2<f64>, f64) {
        // The closed-form two-circle closure, apart from the Newton solver of the run.
        let Template::FourBar(geometry) = &model.mechanism.template else {
            unreachable!("a four-bar")
        };
        let a = frame(xs[0]).0 * geometry.crank;
        let c = geometry.close(xs[0], a).unwrap();
        let link = &model.links()[j];
        let origin = [nalgebra::Vector2::zeros(), a, geometry.o4][j];
        let chord = [a, c - a, c - geometry.o4][j];
        let angle = chord.y.atan2(chord.x);
        let (e, nrm) = frame(angle);
        let s = u * link.length;
        let w = link.deflection(s, &xs[layout.modal(j)]);
        (origin + e * s + nrm * w, angle)
    };
    let (nodes, weights) = gauss_legendre(24);
    let h = 1e-6;
    let mut quad = nalgebra::DMatrix::<f64>::zeros(dim, dim);
    for j in 0..3 {
        let link = &model.links()[j];
        let mu = link.mass / link.length;
        let rotary = link.inertia - link.mass * link.length.powi(2) / 12.0;
        for (node, weight) in nodes.iter().zip(&weights) {
            let u = 0.5 * (node + 1.0);
            let ds = 0.5 * weight * link.length;
            let mut dr = vec![nalgebra::Vector2::zeros(); dim];
            let mut dth = vec![0.0; dim];
            for a in 0..dim {
                let mut xp = x.clone();
                let mut xm = x.clone();
                xp[a] += h;
                xm[a] -= h;
                let (rp, tp) = point(&xp, j, u);
                let (rm, tm) = point(&xm, j, u);
                dr[a] = (rp - rm) / (2.0 * h);
                dth[a] = (tp - tm) / (2.0 * h);
            }
            for a in 0..dim {
                for b in 0..dim {
                    quad[(a, b)] += mu * ds * dr[a].dot(&dr[b]);
                    if node == &nodes[0] {
                        quad[(a, b)] += rotary * dth[a] * dth[b];
                    }
                }
            }
        }
    }
    let err = (&mass - &quad).abs().max();
    // Central differences with h = 1e-6 are accurate to ~1e-10 relative; the quadrature
    // is exact to round-off for these sine products.
    assert!(
        err < 1e-8 * mass.abs().max(),
        "max |M − M_quad| = {err:e}\n{mass}\n{quad}"
    );
}

fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut nodes = vec![0.0; n];
    let mut weights = vec![0.0; n];
    for i in 0..n {
        let mut z = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, z);
            for k in 2..=n {
                let p2 = ((2 * k - 1) as f64 * z * p1 - (k - 1) as f64 * p0) / k as f64;
                p0 = p1;
                p1 = p2;
            }
            let dp = n as f64 * (z * p1 - p0) / (z * z - 1.0);
            let dz = p1 / dp;
            z -= dz;
            if dz.abs() < 1e-15 {
                let (mut p0, mut p1) = (1.0, z);
                for k in 2..=n {
                    let p2 = ((2 * k - 1) as f64 * z * p1 - (k - 1) as f64 * p0) / k as f64;
                    p0 = p1;
                    p1 = p2;
                }
                let dp = n as f64 * (z * p1 - p0) / (z * z - 1.0);
                weights[i] = 2.0 / ((1.0 - z * z) * dp * dp);
                break;
            }
        }
        nodes[i] = z;
    }
    (nodes, weights)
}
