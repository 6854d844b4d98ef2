//! A config whose buffers would not fit is a typed error before anything is allocated.

use mppi::{ConfigError, Controller, FnCost, FnDynamics, MppiConfig, Problem, SerialBackend};

fn problem() -> Problem {
    let model = FnDynamics::new("integrator", 1, 1, |x: &mut [f32], u: &[f32], dt| x[0] += u[0] * dt).unwrap();
    Problem::new(model).with_cost(FnCost::new("to one", |x: &[f32], _, _| (x[0] - 1.0).powi(2)))
}

fn too_large(config: MppiConfig) -> (String, u64, u64) {
    match Controller::new(config, problem(), SerialBackend::default()) {
        Err(ConfigError::TooLarge { what, bytes, limit }) => (what, bytes, limit),
        Err(other) => panic!("not a size error: {other}"),
        Ok(_) => panic!("the config was accepted"),
    }
}

#[test]
fn huge_sample_counts_and_horizons_are_errors_not_aborts() {
    let base = MppiConfig::for_bounds(&[-1.0], &[1.0]);
    let (what, bytes, limit) = too_large(MppiConfig {
        samples: 100_000_000,
        ..base.clone()
    });
    assert!(what.contains("samples = 100000000") && bytes > limit, "{what}");
    assert!(limit <= mppi::controller::DEFAULT_CEILING);
    let (what, ..) = too_large(MppiConfig {
        horizon: 5_000_000,
        ..base.clone()
    });
    assert!(what.contains("horizon = 5000000"), "{what}");
}

#[test]
fn the_limit_is_raisable_and_lowerable_in_the_config() {
    let base = MppiConfig::for_bounds(&[-1.0], &[1.0]);
    let needed = mppi::controller::solve_bytes(base.samples, base.horizon, 1, 1, 1).unwrap();
    let (_, bytes, limit) = too_large(MppiConfig {
        memory_limit_bytes: Some(needed - 1),
        ..base.clone()
    });
    assert_eq!((bytes, limit), (needed, needed - 1));
    let exact = MppiConfig {
        memory_limit_bytes: Some(needed),
        ..base.clone()
    };
    Controller::new(exact, problem(), SerialBackend::default()).unwrap();
    let text = format!("memory_limit_bytes = 1024\n{}", toml::to_string(&base).unwrap());
    let parsed: MppiConfig = toml::from_str(&text).unwrap();
    assert_eq!(parsed.memory_limit_bytes, Some(1024));
}

/// Bytes of memory and swap, and whether the kernel refuses allocations beyond them (Linux's
/// overcommit modes 0 and 2); `None` where that cannot be read.
fn memory_and_swap() -> Option<(u64, bool)> {
    let info = std::fs::read_to_string("/proc/meminfo").ok()?;
    let kib = |key: &str| -> Option<u64> {
        let line = info.lines().find(|l| l.starts_with(key))?;
        line.split_whitespace().nth(1)?.parse().ok()
    };
    let mode = std::fs::read_to_string("/proc/sys/vm/overcommit_memory").ok()?;
    Some(((kib("MemTotal:")? + kib("SwapTotal:")?) * 1024, mode.trim() != "1"))
}

#[test]
fn a_limit_above_the_machines_memory_gives_an_allocation_error_not_an_abort() {
    // The most rollouts the noise counters allow, one step each: about 190 GB of buffers.
    let huge = MppiConfig {
        samples: u32::MAX as usize,
        horizon: 1,
        memory_limit_bytes: Some(u64::MAX),
        ..MppiConfig::for_bounds(&[-1.0], &[1.0])
    };
    let bytes = mppi::controller::solve_bytes(huge.samples, 1, 1, 1, 1).unwrap();
    match memory_and_swap() {
        Some((memory, true)) if memory < bytes => {}
        _ => {
            eprintln!("note: skipped, this machine could give {bytes} bytes (or does not say)");
            return;
        }
    }
    match Controller::new(huge, problem(), SerialBackend::default()) {
        Err(e @ ConfigError::AllocationFailed { .. }) => {
            let m = e.to_string();
            assert!(
                m.contains("samples = 4294967295, horizon = 1") && m.contains("could not be allocated"),
                "{m}"
            );
        }
        Err(other) => panic!("not an allocation error: {other}"),
        Ok(_) => panic!("the config was accepted"),
    }
}
