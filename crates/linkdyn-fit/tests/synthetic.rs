//! Synthetic records: linkdyn's own current at a known clearance, with sensor noise, an
//! offset, a start at an arbitrary crank angle after the start-up; the fit must find the
//! clearance inside its 90 % interval, sharp where the record tells, and an ideal joint's
//! record must favour no clearance.
use linkdyn::model::Model;
use linkdyn::scenario::Scenario;
use linkdyn::simulation::simulate;
use linkdyn_fit::record::Record;
use linkdyn_fit::{fit, Fit, Settings, Unknown};

const BASE: [&str; 3] = [
    "links.crank.modes=0",
    "links.coupler.modes=0",
    "links.rocker.modes=0",
];

fn scenario(joint: &str, extra: &[(String, f64)]) -> Result<Scenario, String> {
    let mut sets: Vec<String> = BASE.iter().map(|s| s.to_string()).collect();
    sets.push(format!("joint.model=\"{joint}\""));
    sets.extend(extra.iter().map(|(k, v)| format!("{k}={v:e}")));
    linkdyn_io::parse_scenario("", "", &sets).map_err(|e| e.to_string())
}

/// The current of `joint` at clearance `c`, 2 kHz, revolutions `start .. start + span`,
/// with Gaussian noise of deviation `noise` and an offset (seeded by `seed`).
fn record(joint: &str, c: f64, start: f64, span: f64, noise: f64, seed: u64) -> Record {
    let mut s = scenario(joint, &[("joint.clearance".into(), c)]).unwrap();
    s.simulation.cycles = start + span;
    s.simulation.output_step = 5e-4;
    let run = simulate(&Model::new(&s).unwrap(), &mut |_| {}).unwrap();
    let first = (start / 5e-4).round() as usize;
    let mut normal = linkdyn_fit::normal_deviates(seed.wrapping_mul(0x2545_F491_4F6C_DD1D) | 1);
    Record {
        t: run.series.t[first..].to_vec(),
        current: run.series.current[first..]
            .iter()
            .map(|i| i + 0.03 + noise * normal())
            .collect(),
    }
}

fn fit_clearance(joint: &'static str, r: &Record, settings: &Settings) -> Fit {
    let unknown = Unknown::parse("joint.clearance=5e-5:1e-3").unwrap();
    let at = move |values: &[(String, f64)]| scenario(joint, values);
    fit(r, &at, &[unknown], settings).unwrap()
}

fn settings() -> Settings {
    Settings {
        grid: 13,
        replicates: 2,
        transient: 2.0,
        revolutions: 6.0,
    }
}

fn inside(f: &Fit, truth: f64) -> bool {
    let e = &f.estimates[0].1;
    e.interval[0] <= truth && truth <= e.interval[1]
}

/// Ten contact records, clearances spread over a decade, each with its own noise, start
/// angle and offset: the truth inside the 90 % interval in at least nine, and the
/// estimate within 15 % of it wherever the interval says it is that sharp (its ends
/// within a factor 1.3 of each other, about ±13 %).
#[test]
fn contact_records_give_the_clearance_inside_the_interval() {
    let cases = 10;
    let (mut covered, mut sharp, mut worst) = (0, 0, 0.0f64);
    for k in 0..cases {
        let truth = 7e-5 * (8e-4f64 / 7e-5).powf(k as f64 / (cases - 1) as f64);
        let start = 2.0 + 0.618 * k as f64 % 1.0;
        let r = record("contact", truth, start, 6.0, 0.05, k as u64 + 11);
        let f = fit_clearance("contact", &r, &settings());
        let e = &f.estimates[0].1;
        let error = (e.estimate / truth - 1.0).abs();
        eprintln!(
            "c = {truth:.3e}: {:.3e} [{:.3e}, {:.3e}], share {:.2}, error {:.1} %, evidence {:.0}, misfit {:.2}",
            e.estimate, e.interval[0], e.interval[1], e.interval_share, 100.0 * error,
            f.log_evidence_clearance, f.misfit
        );
        covered += usize::from(inside(&f, truth));
        assert!(
            f.log_evidence_clearance > 3.0,
            "a clearance of {truth:e} is there"
        );
        if e.interval[1] / e.interval[0] <= 1.3 {
            sharp += 1;
            worst = worst.max(error);
            assert!(
                error < 0.15,
                "{truth:e}: {} is {:.1} % off",
                e.estimate,
                100.0 * error
            );
        }
    }
    eprintln!(
        "{covered} of {cases} intervals hold the truth; {sharp} sharp, worst error {:.1} %",
        100.0 * worst
    );
    assert!(covered >= 9, "{covered} of {cases}");
}

/// An ideal joint's record: the evidence favours no clearance.
#[test]
fn an_ideal_joints_record_shows_no_clearance() {
    let r = record("ideal", 2e-4, 2.37, 6.0, 0.05, 7);
    let f = fit_clearance("contact", &r, &settings());
    assert!(
        f.log_evidence_clearance < -3.0,
        "{}",
        f.log_evidence_clearance
    );
    assert!(f.verdict.contains("no clearance"), "{}", f.verdict);
}

/// A record of another model (friction μ = 0.2 in the joint, none in the fit): the
/// interval still holds the truth, widened by the misfit, or the report flags it.
#[test]
fn a_record_of_another_model_is_not_a_confident_wrong_answer() {
    let truth = 3e-4;
    let mut s = scenario(
        "contact",
        &[
            ("joint.clearance".into(), truth),
            ("joint.friction".into(), 0.2),
        ],
    )
    .unwrap();
    s.simulation.cycles = 8.37;
    s.simulation.output_step = 5e-4;
    let run = simulate(&Model::new(&s).unwrap(), &mut |_| {}).unwrap();
    let first = (2.37f64 / 5e-4).round() as usize;
    let r = Record {
        t: run.series.t[first..].to_vec(),
        current: run.series.current[first..].to_vec(),
    };
    let f = fit_clearance("contact", &r, &settings());
    assert!(
        inside(&f, truth) || f.misfit > linkdyn_fit::MISFIT_LIMIT,
        "{:?} misfit {}",
        f.estimates[0].1.interval,
        f.misfit
    );
}

/// The clearance link's spikes are a small part of the current's statistics: the
/// interval is wide, and holds the truth.
#[test]
fn a_record_that_cannot_tell_gives_a_wide_interval() {
    let r = record("clearance-link", 2e-4, 2.37, 6.0, 0.05, 7);
    let f = fit_clearance("clearance-link", &r, &settings());
    assert!(inside(&f, 2e-4), "{:?}", f.estimates[0].1.interval);
    assert!(
        f.estimates[0].1.interval_share > 0.3,
        "{}",
        f.estimates[0].1.interval_share
    );
}
