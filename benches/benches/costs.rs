//! Cost terms of `mppi-costs` (the state- and control-generic ones, fixed discs, a terminal
//! goal) beside the same terms written in
//! the lane form (`mppi_benches::costs`): one chunk of `DEFAULT_CHUNK` rollouts costed at 40
//! points, as the rollout kernel costs it. Run: `cargo bench -p mppi-benches --bench costs`.

use std::hint::black_box;
use std::time::Duration;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use mppi::{Batch, DEFAULT_CHUNK};
use mppi_benches::costs::{CONTROL_DIM, STATE_DIM, cost_pairs};

const POINTS: usize = 40;

fn costs(c: &mut Criterion) {
    let mut group = c.benchmark_group("cost_running");
    group
        .sample_size(30)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    group.throughput(Throughput::Elements((DEFAULT_CHUNK * POINTS) as u64));
    let state: Vec<f32> = (0..STATE_DIM * DEFAULT_CHUNK)
        .map(|i| (i as f32 * 0.37).sin() * 2.0)
        .collect();
    let control: Vec<f32> = (0..CONTROL_DIM * DEFAULT_CHUNK)
        .map(|i| (i as f32 * 0.71).sin())
        .collect();
    let (xs, us) = (Batch::new(&state, DEFAULT_CHUNK), Batch::new(&control, DEFAULT_CHUNK));
    for pair in cost_pairs() {
        for (form, cost) in [("built_in", &pair.built_in), ("lane_form", &pair.lane)] {
            let mut acc = vec![0.0; DEFAULT_CHUNK];
            group.bench_with_input(BenchmarkId::new(form, pair.name), &pair.name, |b, _| {
                b.iter(|| {
                    acc.fill(cost.initial());
                    for point in 0..POINTS {
                        cost.running(point, &xs, &us, &mut acc);
                    }
                    cost.terminal(&xs, &mut acc);
                    cost.finish(&mut acc);
                    black_box(acc[0])
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, costs);
criterion_main!(benches);
