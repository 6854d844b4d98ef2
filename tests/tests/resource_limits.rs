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
    assert!(limit <= mppi::limits::DEFAULT_CEILING);
    let (what, ..) = too_large(MppiConfig {
        horizon: 5_000_000,
        ..base.clone()
    });
    assert!(what.contains("horizon = 5000000"), "{what}");
}

#[test]
fn the_limit_is_raisable_and_lowerable_in_the_config() {
    let base = MppiConfig::for_bounds(&[-1.0], &[1.0]);
    let needed = mppi::limits::solve_bytes(base.samples, base.horizon, 1, 1, 1).unwrap();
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

#[test]
fn a_limit_above_the_machines_memory_gives_an_allocation_error_not_an_abort() {
    let base = MppiConfig::for_bounds(&[-1.0], &[1.0]);
    // About 2^52 bytes of buffers: more than any address space gives, whatever the machine.
    let huge = MppiConfig {
        samples: 1 << 40,
        horizon: 1000,
        memory_limit_bytes: Some(u64::MAX),
        ..base.clone()
    };
    match Controller::new(huge, problem(), SerialBackend::default()) {
        Err(e @ ConfigError::AllocationFailed { .. }) => {
            let m = e.to_string();
            assert!(
                m.contains("samples = 1099511627776, horizon = 1000") && m.contains("could not be allocated"),
                "{m}"
            );
        }
        Err(other) => panic!("not an allocation error: {other}"),
        Ok(_) => panic!("the config was accepted"),
    }
    // A size that overflows the estimate is refused the same way.
    let overflowing = MppiConfig {
        samples: usize::MAX / 2,
        memory_limit_bytes: Some(u64::MAX),
        ..base
    };
    let e = Controller::new(overflowing, problem(), SerialBackend::default())
        .err()
        .unwrap();
    assert!(
        matches!(e, ConfigError::AllocationFailed { bytes: u64::MAX, .. }),
        "{e}"
    );
}
