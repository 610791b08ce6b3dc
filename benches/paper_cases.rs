//! Wall time of the six paper cases, each 10 s simulated at the default
//! (MODEL.md-converged) accuracy, on the full beam (the default) and on the
//! reduced one, and on the full beam as a study runs it (scores only). Run
//! with `cargo bench --bench paper_cases`.

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use vamp::cases::{case, CASES};
use vamp::sim::{simulate, simulate_with, RunOptions};

fn paper_cases(c: &mut Criterion) {
    let mut g = c.benchmark_group("paper_case_10s");
    g.sample_size(30);
    for cs in CASES {
        let model = case(cs.name).unwrap();
        g.bench_function(cs.name, |b| b.iter(|| simulate(black_box(&model)).unwrap()));
    }
    g.finish();
    // the same cases on the reduced beam (solver.reduction = "modal")
    let mut g = c.benchmark_group("paper_case_10s_reduced");
    g.sample_size(30);
    for cs in CASES {
        let model = case(cs.name)
            .unwrap()
            .with_overrides(&["solver.reduction=\"modal\""])
            .unwrap();
        g.bench_function(cs.name, |b| b.iter(|| simulate(black_box(&model)).unwrap()));
    }
    g.finish();
    // the same cases as a study runs them: the full beam, scores only
    let mut g = c.benchmark_group("paper_case_10s_scores");
    g.sample_size(30);
    let opts = RunOptions {
        scores_only: true,
        ..Default::default()
    };
    for cs in CASES {
        let model = case(cs.name).unwrap();
        g.bench_function(cs.name, |b| {
            b.iter(|| simulate_with(black_box(&model), opts).unwrap())
        });
    }
    g.finish();
}

criterion_group!(benches, paper_cases);
criterion_main!(benches);
