//! The initial state: the quasi-static balance of the modes, the stable root of the
//! clearance link, the contact model's start pressed along the joint force.

use super::*;

/// Balanced free coordinates at time `t` for given rates: solve `Q_k(t, y, ẏ) = 0` (the
/// generalised force, so that `ÿ_k = 0`) for the coordinates `k` with `free[k]`, the others
/// held at `guess`. Newton's method on the forces rather than on the accelerations avoids
/// the mass matrix, whose clearance-link row is nearly singular (the link is light).
pub(super) fn balance(
    sys: &mut ConstantSpeed,
    t: f64,
    ydot: &[f64],
    guess: &[f64],
    scale: &[f64],
    free: &[bool],
) -> Result<Vec<f64>, SimulationError> {
    let fail = |reason: String| SimulationError::QuasiStatic { t, reason };
    let kin_err = |e: KinematicsError| fail(e.to_string());
    let idx: Vec<usize> = (0..guess.len()).filter(|&k| free[k]).collect();
    let m = idx.len();
    let mut y = guess.to_vec();
    if m == 0 {
        return Ok(y);
    }
    let mut jac = DMatrix::zeros(m, m);
    for _ in 0..30 {
        let forces =
            |sys: &mut ConstantSpeed, y: &[f64]| -> Result<DVector<f64>, SimulationError> {
                sys.evaluate(t, y, ydot).map_err(kin_err)?;
                Ok(DVector::from_iterator(
                    m,
                    idx.iter().map(|&k| sys.eom.force[1 + k]),
                ))
            };
        let f = forces(sys, &y)?;
        for (c, &j) in idx.iter().enumerate() {
            let delta = 1e-6 * scale[j].max(y[j].abs());
            let saved = y[j];
            y[j] += delta;
            let fp = forces(sys, &y)?;
            y[j] = saved;
            jac.set_column(c, &((fp - &f) / delta));
        }
        let step = jac
            .clone()
            .lu()
            .solve(&(-f))
            .ok_or_else(|| fail("the balance equations are singular".into()))?;
        let mut size: f64 = 0.0;
        for (c, &j) in idx.iter().enumerate() {
            y[j] += step[c];
            size = size.max(step[c].abs() / scale[j]);
        }
        if !size.is_finite() {
            return Err(fail("Newton's method diverged".into()));
        }
        if size < 1e-12 {
            return Ok(y);
        }
    }
    Err(fail(
        "Newton's method did not converge in 30 iterations".into(),
    ))
}

/// The stable root of the clearance-link equation `α̈2 = 0` at `t`, the other free
/// coordinates held: scan 72 angles for a sign change of `α̈2` from + to − (a restoring
/// moment: the link in tension along the joint force), refine by bisection.
/// `k` is the link angle's index in `y`, `key` the joint's keys (`joint`).
pub(super) fn stable_clearance_angle(
    sys: &mut ConstantSpeed,
    t: f64,
    (y, ydot): (&[f64], &[f64]),
    k: usize,
    key: &str,
) -> Result<f64, SimulationError> {
    let mut y = y.to_vec();
    let mut alpha_acc = |sys: &mut ConstantSpeed, alpha: f64| -> Result<f64, SimulationError> {
        y[k] = alpha;
        sys.evaluate(t, &y, ydot)
            .map_err(|source| SimulationError::Kinematics { t, source })?;
        Ok(sys.accel[k])
    };
    const SAMPLES: usize = 72;
    let angle = |k: usize| 2.0 * PI * k as f64 / SAMPLES as f64;
    let values: Vec<f64> = (0..=SAMPLES)
        .map(|k| alpha_acc(sys, angle(k)))
        .collect::<Result<_, _>>()?;
    let bracket = (0..SAMPLES)
        .filter(|&k| values[k] > 0.0 && values[k + 1] <= 0.0)
        .max_by(|&a, &b| {
            (values[a] - values[a + 1]).total_cmp(&(values[b] - values[b + 1]))
        })
        .ok_or_else(|| SimulationError::QuasiStatic {
            t,
            reason: format!("the clearance link has no stable angle (no restoring joint force); give {key}.initial_angle"),
        })?;
    let (mut lo, mut hi) = (angle(bracket), angle(bracket + 1));
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if alpha_acc(sys, mid)? > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(0.5 * (lo + hi))
}

/// Initial `(y, ẏ)` by the rules of the model: the clearance link (if any) turning with the
/// crank at its stable quasi-static angle (or as given), the modes quasi-static or
/// undeformed.
pub(super) fn initial_state(
    sys: &mut ConstantSpeed,
) -> Result<(Vec<f64>, Vec<f64>), SimulationError> {
    let ny = sys.free_coordinates();
    let model = sys.eom.model();
    let nj = sys.eom.layout().joint;
    let omega = model.drive.speed;
    let mut y = vec![0.0; ny];
    let mut ydot = vec![0.0; ny];
    let mut free = vec![false; ny];
    // Coordinates whose rate is that of the balanced solution (the clearance link's is
    // the crank's, by its own rule).
    let mut balanced_rate = vec![false; ny];
    if model.initial_deflection == InitialDeflection::Explicit {
        // The modal coordinates follow the joint's, body by body.
        let modal = model
            .initial_modes
            .iter()
            .flat_map(|m| m.coordinates.iter().zip(&m.rates));
        for (k, (&q, &rate)) in (nj..ny).zip(modal) {
            y[k] = q;
            ydot[k] = rate;
        }
    }
    for (site, joint) in model.joint_laws.iter().enumerate() {
        // The joint law's coordinates in y (which starts at x[1]).
        let k = sys.eom.layout().joint_start[site] - 1;
        let key = model.joint_key(site);
        match &joint.law {
            JointModel::ClearanceLink(link) => {
                ydot[k] = link.initial_rate.unwrap_or(omega);
                match link.initial_angle {
                    Some(a) => y[k] = a,
                    None => {
                        y[k] = stable_clearance_angle(sys, 0.0, (&y, &ydot), k, &key)?;
                        free[k] = true;
                    }
                }
            }
            JointModel::Contact(contact) if contact.start_in_contact => {
                // Pressed along the ideal joints' force, at its Hertz penetration.
                let ideal = model.ideal_rigid_counterpart();
                let mut reference = ConstantSpeed::new(&ideal);
                reference
                    .evaluate(0.0, &[], &[])
                    .map_err(|source| SimulationError::Kinematics { t: 0.0, source })?;
                let force = reference.eom.joint_forces(&reference.x, &[0.0])[joint.at];
                let magnitude = force.norm();
                if magnitude.is_nan() || magnitude <= 0.0 {
                    return Err(SimulationError::QuasiStatic {
                        t: 0.0,
                        reason: format!(
                            "no joint force presses the journal; use {key}.initial = \"centred\""
                        ),
                    });
                }
                let u = -force / magnitude;
                let delta = (magnitude / contact.stiffness).powf(2.0 / 3.0);
                y[k] = (contact.clearance + delta) * u.x;
                y[k + 1] = (contact.clearance + delta) * u.y;
                for i in [k, k + 1] {
                    free[i] = true;
                    balanced_rate[i] = true;
                }
                sys.eom.contacts[site] = ContactState {
                    active: true,
                    approach_speed: contact.min_approach_speed,
                };
            }
            _ => {}
        }
    }
    let quasi_static = model.initial_deflection == InitialDeflection::QuasiStatic;
    for k in nj..ny {
        free[k] = quasi_static;
        balanced_rate[k] = quasi_static;
    }
    let scale = sys.state_scale();
    let scale = &scale.as_slice()[..ny];
    y = balance(sys, 0.0, &ydot, &y, scale, &free)?;
    if balanced_rate.iter().any(|b| *b) && omega != 0.0 {
        let h = 1e-4 * 2.0 * PI / omega.abs();
        for _ in 0..2 {
            let plus = balance(sys, h, &ydot, &y, scale, &free)?;
            let minus = balance(sys, -h, &ydot, &y, scale, &free)?;
            for k in (0..ny).filter(|&k| balanced_rate[k]) {
                ydot[k] = (plus[k] - minus[k]) / (2.0 * h);
            }
            y = balance(sys, 0.0, &ydot, &y, scale, &free)?;
        }
    }
    Ok((y, ydot))
}
