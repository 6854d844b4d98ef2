//! Safety-filter runs split across machines: each shard (social-nav's [`Shard`]) runs a
//! contiguous part of the scene seeds and writes a [`FilterShardOutput`]; [`merge`] puts the
//! outputs of every shard together into the records one run over all the seeds gives, in
//! the same order and bit for bit except the timings. The shard files are TOML, written and
//! read by social-nav's [`mppi_social::shard`] helpers.

use mppi_social::benchmark::RunPlan;
use mppi_social::config::BenchmarkConfig;
use mppi_social::merge::Merge;
use mppi_social::shard::{
    PlanEpisode, Shard, ShardFile, ShardRecord, Sourced, all_finite, check_result, check_shards, finite, in_plan_order,
    in_plan_part,
};
use serde::{Deserialize, Serialize};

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

impl Merge for FilterShardOutput {
    type Merged = MergedRun;

    fn merge(outputs: &[Sourced<Self>]) -> Result<MergedRun, String> {
        merge(outputs)
    }
}

impl ShardRecord for Record {
    type Episode = PlanEpisode;

    fn episode(&self) -> PlanEpisode {
        PlanEpisode::new(&self.variant, self.level, self.seed, self.repeat)
    }

    /// social-nav's result ([`check_result`]), and what the filter did: every value finite.
    fn check_values(&self) -> Result<(), String> {
        check_result("result", &self.result)?;
        if let Some(f) = &self.filter {
            finite("filter.slack_max", f.slack_max)?;
            all_finite("filter.qp_us", f.qp_us.iter().copied())?;
            all_finite("filter.slack_at", f.slack_at.iter().map(|&(_, slack)| slack))?;
        }
        Ok(())
    }
}

/// The outputs of every shard of one run as that run. Fails, naming the shard's file and the
/// record, when the outputs come from different runs, when a shard is missing or given twice,
/// or when a record is not finite where its type says so, outside its shard's part of the
/// plan, repeated or missing (social-nav's [`check_shards`]).
pub fn merge(outputs: &[Sourced<FilterShardOutput>]) -> Result<MergedRun, String> {
    let labels: Vec<String> = outputs
        .first()
        .map_or_else(Vec::new, |o| o.output.variants.iter().map(Variant::label).collect());
    check_shards(
        outputs,
        |o| (&o.config, &o.filter, &o.plan, &o.variants),
        |o| &o.records,
        |o, episode| in_plan_part(&o.plan, o.shard, &labels, episode),
    )?;
    let first = &outputs[0].output;
    let records = in_plan_order(&first.plan, &labels, outputs.iter().flat_map(|o| &o.output.records))?;
    Ok(MergedRun {
        filter: first.filter.clone(),
        plan: first.plan.clone(),
        variants: first.variants.clone(),
        records,
    })
}
