//! Wall time of 100-revolution runs of the default contact scenario (issue 9's long runs):
//! rigid links, and the flexible baseline (EI = 47.4e3 N m², ζ = 0), at the default
//! tolerance and at rtol 1e-6. Every run is several seconds: ten samples each.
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
    for (links, base) in [
        ("rigid", Scenario::rigid()),
        ("EI=4.74e4", Scenario::default()),
    ] {
        for rtol in [None, Some(1e-6)] {
            let mut s = base.clone();
            s.joint.model = JointKind::Contact;
            s.simulation.cycles = 100.0;
            if let Some(rtol) = rtol {
                s.simulation.rtol = rtol;
            }
            let model = Model::new(&s).unwrap();
            let name = format!("{links} rtol={:e}", s.simulation.rtol);
            group.bench_function(&name, |b| {
                b.iter(|| simulate(black_box(&model), &mut |_| {}).unwrap())
            });
        }
    }
    group.finish();
}

criterion_group!(benches, long_contact);
criterion_main!(benches);
