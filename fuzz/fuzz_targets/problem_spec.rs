//! A run file (TOML problem spec): parse, build, solve a few steps. Any input may be an
//! error; none may panic or abort.
#![no_main]

use libfuzzer_sys::fuzz_target;
use mppi_problems::config_run::BackendSpec;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(mut spec) = mppi_problems::config_run::parse(text, "fuzz") else {
        return;
    };
    // A few small steps per input: the fuzzer's time and memory go to variety, not size.
    spec.steps = spec.steps.min(3);
    spec.mppi.memory_limit_bytes = Some(64 << 20);
    if let BackendSpec::Rayon { threads, chunk } = spec.backend {
        spec.backend = BackendSpec::Rayon {
            threads: threads.min(2),
            chunk,
        };
    }
    let _ = mppi_problems::config_run::run(&spec, |_| {});
});
