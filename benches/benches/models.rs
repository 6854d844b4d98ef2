//! Each built-in model of `mppi-dynamics` beside the same model written in the lane form
//! (`mppi_benches::models`): one chunk of `DEFAULT_CHUNK` rollouts stepped over a 40-step
//! horizon, as the rollout kernel steps it. The built-in must not be slower. Run:
//! `cargo bench -p mppi-benches --bench models`.

use std::hint::black_box;
use std::time::Duration;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use mppi::{Batch, BatchMut, DEFAULT_CHUNK};
use mppi_benches::models::model_pairs;

const STEPS: usize = 40;

fn models(c: &mut Criterion) {
    let mut group = c.benchmark_group("model_step");
    group
        .sample_size(30)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    group.throughput(Throughput::Elements((DEFAULT_CHUNK * STEPS) as u64));
    for pair in model_pairs() {
        let (nx, nu) = (pair.built_in.state_dim(), pair.built_in.control_dim());
        // A spread of states and controls (|sin| keeps them finite over the horizon).
        let start: Vec<f32> = (0..nx * DEFAULT_CHUNK).map(|i| (i as f32 * 0.37).sin()).collect();
        let control: Vec<f32> = (0..nu * DEFAULT_CHUNK).map(|i| (i as f32 * 0.71).sin() * 0.5).collect();
        for (form, model) in [("built_in", &pair.built_in), ("lane_form", &pair.lane)] {
            let mut state = start.clone();
            group.bench_with_input(BenchmarkId::new(form, pair.name), &pair.name, |b, _| {
                b.iter(|| {
                    state.copy_from_slice(&start);
                    for _ in 0..STEPS {
                        model.step(
                            &mut BatchMut::new(&mut state, DEFAULT_CHUNK),
                            &Batch::new(&control, DEFAULT_CHUNK),
                            0.05,
                        );
                    }
                    black_box(state[0])
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, models);
criterion_main!(benches);
