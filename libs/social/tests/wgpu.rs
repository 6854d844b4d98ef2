//! The benchmark on the wgpu backend (`cargo test -p mppi-social --features wgpu`): every shipped
//! preset assembles into a valid kernel, and a closed-loop episode follows the CPU run. The
//! episode test fails without an adapter unless `MPPI_SKIP_GPU=1` says to skip it.
#![cfg(feature = "wgpu")]

use std::path::Path;

use mppi_social::benchmark::noise_seed;
use mppi_social::config::BenchmarkConfig;
use mppi_social::episode::{Episode, Recording, run_episode};
use mppi_social::scenario::{Level, generate};
use mppi_wgpu::{Gpu, Kernel, WgpuBackend, kernel::validate};

fn configs() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/social-nav/configs")
}

#[test]
fn every_preset_assembles_into_a_valid_kernel() {
    let dir = configs();
    let presets = std::fs::read_dir(dir.join("ablation"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .chain([dir.join("paper.toml"), dir.join("library-default.toml")]);
    let mut checked = 0;
    for path in presets {
        let config = BenchmarkConfig::load(&path).unwrap();
        for method in &config.methods {
            // Adaptive-weight methods wrap a term in a scaled cost with generated WGSL.
            let problem = method.build().unwrap().problem;
            let kernel = Kernel::assemble(&problem, config.mppi.horizon).unwrap();
            if let Err(e) = validate(kernel.source()) {
                panic!("{} / {}: {e}", path.display(), method.name);
            }
            checked += 1;
        }
    }
    assert!(checked >= 13, "only {checked} methods found");
}

/// A closed-loop episode on wgpu stays within 1e-3 m of the CPU run for the first 20 steps and
/// ends the same way.
#[test]
fn episode_follows_the_cpu_run() {
    let Some(gpu) = Gpu::for_tests().expect("no GPU adapter: install Mesa's lavapipe, or set MPPI_SKIP_GPU=1 to skip")
    else {
        return;
    };
    let paper = BenchmarkConfig::paper();
    // The conservatism study's best variant: an adaptively scaled PGIF term (a generated WGSL
    // wrapper around PGIF's) beside a plain PGIF core, so PGIF's functions are shared.
    let best = BenchmarkConfig::load(&configs().join("ablation/11-pgif-best.toml")).unwrap();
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
