//! A sweep's cost: 100 runs of the clearance-link model (rigid links, two revolutions)
//! into a fresh folder, and the same sweep resumed (every row reused: the overhead of
//! planning, parsing, hashing and writing the tables). `cargo bench -p linkdyn-sweep`.
use criterion::{criterion_group, criterion_main, Criterion};
use linkdyn_sweep::{parse_vary, plan, run_sweep, Sampling, Sweep};

fn sweep(out: std::path::PathBuf) -> Sweep {
    let varies = [
        parse_vary("joint.clearance=5e-5:1e-3:10").unwrap(),
        parse_vary("drive.speed=2:30:10").unwrap(),
    ];
    Sweep {
        scenario_text: String::new(),
        scenario_origin: String::new(),
        sets: [
            "links.crank.modes=0",
            "links.coupler.modes=0",
            "links.rocker.modes=0",
            "joint.model=\"clearance-link\"",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect(),
        plan: plan(&varies, Sampling::Grid, 0).unwrap(),
        out,
        shard: None,
        keep_series: false,
        observe: None,
    }
}

fn benches(c: &mut Criterion) {
    let dir = std::env::temp_dir().join(format!("linkdyn-bench-sweep-{}", std::process::id()));
    let mut group = c.benchmark_group("sweep");
    group.sample_size(10);
    group.bench_function("100 clearance-link runs, 2 revolutions", |b| {
        b.iter(|| {
            let _ = std::fs::remove_dir_all(&dir);
            run_sweep(&sweep(dir.clone()), &|_, _| {}).unwrap()
        })
    });
    group.bench_function("the same sweep resumed (overhead only)", |b| {
        b.iter(|| run_sweep(&sweep(dir.clone()), &|_, _| {}).unwrap())
    });
    group.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(sweep_benches, benches);
criterion_main!(sweep_benches);
