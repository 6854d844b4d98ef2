//! The paper's benchmark with the filter: the episode hook, the runner over (method, filter,
//! level, seed), per-(variant, level) summaries and the output files.

use std::fmt::Write as _;
use std::io;
use std::path::{Path, PathBuf};

use mppi::Backend;
use mppi_harness::output::write;
use mppi_harness::sweep::run_parallel;
use mppi_social::backend::Backends;
use mppi_social::benchmark::{Hooks, OutcomeStats, RunPlan, noise_seed, scenes};
use mppi_social::config::{BenchmarkConfig, MethodConfig};
use mppi_social::driver::metrics::{EpisodeMetrics, FairStats};
use mppi_social::driver::{CommandFilter, FilterInput};
use mppi_social::driver::{EpisodeResult, Outcome};
use mppi_social::episode::{Episode, Recording, run_episode, run_episode_with_filter};
use mppi_social::scenario::{Level, Scene};
use mppi_social::stats;
use serde::{Deserialize, Serialize};

use crate::filter::{Pedestrian, SafetyFilter, SafetyFilterConfig, SafetyFilterError};

/// What the filter did during one episode.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct FilterStats {
    /// Filtered steps.
    pub steps: usize,
    /// Steps whose command the filter changed.
    pub changed: usize,
    /// Steps with an active slack (the constraints could not all be met).
    pub slack_steps: usize,
    /// Largest slack of the episode (m/s).
    pub slack_max: f64,
    /// Steps where an anticipation row could not be met.
    pub anticipation_slack_steps: usize,
    /// Steps that took the fallback.
    pub fallbacks: usize,
    /// Steps whose first solve failed and were retried with the second solver.
    pub retries: usize,
    /// Pedestrians left out of the QP, summed over steps.
    pub dropped: usize,
    /// Wall time of each step's QP (update and solve, microseconds).
    pub qp_us: Vec<f64>,
    /// (step, slack) of every step with an active slack.
    pub slack_at: Vec<(usize, f64)>,
    /// (step, solver status) of every step that took the fallback.
    pub fallback_at: Vec<(usize, String)>,
}

/// A [`SafetyFilter`] as social-nav's episode hook: pedestrians from the planner's
/// predictions (current position, chord velocity to the first prediction), the executed
/// command in, the filtered command out.
#[derive(Debug)]
pub struct EpisodeFilter {
    filter: SafetyFilter,
    pedestrians: Vec<Pedestrian>,
    /// What happened so far.
    pub stats: FilterStats,
}

impl EpisodeFilter {
    /// Builds the filter.
    pub fn new(config: &SafetyFilterConfig) -> Result<Self, SafetyFilterError> {
        Ok(Self {
            filter: config.build()?,
            pedestrians: Vec::new(),
            stats: FilterStats::default(),
        })
    }

    /// The filter.
    pub fn filter(&self) -> &SafetyFilter {
        &self.filter
    }
}

/// Pedestrians of a step: current positions and the chord velocity to the first prediction,
/// `(q(t_0) - q(now)) / (t_0 - now)` (the exact displacement over the step for the paper's
/// oracle, whose first prediction is one step ahead), or the current velocity when the first
/// prediction is not later than now. With more than one mode per pedestrian
/// ([`mppi::AgentPredictions::modes`]) each mode is a pedestrian of its own, with its own
/// chord velocity (pedestrian-major, modes in order), so the filter keeps clear of every
/// mode; `max_pedestrians` then counts modes. Without a first prediction ahead the modes
/// share the current velocity and the pedestrian is one.
pub fn pedestrians_of(input: &FilterInput<'_>, out: &mut Vec<Pedestrian>) {
    let agents = input.agents;
    out.clear();
    let ahead = agents
        .times()
        .first()
        .map(|&t| f64::from(t) - input.time)
        .filter(|h| *h > 1e-6);
    let modes = if ahead.is_some() { agents.modes() } else { 1 };
    for (i, a) in agents.current().iter().enumerate() {
        let position = [f64::from(a.position[0]), f64::from(a.position[1])];
        out.extend((0..modes).map(|m| {
            let velocity = match ahead {
                Some(h) => {
                    let next = agents.at_mode(i, m, 0).position;
                    [
                        (f64::from(next[0]) - position[0]) / h,
                        (f64::from(next[1]) - position[1]) / h,
                    ]
                }
                None => [f64::from(a.velocity[0]), f64::from(a.velocity[1])],
            };
            Pedestrian { position, velocity }
        }));
    }
}

impl CommandFilter for EpisodeFilter {
    fn filter(&mut self, input: &FilterInput<'_>) -> Option<[f64; 2]> {
        pedestrians_of(input, &mut self.pedestrians);
        let out = self.filter.filter(input.pose, input.command, &self.pedestrians);
        let s = &mut self.stats;
        s.steps += 1;
        s.changed += usize::from(out.changed);
        s.dropped += out.dropped;
        s.retries += usize::from(out.retried);
        s.anticipation_slack_steps += usize::from(out.anticipation_slack > crate::SLACK_TOLERANCE);
        s.qp_us.push(out.solve_time.as_secs_f64() * 1e6);
        if out.slack_active {
            s.slack_steps += 1;
            s.slack_max = s.slack_max.max(out.slack);
            s.slack_at.push((input.step, out.slack));
        }
        if out.fallback.is_some() {
            s.fallbacks += 1;
            s.fallback_at.push((input.step, format!("{:?}", out.status)));
        }
        out.changed.then_some(out.command)
    }
}

/// An [`EpisodeFilter`] that also keeps what it was given at each step: the time and the
/// pedestrians of [`pedestrians_of`] (to check where a filter's inputs come from).
#[derive(Debug)]
pub struct TracedFilter {
    /// The filter.
    pub inner: EpisodeFilter,
    /// (time, pedestrians) of every step, in order.
    pub used: Vec<(f64, Vec<Pedestrian>)>,
}

impl CommandFilter for TracedFilter {
    fn filter(&mut self, input: &FilterInput<'_>) -> Option<[f64; 2]> {
        let mut pedestrians = Vec::new();
        pedestrians_of(input, &mut pedestrians);
        self.used.push((input.time, pedestrians));
        CommandFilter::filter(&mut self.inner, input)
    }
}

/// Runs one episode, filtered when `filter` is given; returns the episode and, when
/// filtered, what the filter did.
pub fn run_one(
    config: &BenchmarkConfig,
    method: &MethodConfig,
    scene: &Scene,
    noise_seed: u64,
    filter: Option<&SafetyFilterConfig>,
    backend: impl Backend,
    recording: Recording,
) -> Result<(Episode, Option<FilterStats>), SafetyFilterError> {
    match filter {
        None => Ok((
            run_episode(config, method, scene, noise_seed, backend, recording)?,
            None,
        )),
        Some(f) => {
            let mut hook = EpisodeFilter::new(f)?;
            let episode = run_episode_with_filter(config, method, scene, noise_seed, backend, recording, &mut hook)?;
            Ok((episode, Some(hook.stats)))
        }
    }
}

/// A compared planner: a social-nav method with or without the filter.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Variant {
    /// The social-nav method (`vanilla`, `pgif`).
    pub method: String,
    /// With the safety filter.
    pub filtered: bool,
}

impl Variant {
    /// Every method with each of `filtered` (without and with the filter), method by method.
    pub fn grid(methods: &[String], filtered: &[bool]) -> Vec<Variant> {
        methods
            .iter()
            .flat_map(|m| {
                filtered.iter().map(move |&f| Variant {
                    method: m.clone(),
                    filtered: f,
                })
            })
            .collect()
    }

    /// `method` or `method+cbf`.
    pub fn label(&self) -> String {
        if self.filtered {
            format!("{}+cbf", self.method)
        } else {
            self.method.clone()
        }
    }
}

/// One finished episode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Record {
    /// The variant's label.
    pub variant: String,
    /// The social-nav method.
    pub method: String,
    /// With the filter.
    pub filtered: bool,
    /// Scene level.
    pub level: Level,
    /// Scene seed.
    pub seed: u32,
    /// Repeat index.
    pub repeat: u32,
    /// Planner noise seed ([`noise_seed`]).
    pub noise_seed: u64,
    /// social-nav's measurements.
    pub result: EpisodeResult,
    /// What the filter did (filtered variants).
    pub filter: Option<FilterStats>,
}

/// Runs every (scene, repeat, variant) of `plan` on `threads` threads (0: one per core), one
/// single-threaded controller and one filter per episode, with `hooks` between episodes;
/// records in (level, seed, repeat, variant) order whatever the scheduling.
pub fn run_benchmark(
    config: &BenchmarkConfig,
    filter: &SafetyFilterConfig,
    plan: &RunPlan,
    variants: &[Variant],
    backends: &Backends,
    threads: usize,
    hooks: Hooks<'_>,
) -> Result<Vec<Record>, SafetyFilterError> {
    config.validate()?;
    filter.validate()?;
    let mut methods = Vec::new();
    for v in variants {
        let m = config.method(&v.method).ok_or_else(|| {
            mppi::ConfigError::invalid("methods", &v.method, "no such method in the benchmark config")
        })?;
        methods.push((v, m));
    }
    let scenes = scenes(plan);
    let mut jobs = Vec::new();
    for scene in &scenes {
        for repeat in 0..plan.noise_seeds {
            for &(variant, method) in &methods {
                jobs.push((scene, repeat, variant, method));
            }
        }
    }
    run_parallel(&jobs, threads, |&(scene, repeat, variant, method)| {
        let seed = noise_seed(scene.seed, repeat);
        let f = variant.filtered.then_some(filter);
        let (episode, stats) =
            hooks.episode(|| run_one(config, method, scene, seed, f, backends.make(), Recording::default()))?;
        Ok(Record {
            variant: variant.label(),
            method: variant.method.clone(),
            filtered: variant.filtered,
            level: scene.level,
            seed: scene.seed,
            repeat,
            noise_seed: seed,
            result: episode.result,
            filter: stats,
        })
    })
}

/// Results of one (variant, level).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// Variant label.
    pub variant: String,
    /// Level.
    pub level: Level,
    /// Rates with Wilson intervals (no timeout interval), path lengths, distances, timings
    /// (planning time includes the filter).
    #[serde(flatten)]
    pub stats: OutcomeStats,
    /// Filtered variants: share of steps whose command the filter changed.
    pub changed_share: Option<f64>,
    /// Filtered variants: steps with an active slack.
    pub slack_steps: Option<usize>,
    /// Filtered variants: episodes with an active slack at some step.
    pub slack_episodes: Option<usize>,
    /// Filtered variants: largest slack (m/s).
    pub slack_max: Option<f64>,
    /// Filtered variants: steps where an anticipation row could not be met.
    pub anticipation_slack_steps: Option<usize>,
    /// Filtered variants: fallbacks taken.
    pub fallbacks: Option<usize>,
    /// Filtered variants: solves retried with the second solver.
    pub retries: Option<usize>,
    /// Filtered variants: mean QP time per step (microseconds).
    pub qp_us_mean: Option<f64>,
    /// Filtered variants: 95th percentile of the QP time per step (microseconds).
    pub qp_us_p95: Option<f64>,
}

/// One summary per (variant, level), variants in the given order, levels in plan order.
pub fn summarize(plan: &RunPlan, variants: &[Variant], records: &[Record]) -> Vec<Summary> {
    let mut out = Vec::new();
    for v in variants {
        let label = v.label();
        for &level in &plan.levels {
            let rs: Vec<&Record> = records
                .iter()
                .filter(|r| r.variant == label && r.level == level)
                .collect();
            if !rs.is_empty() {
                out.push(summary_of(&label, level, &rs));
            }
        }
    }
    out
}

fn summary_of(variant: &str, level: Level, rs: &[&Record]) -> Summary {
    let results: Vec<&EpisodeResult> = rs.iter().map(|r| &r.result).collect();
    let fs: Vec<&FilterStats> = rs.iter().filter_map(|r| r.filter.as_ref()).collect();
    let filtered = !fs.is_empty();
    let qp: Vec<f64> = fs.iter().flat_map(|f| f.qp_us.iter().copied()).collect();
    let sum = |g: fn(&FilterStats) -> usize| fs.iter().map(|f| g(f)).sum::<usize>();
    let filter_steps = sum(|f| f.steps);
    Summary {
        variant: variant.into(),
        level,
        stats: OutcomeStats::wilson(&results, false),
        changed_share: filtered.then(|| sum(|f| f.changed) as f64 / filter_steps.max(1) as f64),
        slack_steps: filtered.then(|| sum(|f| f.slack_steps)),
        slack_episodes: filtered.then(|| fs.iter().filter(|f| f.slack_steps > 0).count()),
        slack_max: filtered.then(|| fs.iter().map(|f| f.slack_max).fold(0.0, f64::max)),
        anticipation_slack_steps: filtered.then(|| sum(|f| f.anticipation_slack_steps)),
        fallbacks: filtered.then(|| sum(|f| f.fallbacks)),
        retries: filtered.then(|| sum(|f| f.retries)),
        qp_us_mean: filtered.then(|| stats::mean(&qp)),
        qp_us_p95: filtered.then(|| stats::quantile(&qp, 0.95)),
    }
}

/// The results as a markdown table.
pub fn markdown_table(summaries: &[Summary]) -> String {
    let mut s = String::from(
        "| variant | level | success % | collision % | timeout % | min dist mean / min, m | path successes, m | \
         filter changed, % of steps | slack steps (episodes) | anticipation slack steps | fallbacks (retries) | \
         QP us mean / p95 | ms/step | ",
    );
    writeln!(s, "{} |", FairStats::HEADER).expect("writing to a String");
    writeln!(
        s,
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|{}|",
        FairStats::SEPARATOR
    )
    .expect("writing to a String");
    let opt = |v: Option<String>| v.unwrap_or_else(|| "-".into());
    for x in summaries {
        let [success, collision, timeout] = x.stats.rate_cells();
        writeln!(
            s,
            "| {} | {} | {} | {} | {} | {:.2} / {:.2} | {} | {} | {} | {} | {} | {} | {:.2} | {} |",
            x.variant,
            x.level,
            success,
            collision,
            timeout,
            x.stats.min_distance_mean,
            x.stats.min_distance_min,
            opt(x.stats.path_length_success_mean.map(|v| format!("{v:.2}"))),
            opt(x.changed_share.map(|v| format!("{:.1}", 100.0 * v))),
            opt(x.slack_steps.zip(x.slack_episodes).map(|(s, e)| format!("{s} ({e})"))),
            opt(x.anticipation_slack_steps.map(|a| a.to_string())),
            opt(x.fallbacks.zip(x.retries).map(|(f, r)| format!("{f} ({r})"))),
            opt(x.qp_us_mean.zip(x.qp_us_p95).map(|(m, p)| format!("{m:.0} / {p:.0}"))),
            x.stats.ms_per_step_mean,
            x.stats.fair.cells(),
        )
        .expect("writing to a String");
    }
    s
}

/// One CSV row per episode, the fair metrics before the last two columns (wall-clock
/// measurements).
pub fn episodes_csv(records: &[Record]) -> String {
    let mut s = format!(
        "variant,level,seed,repeat,noise_seed,outcome,steps,path_length,min_distance,changed_steps,slack_steps,\
         slack_max,fallbacks,{},ms_per_step,qp_us_mean\n",
        EpisodeMetrics::CSV_HEADER
    );
    for r in records {
        let e = &r.result;
        let f = r.filter.as_ref();
        let qp = f.map_or(String::new(), |f| format!("{:.2}", stats::mean(&f.qp_us)));
        writeln!(
            s,
            "{},{},{},{},{},{},{},{:.6},{:.6},{},{},{},{},{},{:.4},{}",
            r.variant,
            r.level,
            r.seed,
            r.repeat,
            r.noise_seed,
            e.outcome.as_str(),
            e.steps,
            e.path_length,
            e.min_distance,
            f.map_or(String::new(), |f| f.changed.to_string()),
            f.map_or(String::new(), |f| f.slack_steps.to_string()),
            f.map_or(String::new(), |f| format!("{:.6}", f.slack_max)),
            f.map_or(String::new(), |f| f.fallbacks.to_string()),
            e.metrics.csv_cells(),
            e.mean_ms(),
            qp,
        )
        .expect("writing to a String");
    }
    s
}

/// Every collision of a filtered variant, with what the filter did before it.
pub fn collisions_markdown(records: &[Record]) -> String {
    let mut s = String::from(
        "| variant | level | seed | noise seed | collision step | min dist, m | slack steps (last 10 before the \
         collision) | largest slack, m/s | fallbacks |\n|---|---|---|---|---|---|---|---|---|\n",
    );
    let mut any = false;
    for r in records.iter().filter(|r| r.result.outcome == Outcome::Collision) {
        let Some(f) = &r.filter else { continue };
        any = true;
        let last = r.result.steps.saturating_sub(1);
        let recent: Vec<String> = f
            .slack_at
            .iter()
            .filter(|(k, _)| *k + 10 > last)
            .map(|(k, v)| format!("{k}: {v:.3}"))
            .collect();
        writeln!(
            s,
            "| {} | {} | {} | {} | {} | {:.3} | {} | {:.3} | {} |",
            r.variant,
            r.level,
            r.seed,
            r.noise_seed,
            last,
            r.result.min_distance,
            if recent.is_empty() {
                "none".into()
            } else {
                recent.join(", ")
            },
            f.slack_max,
            f.fallbacks,
        )
        .expect("writing to a String");
    }
    if !any {
        s.push_str("| (no collision with the filter) | | | | | | | | |\n");
    }
    s.push_str("\nFallbacks (step: solver status):\n\n");
    let mut none = true;
    for r in records {
        if let Some(f) = r.filter.as_ref().filter(|f| !f.fallback_at.is_empty()) {
            none = false;
            let at: Vec<String> = f.fallback_at.iter().map(|(k, st)| format!("{k}: {st}")).collect();
            writeln!(s, "- {} {} seed {}: {}", r.variant, r.level, r.seed, at.join(", ")).expect("writing to a String");
        }
    }
    if none {
        s.push_str("- none\n");
    }
    s
}

/// Writes summary.json, episodes.csv, collisions.md, filter.toml and table.md into `dir`.
pub fn write_all(
    dir: &Path,
    filter: &SafetyFilterConfig,
    records: &[Record],
    summaries: &[Summary],
) -> io::Result<Vec<PathBuf>> {
    mppi::files::create_dir(dir)?;
    let json = serde_json::to_string_pretty(summaries).expect("summaries serialise");
    Ok(vec![
        write(dir, "summary.json", &json)?,
        write(dir, "episodes.csv", &episodes_csv(records))?,
        write(dir, "collisions.md", &collisions_markdown(records))?,
        write(dir, "filter.toml", &toml::to_string(filter).expect("configs serialise"))?,
        write(dir, "table.md", &markdown_table(summaries))?,
    ])
}
