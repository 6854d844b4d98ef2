//! A shard file of a split run: the first byte picks the kind (a social-nav run, a
//! conservatism study, an ETH/UCY replay), the rest is the file's TOML. Parse it, then merge
//! it alone (as shard 0 of 1). Any input may be an error; none may panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use mppi_ethucy::shard::ReplayShardOutput;
use mppi_social::ablation::AblationShardOutput;
use mppi_social::shard::{ShardFile, ShardOutput, Sourced};

fuzz_target!(|data: &[u8]| {
    let Some((&kind, rest)) = data.split_first() else {
        return;
    };
    let Ok(text) = std::str::from_utf8(rest) else { return };
    match kind % 3 {
        0 => {
            if let Ok(output) = ShardOutput::from_toml(text, "fuzz") {
                let _ = mppi_social::shard::merge(&[Sourced::new("fuzz", output)]);
            }
        }
        1 => {
            if let Ok(output) = AblationShardOutput::from_toml(text, "fuzz") {
                let _ = mppi_social::ablation::merge(&[Sourced::new("fuzz", output)]);
            }
        }
        _ => {
            if let Ok(output) = ReplayShardOutput::from_toml(text, "fuzz") {
                let _ = mppi_ethucy::shard::merge(&[Sourced::new("fuzz", output)]);
            }
        }
    }
});
