//! Wall time of 100-revolution runs of the default contact scenario (issue 9's long runs):
//! rigid links, and the flexible baseline (EI = 47.4e3 N m², ζ = 0), at the default
//! tolerance and at rtol 1e-6, with the outputs on their own thread (the default,
//! `simulation.output_thread`) and, at the default tolerance, on the solver's ("one
//! thread"). The flexible baseline condenses the crank's modes (no joint law reaches
//! them) and the rocker's third (above 10 × the contact's vibration rate) by default
//! (`simulation.condensation_cutoff`); "not condensed" keeps all nine as quasi-static
//! states, the treatment before the condensation. Every run is one to several seconds:
//! ten samples each.
//!
//! `cargo bench -p linkdyn --bench long_contact`
use criterion::{criterion_group, criterion_main, Criterion};
use linkdyn::{
    model::Model,
    scenario::{JointKind, Scenario},
    simulation::simulate,
};
use std::hint::black_box;

fn long_contact(c: &mut Criterion) {
    let mut group = c.benchmark_group("contact_100_revolutions");
    group.sample_size(10);
    let mut not_condensed = Scenario::default();
    not_condensed.simulation.condensation_cutoff = Some(1e9);
    for (links, base, variants) in [
        (
            "rigid",
            Scenario::rigid(),
            &[(None, true), (None, false), (Some(1e-6), true)][..],
        ),
        (
            "EI=4.74e4",
            Scenario::default(),
            &[(None, true), (None, false), (Some(1e-6), true)][..],
        ),
        (
            "EI=4.74e4 not condensed",
            not_condensed,
            &[(None, true)][..],
        ),
    ] {
        for &(rtol, output_thread) in variants {
            let mut s = base.clone();
            s.joint.model = JointKind::Contact;
            s.simulation.cycles = 100.0;
            s.simulation.output_thread = output_thread;
            if let Some(rtol) = rtol {
                s.simulation.rtol = rtol;
            }
            let model = Model::new(&s).unwrap();
            let threads = if output_thread { "" } else { " one thread" };
            let name = format!("{links} rtol={:e}{threads}", s.simulation.rtol);
            group.bench_function(&name, |b| {
                b.iter(|| simulate(black_box(&model), &mut |_| {}).unwrap())
            });
        }
    }
    group.finish();
}

criterion_group!(benches, long_contact);
criterion_main!(benches);
