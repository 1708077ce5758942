//! The contact (free flight, impact, contact) model of the crank–coupler joint.
#[path = "common/runs.rs"]
mod runs;
use linkdyn::integration::{OdeSystem, Radau5, RadauOptions};
use linkdyn::joint::{ContactJoint, JointModel};
use linkdyn::model::Model;
use linkdyn::scenario::{ContactLaw, JointKind, JournalStart, Scenario};
use linkdyn::simulation::Run;
use nalgebra::DVector;
use runs::*;

fn contact(mut s: Scenario) -> Scenario {
    s.joint.model = JointKind::Contact;
    s
}

fn contact_joint(law: ContactLaw, restitution: f64) -> ContactJoint {
    let mut s = contact(Scenario::rigid());
    s.joint.contact_law = law;
    s.joint.restitution = restitution;
    match Model::new(&s).unwrap().joint().clone() {
        JointModel::Contact(c) => c,
        _ => unreachable!(),
    }
}

/// One body of mass m meeting the wall: m δ̈ = −F_n(δ, δ̇).
struct Impact {
    joint: ContactJoint,
    mass: f64,
    approach: f64,
}

impl OdeSystem for Impact {
    fn dimension(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, x: &DVector<f64>, dx: &mut DVector<f64>) -> Result<(), String> {
        dx[0] = x[1];
        dx[1] = -self.joint.normal_force(x[0], x[1], self.approach) / self.mass;
        Ok(())
    }
}

/// Rebound speed ratio of a single impact at normal speed `v` (1 kg on the steel joint's
/// Hertz stiffness), integrated to the exit (δ back to 0) at rtol 1e-10.
fn rebound_ratio(law: ContactLaw, restitution: f64, v: f64) -> f64 {
    let joint = contact_joint(law, restitution);
    let system = Impact {
        joint,
        mass: 1.0,
        approach: v,
    };
    let options = RadauOptions {
        rtol: 1e-10,
        atol: 1e-10,
        scale: Some(DVector::from_vec(vec![1e-6, v])),
        ..Default::default()
    };
    let mut solver = Radau5::new(system, 0.0, DVector::from_vec(vec![0.0, v]), options).unwrap();
    let mut x = DVector::zeros(2);
    loop {
        let t = solver.step(1.0).unwrap();
        if solver.state()[0] < 0.0 {
            // Bisect the exit on the dense output.
            let (mut lo, mut hi) = (solver.t_previous(), t);
            for _ in 0..80 {
                let mid = 0.5 * (lo + hi);
                solver.interpolate(mid, &mut x);
                if x[0] > 0.0 {
                    lo = mid
                } else {
                    hi = mid
                }
            }
            solver.interpolate(hi, &mut x);
            return -x[1] / v;
        }
    }
}

/// The same impact in units where K = m = v = 1 (the ratio depends on D only), by
/// classical RK4 with a fixed step of 1e-5: an independent computation of the law.
fn rebound_ratio_rk4(d: f64) -> f64 {
    let acc = |x: f64, v: f64| {
        if x > 0.0 {
            -(x.powf(1.5)) * (1.0 + d * v)
        } else {
            0.0
        }
    };
    let (mut x, mut v, dt) = (0.0f64, 1.0f64, 1e-5);
    loop {
        let (k1x, k1v) = (v, acc(x, v));
        let (k2x, k2v) = (
            v + 0.5 * dt * k1v,
            acc(x + 0.5 * dt * k1x, v + 0.5 * dt * k1v),
        );
        let (k3x, k3v) = (
            v + 0.5 * dt * k2v,
            acc(x + 0.5 * dt * k2x, v + 0.5 * dt * k2v),
        );
        let (k4x, k4v) = (v + dt * k3v, acc(x + dt * k3x, v + dt * k3v));
        x += dt / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
        v += dt / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        if x < 0.0 {
            return -v;
        }
    }
}

/// Flores' law rebounds within 2 % of c_e at c_e = 0.9. At c_e = 0.5 the law itself gives
/// 0.470 (6 % below c_e: it over-dissipates at low restitution) — checked against the
/// independent RK4 integration, so that the solver, not the law, is what is tested there.
#[test]
fn flores_law_rebounds_with_its_coefficient_of_restitution() {
    let r = rebound_ratio(ContactLaw::Flores, 0.9, 0.5);
    assert!(
        (r - 0.9).abs() < 0.02 * 0.9,
        "Flores, c_e = 0.9: rebound ratio {r}"
    );
    let r = rebound_ratio(ContactLaw::Flores, 0.5, 0.5);
    let independent = rebound_ratio_rk4(8.0 * 0.5 / (5.0 * 0.5));
    assert!(
        (r - independent).abs() < 1e-4,
        "Flores, c_e = 0.5: {r} vs RK4 {independent}"
    );
    assert!(
        r < 0.5 && r > 0.5 * 0.93,
        "Flores, c_e = 0.5: rebound ratio {r}"
    );
}

/// Lankarani–Nikravesh is derived for c_e near 1: within 2 % at 0.9; at 0.5 it dissipates
/// too little and the journal rebounds faster than c_e says.
#[test]
fn lankarani_nikravesh_law_is_right_near_one_and_overshoots_at_low_restitution() {
    let r = rebound_ratio(ContactLaw::LankaraniNikravesh, 0.9, 0.5);
    assert!((r - 0.9).abs() < 0.02 * 0.9, "rebound ratio {r}");
    let r = rebound_ratio(ContactLaw::LankaraniNikravesh, 0.5, 0.5);
    assert!(r > 0.5 * 1.05, "rebound ratio {r} at c_e = 0.5");
    let independent = rebound_ratio_rk4(0.75 * (1.0 - 0.25));
    assert!((r - independent).abs() < 1e-4, "{r} vs RK4 {independent}");
}

/// The rebound ratio of a Hertz contact with hysteresis damping does not depend on the
/// impact speed (the damping is normalised by δ̇⁻).
#[test]
fn rebound_ratio_is_independent_of_the_impact_speed() {
    let a = rebound_ratio(ContactLaw::Flores, 0.7, 0.05);
    let b = rebound_ratio(ContactLaw::Flores, 0.7, 2.0);
    assert!((a - b).abs() < 1e-4, "{a} vs {b}");
}

fn baseline_contact_run() -> (Scenario, Run) {
    let s = contact(Scenario::rigid());
    let r = run(&s);
    (s, r)
}

/// The journal's orbit stays within the clearance plus the largest penetration, every value
/// is finite, and the impacts that the paper's clearance link shows as current spikes
/// appear (the journal leaves the wall where the joint force turns fast).
#[test]
fn journal_orbit_stays_inside_the_clearance() {
    let (s, r) = baseline_contact_run();
    let c = s.joint.clearance;
    let summary = r.summary.contact.unwrap();
    for k in 0..r.series.len() {
        let radius = r.series.ex[k].hypot(r.series.ey[k]);
        assert!(
            radius <= c + summary.max_penetration * (1.0 + 1e-12),
            "|ε| = {radius}"
        );
    }
    for col in r.series.columns() {
        assert!(
            col.values.iter().all(|v| v.is_finite()),
            "non-finite value in {}",
            col.name
        );
    }
    assert!(summary.impacts > 0 && summary.max_penetration > 0.0);
    assert!(summary.max_penetration < 0.1 * c, "{summary:?}");
}

/// Energy balance with the contact's hysteresis and friction dissipation counted, rigid
/// links, rtol 1e-9, μ = 0.1.
#[test]
fn energy_balance_closes_with_impacts_and_friction() {
    let mut s = contact(Scenario::rigid());
    s.joint.friction = 0.1;
    s.simulation.rtol = 1e-9;
    let r = run(&s);
    assert_energy_closes(&r);
    assert_dissipation_resolved(&r);
    assert!(r.series.friction_force.iter().any(|f| f.abs() > 0.0));
}

/// A journal dropped in its bearing (crank at rest, gravity, centred start) bounces: every
/// impact is found whatever the output step. The contacts last ~1e-4 s; with 10 ms between
/// samples the located events must give the same count as the contact episodes seen in a
/// run sampled every 2 µs.
#[test]
fn impacts_much_shorter_than_the_output_step_are_found() {
    let mut s = contact(Scenario::rigid());
    s.drive.speed = 0.0;
    s.joint.initial = JournalStart::Centred;
    s.joint.restitution = 0.5;
    s.joint.contact_law = ContactLaw::Flores;
    s.simulation.duration = Some(0.04);
    s.simulation.output_step = 0.01;
    let coarse = run(&s);
    s.simulation.output_step = 2e-6;
    let fine = run(&s);
    let episodes = fine
        .series
        .in_contact
        .windows(2)
        .filter(|w| w[0] == 0.0 && w[1] == 1.0)
        .count();
    let impacts = coarse.summary.contact.unwrap().impacts;
    assert!(impacts >= 3, "only {impacts} impacts");
    assert_eq!(
        impacts, episodes,
        "coarse run located {impacts} impacts, fine sampling shows {episodes}"
    );
    assert_eq!(impacts, fine.summary.contact.unwrap().impacts);
    // The cumulative `impacts` column counts the same onsets, in time order: in the fine
    // run each step of the column is an episode start seen by `in_contact`.
    let column = &fine.series.impacts;
    assert!(column
        .windows(2)
        .all(|w| w[1] == w[0] || w[1] == w[0] + 1.0));
    assert_eq!(*column.last().unwrap(), impacts as f64);
    assert_eq!(*coarse.series.impacts.last().unwrap(), impacts as f64);
    for (k, w) in column.windows(2).enumerate() {
        let onset = fine.series.in_contact[k] == 0.0 && fine.series.in_contact[k + 1] == 1.0;
        assert_eq!(w[1] > w[0], onset, "sample {k}");
    }
}

/// Where the joint force never reverses (a slow crank: gravity dominates), the journal stays
/// on the wall and the contact model, with stiff contact, draws the clearance link's
/// current: the two clearance effects (current minus the ideal joint's) agree to 7 % rms
/// (measured), the rest being the clearance link's damping C_α, which the contact lacks,
/// and the contact's start transient.
#[test]
fn continuous_contact_matches_the_clearance_link() {
    let mut base = Scenario::rigid();
    base.drive.speed = 0.5;
    base.simulation.cycles = 1.0;
    let mut c = contact(base.clone());
    c.joint.youngs_modulus *= 100.0;
    let rc = run(&c);
    assert_eq!(rc.summary.contact.unwrap().impacts, 0);
    let mut l = base;
    l.joint.model = JointKind::ClearanceLink;
    let rl = run(&l);
    let dev = |r: &Run| -> Vec<f64> {
        r.series
            .current
            .iter()
            .zip(&r.series.current_rigid)
            .map(|(a, b)| a - b)
            .collect()
    };
    let (dc, dl) = (dev(&rc), dev(&rl));
    let rms = |v: &mut dyn Iterator<Item = f64>| {
        let (s, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x * x, n + 1));
        (s / n as f64).sqrt()
    };
    let scale = rms(&mut dl.iter().copied());
    let diff = rms(&mut dc.iter().zip(&dl).map(|(a, b)| a - b));
    assert!(
        diff < 0.1 * scale,
        "contact vs clearance link: {diff} A rms of a {scale} A rms effect"
    );
}

/// At the default tolerance a rigid contact run follows a 1000 × tighter one until the
/// first impact (96 % of the first revolution, all of it in contact, the journal ringing
/// on the Hertz spring): the current and the contact force within 1e-4 of their largest
/// values (3.7e-7 with the journal's rates weighted per radian of crank,
/// `JointLaw::rate_scale`; 5.7e-5 and 5.0e-5 with the unit of its ringing on the Hertz
/// spring, 1000 × looser, which the next test rejects).
#[test]
fn a_default_contact_run_follows_a_tight_one_until_the_first_impact() {
    let mut s = contact(Scenario::rigid());
    s.simulation.cycles = 1.0;
    let r = run(&s);
    s.simulation.rtol = 1e-11;
    let tight = run(&s);
    let (a, b) = (&r.series, &tight.series);
    let before = b.impacts.iter().position(|&n| n > 0.0).unwrap();
    assert!(before > 1900, "first impact at sample {before}");
    for (name, x, y) in [
        ("current", &a.current, &b.current),
        ("contact force", &a.contact_force, &b.contact_force),
    ] {
        let largest = y[..before].iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let worst = x[..before]
            .iter()
            .zip(&y[..before])
            .fold(0.0_f64, |m, (p, q)| m.max((p - q).abs()));
        assert!(
            worst <= 1e-4 * largest,
            "{name}: differs by {worst:e} of {largest:e} before the first impact"
        );
    }
}

/// From the centred start (free flight, then impacts: 47 in the first revolution) the
/// default rigid contact run follows a run at rtol 1e-12 within 1e-3 of the peak current
/// (512 A) over the first 0.25 s (measured 2.1e-4; it stays within 1e-3 to 0.97 s). With
/// the journal's rates weighted in units of its ringing on the Hertz spring (the rule of
/// 2026-12-21, 2.7 × fewer steps) it left that run at 36 ms and was 3.6e-2 of the peak
/// apart by 0.25 s: a rate error becomes a position error over the flight that follows
/// each rebound, so the crank's radian is the rate's unit.
#[test]
fn a_default_rigid_run_from_the_centred_start_follows_a_tight_one() {
    let mut s = contact(Scenario::rigid());
    s.joint.initial = JournalStart::Centred;
    s.simulation.duration = Some(0.25);
    let r = run(&s);
    s.simulation.rtol = 1e-12;
    let tight = run(&s);
    let (a, b) = (&r.series.current, &tight.series.current);
    assert_eq!(a.len(), b.len());
    let peak = b.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    assert!(peak > 400.0, "the impacts' peak {peak} A");
    assert!(tight.summary.contact.unwrap().impacts >= 10);
    let worst = a
        .iter()
        .zip(b)
        .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()));
    assert!(worst <= 1e-3 * peak, "{worst:e} A of a {peak} A peak");
}

/// The documented contact options run at their defaults on the flexible baseline
/// (EI = 47.4e3, ζ = 0, two revolutions): a journal starting centred, and links released
/// undeformed (each used to stop on the 1e6-step limit). Both close the energy balance,
/// the undeformed start with every mode ringing from t = 0 (no mode is condensed from
/// that start: the crank's first is resolved, its second and third and the rocker's third
/// are quasi-static and lose less than 1 % of the ripple, no warning).
#[test]
fn contact_options_run_at_their_defaults() {
    let mut centred = contact(Scenario::default());
    centred.joint.initial = JournalStart::Centred;
    let mut undeformed = contact(Scenario::default());
    undeformed.initial.deflection = linkdyn::scenario::InitialDeflection::Undeformed;
    for s in [centred, undeformed] {
        let r = run(&s);
        assert_eq!(r.summary.duration, 2.0);
        assert!(r.summary.contact.unwrap().impacts > 0);
        assert_energy_closes(&r);
        assert!(r.summary.warnings.is_empty(), "{:?}", r.summary.warnings);
    }
}

/// `simulation.output_thread` evaluates the outputs on a second thread from the states the
/// solver interpolates, in the run's order and with its contact states (switched at each
/// event): the same outputs, bit for bit, as a run on one thread, through the impacts, with
/// rigid links and with flexible ones (quasi-static modes). (The four-bar's loop closes in
/// closed form; a loop closed by Newton's method, as in the six-bar, agrees to that
/// solve's tolerance: 1e-10 of the current, measured.)
#[test]
fn the_output_thread_gives_the_outputs_of_one_thread() {
    let mut flexible = Scenario::default();
    flexible.simulation.mode_cutoff = Some(0.0);
    for base in [Scenario::rigid(), flexible] {
        let mut s = contact(base);
        s.simulation.cycles = 1.5;
        assert!(s.simulation.output_thread, "the default");
        let threaded = run(&s);
        s.simulation.output_thread = false;
        let single = run(&s);
        let impacts = threaded.series.impacts.last().copied().unwrap_or(0.0);
        assert!(impacts >= 5.0, "{impacts} impacts");
        assert_eq!(threaded.series, single.series);
        assert_eq!(threaded.poincare, single.poincare);
        let (mut a, mut b) = (threaded.summary, single.summary);
        (a.wall_time_s, b.wall_time_s) = (0.0, 0.0);
        assert_eq!(a, b);
    }
}

/// Static condensation converges to the quasi-static model as its cut-off rises. Flexible
/// contact (EI = 47.4e3, every mode quasi-static by `mode_cutoff = 0`), 0.9 revolution,
/// before the first impact amplifies differences. Against the run that condenses nothing:
/// - every mode condensed (500 Hz): the dynamics are the rigid links' (the condensed modes
///   carry nothing back), so the error is the whole effect of flexibility on the current;
///   the static deflections agree with the integrated quasi-static modes within 2.2 %
///   (their inertia, of order (Ω/ω)², and ζ = 0.1 lag) — asserted at 5 %;
/// - the coupler's first mode (907 Hz) integrated (2500 Hz): 1.4 % of that effect (rms);
/// - and the rocker's first and the coupler's second (5000 Hz): 0.22 %.
///
/// Measured rms errors of the current, in units of the rms of the flexible effect
/// `i − i_rigid` (0.059 A): 1.0, 0.0145, 0.0022.
#[test]
fn static_condensation_converges_as_its_cutoff_rises() {
    let rms = |a: &[f64], b: &[f64]| {
        (a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>() / a.len() as f64).sqrt()
    };
    let mut s = contact(Scenario::default());
    s.simulation.cycles = 0.9;
    s.simulation.mode_cutoff = Some(0.0);
    s.simulation.condensation_cutoff = Some(1e9);
    let full = run(&s);
    assert!(full.summary.condensation_cutoff_hz.is_none());
    assert_eq!(full.series.impacts.last(), Some(&0.0), "an impact");
    let mut rigid = contact(Scenario::rigid());
    rigid.simulation.cycles = 0.9;
    let effect = rms(&full.series.current, &run(&rigid).series.current);
    assert!(effect > 0.01, "the flexible effect {effect} A");
    let mut errors = Vec::new();
    for cutoff in [500.0, 2500.0, 5000.0] {
        s.simulation.condensation_cutoff = Some(cutoff);
        let r = run(&s);
        assert_eq!(r.summary.condensation_cutoff_hz, Some(cutoff));
        let condensed = r
            .summary
            .numerical_damping
            .iter()
            .filter(|m| m.treatment == "condensed")
            .count();
        assert_eq!(
            condensed,
            full.summary
                .numerical_damping
                .iter()
                .filter(|m| m.frequency_hz > cutoff)
                .count()
        );
        // Every column is there, the condensed modes' at their static balance.
        assert_eq!(
            r.series.modal.iter().map(|(n, _)| n).collect::<Vec<_>>(),
            full.series.modal.iter().map(|(n, _)| n).collect::<Vec<_>>()
        );
        if cutoff == 500.0 {
            for ((name, q), (_, reference)) in r.series.modal.iter().zip(&full.series.modal) {
                let largest = reference.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
                let worst = q
                    .iter()
                    .zip(reference)
                    .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
                assert!(worst <= 0.05 * largest, "{name}: {worst:e} of {largest:e}");
            }
        }
        errors.push(rms(&r.series.current, &full.series.current) / effect);
    }
    assert!((errors[0] - 1.0).abs() < 0.01, "{errors:?}");
    assert!(errors[1] < 0.03 && errors[2] < 0.005, "{errors:?}");
}

/// The automatic condensation (a joint law, quasi-static start) condenses only the modes of
/// the bodies no joint law reaches: the crank's three, ahead of the clearance at its pin.
/// Their loads are the prescribed motion's, smooth: over the first revolution (in contact,
/// before the first impact) the run that integrates them too gives the same current to
/// 1e-8 of its peak (measured 5e-10), where condensing a reached mode is not harmless
/// (the rocker's third, 20 kHz: 1.4e-5 of the peak before the first impact, and 19 % in
/// the 50 ms after it against the full model's 2e-4 between tolerances, docs/model.md).
#[test]
fn the_automatic_condensation_takes_only_the_unreached_bodies() {
    let mut s = contact(Scenario::default());
    s.simulation.cycles = 0.9;
    let condensed = run(&s);
    let treated: Vec<String> = condensed
        .summary
        .numerical_damping
        .iter()
        .filter(|m| m.treatment == "condensed")
        .map(|m| format!("{} mode {}", m.link, m.mode))
        .collect();
    assert_eq!(treated, ["crank mode 1", "crank mode 2", "crank mode 3"]);
    assert!(condensed.summary.condensation_cutoff_hz.is_none());
    s.simulation.condensation_cutoff = Some(1e9);
    let full = run(&s);
    assert!(full
        .summary
        .numerical_damping
        .iter()
        .all(|m| m.treatment != "condensed"));
    assert_eq!(condensed.series.impacts.last(), Some(&0.0), "an impact");
    let peak = full
        .series
        .current
        .iter()
        .fold(0.0_f64, |m, v| m.max(v.abs()));
    let worst = condensed
        .series
        .current
        .iter()
        .zip(&full.series.current)
        .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(worst < 1e-8 * peak, "{worst:e} A of {peak} A");
}
