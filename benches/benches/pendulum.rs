//! pytorch_mppi's README problem (gym pendulum, T = 15) in three forms on one thread: per-sample
//! closures, the lane form and a hand-written batched impl, K = 1000 and 4096; the lane form and
//! the batched impl also with the fast noise generator (`*_fast`). Run:
//! `cargo bench -p mppi-benches --bench pendulum`.

use std::hint::black_box;
use std::time::Duration;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use mppi::{Controller, SerialBackend, SolveContext};
use mppi_benches::pendulum::{FAST_FORMS, FORMS, config, fast_noise};

/// Hanging, swinging a little: the start of a swing-up.
const STATE: [f32; 2] = [std::f32::consts::PI, 1.0];

fn pendulum(c: &mut Criterion) {
    let mut group = c.benchmark_group("pendulum_T15");
    group
        .sample_size(30)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    for samples in [1000, 4096] {
        group.throughput(Throughput::Elements(samples as u64 * 15));
        let standard = FORMS.map(|(form, problem)| (form.to_string(), problem, config(samples, 0)));
        let fast = FAST_FORMS.map(|(form, problem)| (format!("{form}_fast"), problem, fast_noise(config(samples, 0))));
        for (form, problem, config) in standard.into_iter().chain(fast) {
            let mut ctrl = Controller::new(config, problem(), SerialBackend::default()).unwrap();
            group.bench_with_input(BenchmarkId::new(form, samples), &samples, |b, _| {
                b.iter(|| black_box(ctrl.solve(&SolveContext::new(0.0, &STATE)).unwrap().command()[0]))
            });
        }
    }
    group.finish();
}

criterion_group!(benches, pendulum);
criterion_main!(benches);
