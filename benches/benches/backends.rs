//! CPU against wgpu on the paper's problem (T = 40, 7 pedestrians) at several K, measured in
//! the same run. Run: `cargo bench -p mppi-benches --features wgpu --bench backends`
//! (`-- cpu` or `-- wgpu` keeps one backend's rows: criterion's filter stands in for a
//! `--backend` flag, as criterion owns the bench's command line). Without an adapter the wgpu
//! rows are skipped with a message.

use std::hint::black_box;
use std::time::Duration;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use mppi::{Backend, Controller, SerialBackend, SolveContext};
use mppi_benches::paper_controller;
use mppi_cpu::RayonBackend;
use mppi_wgpu::{Gpu, WgpuBackend};

const SAMPLES: [usize; 4] = [256, 1024, 4096, 16384];

fn bench<B: Backend>(
    c: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    name: &str,
    k: usize,
    backend: B,
) {
    let (mut controller, agents): (Controller<B>, _) = paper_controller(k, 40, 7, backend);
    c.bench_with_input(BenchmarkId::new(name, k), &k, |b, _| {
        b.iter(|| {
            let report = controller
                .solve(&SolveContext::new(0.0, &[0.0, 0.0, 0.0]).with_agents(&agents))
                .unwrap();
            black_box(report.command()[0]);
        })
    });
}

fn backends(c: &mut Criterion) {
    let gpu = match Gpu::new() {
        Ok(gpu) => {
            eprintln!("wgpu adapter: {}", gpu.description());
            Some(gpu)
        }
        Err(e) => {
            eprintln!("no wgpu rows: {e}");
            None
        }
    };
    let mut group = c.benchmark_group("backends");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    for k in SAMPLES {
        group.throughput(Throughput::Elements(k as u64 * 40));
        bench(&mut group, "cpu-serial", k, SerialBackend::default());
        bench(&mut group, "cpu-rayon2", k, RayonBackend::new(2, 64).unwrap());
        if let Some(gpu) = &gpu {
            bench(&mut group, "wgpu", k, WgpuBackend::new(gpu));
        }
    }
    group.finish();
}

criterion_group!(benches, backends);
criterion_main!(benches);
