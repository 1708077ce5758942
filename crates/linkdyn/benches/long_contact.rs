//! Wall time of 100-revolution runs of the default contact scenario (issue 27's long
//! runs on the full model): rigid links, and the flexible baseline (EI = 47.4e3 N m²) at
//! ζ = 0 and 0.02 and at EI = 2.37e3, at the default tolerance, with the outputs on their
//! own thread (the default, `simulation.output_thread`) and, for the rigid links, on the
//! solver's ("one thread") and at rtol 1e-6. Every run integrates the scenario's damping
//! on every mode: the modes up to 10 × the contact's own rate resolved, the crank's
//! (unreached) condensed. The flexible runs take 25–50 s each: ten samples each, about
//! 25 minutes in all.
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
    let mut damped = Scenario::default();
    let mut soft = Scenario::default();
    for (d, f) in [
        (&mut damped.links.crank, &mut soft.links.crank),
        (&mut damped.links.coupler, &mut soft.links.coupler),
        (&mut damped.links.rocker, &mut soft.links.rocker),
    ] {
        d.modal_damping = 0.02;
        f.flexural_rigidity = 2.37e3;
    }
    for (links, base, variants) in [
        (
            "rigid",
            Scenario::rigid(),
            &[(None, true), (None, false), (Some(1e-6), true)][..],
        ),
        ("EI=4.74e4", Scenario::default(), &[(None, true)][..]),
        ("EI=4.74e4 zeta=0.02", damped, &[(None, true)][..]),
        ("EI=2.37e3", soft, &[(None, true)][..]),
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
