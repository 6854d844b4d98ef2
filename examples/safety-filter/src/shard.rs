//! Safety-filter runs split across machines: each shard (social-nav's [`Shard`]) runs a
//! contiguous part of the scene seeds and writes a [`FilterShardOutput`]; [`merge`] puts the
//! outputs of every shard together into the records one run over all the seeds gives, in
//! the same order and bit for bit except the timings. The shard files are TOML, written and
//! read by social-nav's [`social_nav::shard`] helpers.

use serde::{Deserialize, Serialize};
use social_nav::benchmark::RunPlan;
use social_nav::config::BenchmarkConfig;
use social_nav::shard::{Shard, ShardFile, check_parts, in_plan_order};

use crate::benchmark::{Record, Variant};
use crate::filter::SafetyFilterConfig;

/// What a shard of a safety-filter run writes: the whole run (benchmark config, filter,
/// plan, variants), which part, and the records of its episodes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FilterShardOutput {
    /// The benchmark config, as TOML ([`BenchmarkConfig::to_toml`]).
    pub config: String,
    /// The filter.
    pub filter: SafetyFilterConfig,
    /// The whole run's plan, every shard's seeds.
    pub plan: RunPlan,
    /// The compared variants, in run order.
    pub variants: Vec<Variant>,
    /// Which part this is.
    pub shard: Shard,
    /// This part's records, in the order of [`crate::benchmark::run_benchmark`].
    pub records: Vec<Record>,
}

/// A merged run: what [`crate::benchmark::run_benchmark`] was given, and its records.
#[derive(Debug, Clone, PartialEq)]
pub struct MergedRun {
    /// The filter.
    pub filter: SafetyFilterConfig,
    /// The whole run's plan.
    pub plan: RunPlan,
    /// The variants, in run order.
    pub variants: Vec<Variant>,
    /// Every record, in (level, seed, repeat, variant) order.
    pub records: Vec<Record>,
}

impl FilterShardOutput {
    /// The output of running `shard` of `plan`, giving `records`.
    pub fn new(
        config: &BenchmarkConfig,
        filter: &SafetyFilterConfig,
        plan: &RunPlan,
        variants: &[Variant],
        shard: Shard,
        records: Vec<Record>,
    ) -> Self {
        Self {
            config: config.to_toml(),
            filter: filter.clone(),
            plan: plan.clone(),
            variants: variants.to_vec(),
            shard,
            records,
        }
    }
}

impl ShardFile for FilterShardOutput {
    fn shard(&self) -> Shard {
        self.shard
    }
}

/// The outputs of every shard of one run as that run. Fails, saying why, when the outputs
/// come from different runs, when a shard is missing or given twice, or when an episode is
/// missing, repeated or outside the plan.
pub fn merge(outputs: &[FilterShardOutput]) -> Result<MergedRun, String> {
    let parts: Vec<_> = outputs
        .iter()
        .map(|o| (o.shard, (&o.config, &o.filter, &o.plan, &o.variants)))
        .collect();
    check_parts(&parts)?;
    let first = &outputs[0];
    let labels: Vec<String> = first.variants.iter().map(Variant::label).collect();
    let all = outputs.iter().flat_map(|o| &o.records);
    let records = in_plan_order(&first.plan, &labels, all, |r: &Record| {
        (r.level, r.seed, r.repeat, r.variant.as_str())
    })?;
    Ok(MergedRun {
        filter: first.filter.clone(),
        plan: first.plan.clone(),
        variants: first.variants.clone(),
        records,
    })
}
