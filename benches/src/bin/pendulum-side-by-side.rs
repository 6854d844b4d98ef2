//! Our half of the side-by-side with pytorch_mppi (`benches/pytorch-side-by-side/`): runs the
//! pendulum episode ([`mppi_benches::pendulum`]) in each of the three forms (and the lane and
//! batched forms with the fast noise generator, `"<form>, fast noise"`) and prints one JSON
//! line per form and seed: `{"form", "samples", "threads", "seed", "ms_per_command",
//! "total_cost", "upright"}`.
//!
//! `cargo run --release -p mppi-benches --bin pendulum-side-by-side -- SAMPLES THREADS SEEDS`
//! (one thread: the serial backend; more: the rayon backend with chunks of 64). Each form first
//! runs one untimed episode, so that caches and the thread pool are warm.

use mppi::{Backend, MppiConfig, Problem, SerialBackend};
use mppi_benches::pendulum::{Episode, FAST_FORMS, FORMS, config, fast_noise, run_episode};
use mppi_cpu::RayonBackend;

fn episode(problem: Problem, config: MppiConfig, threads: usize) -> Episode {
    let backend: Box<dyn Backend> = if threads == 1 {
        Box::new(SerialBackend::default())
    } else {
        Box::new(RayonBackend::new(threads, 64).expect("a thread pool"))
    };
    run_episode(problem, config, backend)
}

fn main() {
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .map(|a| a.parse().expect("SAMPLES THREADS SEEDS as integers"))
        .collect();
    let [samples, threads, seeds] = args[..] else {
        panic!("usage: pendulum-side-by-side SAMPLES THREADS SEEDS");
    };
    let standard = FORMS.map(|(form, problem)| (form.to_string(), problem, config as fn(usize, u64) -> MppiConfig));
    let fast = FAST_FORMS.map(|(form, problem)| {
        let fast: fn(usize, u64) -> MppiConfig = |samples, seed| fast_noise(config(samples, seed));
        (format!("{form}, fast noise"), problem, fast)
    });
    for (form, problem, config) in standard.into_iter().chain(fast) {
        episode(problem(), config(samples, 0), threads);
        for seed in 0..seeds as u64 {
            let e = episode(problem(), config(samples, seed), threads);
            println!(
                "{{\"form\": \"{form}\", \"samples\": {samples}, \"threads\": {threads}, \"seed\": {seed}, \
                 \"ms_per_command\": {:.4}, \"total_cost\": {:.3}, \"upright\": {}}}",
                e.ms_per_command, e.total_cost, e.upright
            );
        }
    }
}
