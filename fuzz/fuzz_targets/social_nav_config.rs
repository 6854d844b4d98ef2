//! A social-navigation benchmark config: parse and validate (which builds every method's
//! problem). Any input may be an error; none may panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    if let Ok(config) = mppi_social::config::BenchmarkConfig::from_toml(text, "fuzz") {
        // What parses must print and parse back.
        let again = mppi_social::config::BenchmarkConfig::from_toml(&config.to_toml(), "fuzz again");
        assert!(again.is_ok(), "{again:?}");
    }
});
