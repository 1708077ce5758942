//! Wall time of the paper's Fig. 6 cases (two cycles, every output sampled), rigid and
//! flexible links, at rtol 1e-6 and at the default rtol 1e-8; and the Fig. 10 clearance
//! cases with both joint models.
//!
//! `cargo bench -p linkdyn --bench paper_cases`
use criterion::{criterion_group, criterion_main, Criterion};
use linkdyn::{
    model::Model,
    scenario::{JointKind, Scenario},
    simulation::simulate,
};
use std::hint::black_box;

fn cases() -> Vec<(String, Scenario)> {
    let mut out = vec![("rigid".to_string(), Scenario::rigid())];
    for rtol in [1e-6, 1e-8] {
        for ei in [2.37e3, 47.4e3, 47.4e6] {
            let mut s = Scenario::flexible(ei);
            s.simulation.rtol = rtol;
            out.push((format!("EI={ei:e} rtol={rtol:e}"), s));
        }
    }
    out
}

fn paper_cases(c: &mut Criterion) {
    let mut group = c.benchmark_group("fig6_two_cycles");
    group.sample_size(20);
    for (name, scenario) in cases() {
        let model = Model::new(&scenario).unwrap();
        group.bench_function(&name, |b| {
            b.iter(|| simulate(black_box(&model), &mut |_| {}).unwrap())
        });
    }
    group.finish();
}

/// The paper's Fig. 10 cases: the clearance link and the contact model, rigid links and the
/// three EI values, rtol 1e-6.
fn clearance_cases(c: &mut Criterion) {
    let mut group = c.benchmark_group("fig10_two_cycles");
    group.sample_size(10);
    for model in [JointKind::ClearanceLink, JointKind::Contact] {
        let mut cases = vec![("rigid".to_string(), Scenario::rigid())];
        for ei in [2.37e3, 47.4e3, 47.4e6] {
            cases.push((format!("EI={ei:e}"), Scenario::flexible(ei)));
        }
        for (name, mut scenario) in cases {
            scenario.joint.model = model;
            scenario.simulation.rtol = 1e-6;
            let model_built = Model::new(&scenario).unwrap();
            group.bench_function(format!("{model:?} {name}"), |b| {
                b.iter(|| simulate(black_box(&model_built), &mut |_| {}).unwrap())
            });
        }
    }
    group.finish();
}

criterion_group!(benches, paper_cases, clearance_cases);
criterion_main!(benches);
