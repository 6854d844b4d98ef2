//! A closed-loop social-navigation episode on wgpu follows the CPU run: within 1e-3 m for the
//! first 20 steps, and the same outcome. Skips without an adapter unless `MPPI_REQUIRE_GPU=1`.

use mppi_wgpu::{Gpu, WgpuBackend};
use social_nav::benchmark::noise_seed;
use social_nav::config::BenchmarkConfig;
use social_nav::episode::{Episode, Recording, run_episode};
use social_nav::scenario::{Level, generate};

#[test]
fn episode_follows_the_cpu_run() {
    let gpu = match Gpu::new() {
        Ok(gpu) => gpu,
        Err(e) if std::env::var("MPPI_REQUIRE_GPU").is_ok_and(|v| v == "1") => panic!("MPPI_REQUIRE_GPU=1 but {e}"),
        Err(e) => return eprintln!("skipping GPU episode test: {e}"),
    };
    let paper = BenchmarkConfig::paper();
    // The conservatism study's best variant: an adaptively scaled PGIF term (a generated WGSL
    // wrapper around PGIF's) beside a plain PGIF core, so PGIF's functions are shared.
    let best = BenchmarkConfig::load(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../examples/social-nav/configs/ablation/11-pgif-best.toml"),
    )
    .unwrap();
    let recording = Recording {
        trace: true,
        ..Recording::default()
    };
    for (config, level, seed, method) in [
        (&paper, Level::Medium, 0, "pgif"),
        (&paper, Level::Hard, 3, "vanilla"),
        (&best, Level::Hard, 0, "pgif+adaptive+uncertainty+core"),
    ] {
        let scene = generate(level, seed);
        let method = config.method(method).unwrap();
        let noise = noise_seed(seed, 0);
        let cpu = run_episode(config, method, &scene, noise, mppi::SerialBackend::default(), recording).unwrap();
        let wgpu = run_episode(config, method, &scene, noise, WgpuBackend::new(&gpu), recording).unwrap();
        let robot = |e: &Episode| e.trace.as_ref().unwrap().robot.clone();
        let (a, b) = (robot(&cpu), robot(&wgpu));
        let worst = a
            .iter()
            .zip(&b)
            .take(21)
            .map(|(p, q)| (p[0] - q[0]).hypot(p[1] - q[1]))
            .fold(0.0, f64::max);
        eprintln!("{level:?} {seed} {}: worst gap over 20 steps {worst:e} m", method.name);
        assert!(worst <= 1e-3, "{level:?} seed {seed}: robot paths differ by {worst} m");
        assert_eq!(cpu.result.outcome, wgpu.result.outcome);
    }
}
