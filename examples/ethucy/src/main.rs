//! `ethucy`: scores pedestrian predictors on ETH/UCY files with the standard protocol
//! (8 observed, 12 predicted frames; ADE, FDE) and writes table.md and results.json; with
//! `--replay`, runs the replay navigation benchmark on the same files instead and writes
//! replay_table.md, replay_summary.json and replay_episodes.json.

use std::path::{Path, PathBuf};

use clap::Parser;
use ethucy::benchmark::{ReplayRecord, ReplayScene, run_one, run_replays, summarize};
use ethucy::eval::{self, Protocol};
use ethucy::methods::{NamedConfig, ReplayMethod, select};
use ethucy::replay::Perception;
use ethucy::scenarios::{Scenario, ScenarioKind, ScenarioPlan, SceneGeometry, scenarios};
use ethucy::shard::{ReplayShardOutput, merge, restrict};
use ethucy::split::{Split, split_of};
use mppi_predictors::ConstantVelocity;
use safety_filter::SafetyFilterConfig;
use social_nav::benchmark::noise_seed;
use social_nav::config::BenchmarkConfig;
use social_nav::crowd::PedestrianMode;
use social_nav::driver::record::{EpisodeRecording, Recorder};
use social_nav::shard::Shard;

/// Scores constant velocity (last step and observation mean), constant turn rate and circular
/// orbit predictors on ETH/UCY files; writes table.md and results.json into --out. With
/// --replay: the replay navigation benchmark among the recorded pedestrians instead.
#[derive(Debug, Parser)]
#[command(
    version,
    about,
    args_conflicts_with_subcommands = true,
    subcommand_negates_reqs = true
)]
struct Args {
    #[command(subcommand)]
    command: Option<Command>,
    /// Data files in the `frame id x y` format (repeatable or space separated).
    #[arg(long, num_args = 1.., required = true)]
    data: Vec<PathBuf>,
    /// Seconds per annotated frame (0.4: the benchmark convention; ETH's true step is about
    /// 0.667 s).
    #[arg(long, default_value_t = 0.4)]
    frame_step: f64,
    /// Output folder.
    #[arg(long, default_value = "results/ethucy")]
    out: PathBuf,
    /// Run the replay navigation benchmark instead of the predictor evaluation.
    #[arg(long)]
    replay: bool,
    #[command(flatten)]
    replay_args: ReplayArgs,
}

/// What to do instead of an evaluation or a replay run.
#[derive(Debug, clap::Subcommand)]
enum Command {
    /// Merge the shard files of one replay run (`--replay --shard`) into the files one run
    /// over all its windows writes (replay_table.md, replay_summary.json,
    /// replay_episodes.json), the same except the timings.
    Merge {
        /// The shard files, every shard of the run once, in any order.
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// Output folder.
        #[arg(long, default_value = "results/ethucy")]
        out: PathBuf,
    },
}

/// Options of the replay benchmark.
#[derive(Debug, clap::Args)]
#[command(next_help_heading = "Replay (with --replay)")]
struct ReplayArgs {
    /// Start times (windows) per scene and scenario kind.
    #[arg(long, default_value_t = 100)]
    windows: usize,
    /// Scenario kinds, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "crossing,along")]
    kinds: Vec<ScenarioKind>,
    /// Methods as `method@config`; configs: `paper` (built-in preset), `library-default`
    /// (social-nav's configs/library-default.toml) and the file stem of each --config.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "vanilla@paper,pgif@paper,pgif@library-default"
    )]
    methods: Vec<String>,
    /// More benchmark configs (social-nav TOML), named by file stem (repeatable).
    #[arg(long)]
    config: Vec<PathBuf>,
    /// Step limit per metre of start-goal distance (default: the paper's 200 steps for 14 m).
    #[arg(long, default_value_t = 200.0 / 14.0)]
    steps_per_metre: f64,
    /// Observation intervals the constant-velocity prediction averages over.
    #[arg(long, default_value_t = 1)]
    cv_window: usize,
    /// Annotations kept per observed pedestrian.
    #[arg(long, default_value_t = 8)]
    history: usize,
    /// Worker threads for episodes (0: one per core).
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Also run every method through the CBF-QP safety filter (rows `LABEL+cbf`).
    #[arg(long)]
    filter: bool,
    /// Safety filter config (TOML) for --filter; default: the safety-filter crate's built-in
    /// parameters.
    #[arg(long)]
    filter_config: Option<PathBuf>,
    /// Record every step of one scenario per method as JSON (`record_METHOD_FILE_KIND_WINDOW.json`
    /// in --out; format: docs/episode-metrics.md), e.g. `--record crowds_zara01.txt:crossing:3`.
    #[arg(long, value_name = "FILE:KIND:WINDOW")]
    record: Option<String>,
    /// Pedestrians `scripted` (as recorded, the default) or `reactive` (heading for their
    /// recorded positions, avoiding the robot and each other by ORCA); default: each config's
    /// `[crowd] mode`.
    #[arg(long, value_enum)]
    pedestrians: Option<PedestrianMode>,
    /// Keep only the windows of one half of each recording's timeline (the fixed protocol:
    /// `tuning` the first, `report` the second; windows across the midpoint are in neither).
    #[arg(long, value_enum)]
    split: Option<Split>,
    /// Stride of the rollouts kept in --record's files.
    #[arg(long, default_value_t = 16)]
    record_stride: usize,
    /// Run only part INDEX (from 0) of COUNT contiguous parts of the windows, e.g. `0/4`, of
    /// every scene and kind, and write its episodes to `shard-INDEX-of-COUNT.toml` in --out
    /// for `ethucy merge` (no other files or recordings).
    #[arg(long, value_name = "INDEX/COUNT", conflicts_with = "record")]
    shard: Option<Shard>,
}

fn main() {
    let args = Args::parse();
    let run = match (&args.command, args.replay) {
        (Some(Command::Merge { files, out }), _) => merge_shards(files, out),
        (None, true) => replay(&args),
        (None, false) => evaluate(&args),
    };
    if let Err(e) = run {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}

/// Writes `contents` into `out/name`, naming the file on error.
fn write(out: &Path, name: &str, contents: &str) -> Result<(), String> {
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let path = out.join(name);
    std::fs::write(&path, contents).map_err(|e| format!("{}: {e}", path.display()))
}

fn evaluate(args: &Args) -> Result<(), Box<dyn std::error::Error>> {
    let protocol = Protocol::default();
    let rows = eval::evaluate_files(&args.data, args.frame_step, &protocol)?;
    let mut table = format!(
        "Standard protocol: {} observed, {} predicted frames, frame step {} s.\n\n\
         | file | predictor | windows | pairs | ADE, m | FDE, m |\n|---|---|---|---|---|---|\n",
        protocol.observed, protocol.predicted, args.frame_step
    );
    let metres = |v: Option<f64>| v.map_or("n/a".into(), |v| format!("{v:.3}"));
    for r in &rows {
        table += &format!(
            "| {} | {} | {} | {} | {} | {} |\n",
            r.file,
            r.predictor,
            r.score.windows,
            r.score.pairs,
            metres(r.score.ade),
            metres(r.score.fde)
        );
    }
    print!("{table}");
    write(&args.out, "table.md", &table)?;
    let json = serde_json::json!({
        "frame_step": args.frame_step,
        "protocol": protocol,
        "rows": rows,
    });
    write(
        &args.out,
        "results.json",
        &(serde_json::to_string_pretty(&json)? + "\n"),
    )?;
    eprintln!("wrote {}", args.out.display());
    let unmeasured: Vec<&str> = rows
        .iter()
        .filter(|r| r.score.pairs == 0)
        .map(|r| r.file.as_str())
        .collect();
    if !unmeasured.is_empty() {
        return Err(format!(
            "no complete {}-frame window with two pedestrians in {} (rows n/a)",
            protocol.len(),
            unmeasured.join(", ")
        )
        .into());
    }
    Ok(())
}

fn replay(args: &Args) -> Result<(), Box<dyn std::error::Error>> {
    let r = &args.replay_args;
    if r.windows == 0 || r.history == 0 || r.cv_window == 0 {
        return Err("--windows, --history and --cv-window must be at least 1".into());
    }
    if !(r.steps_per_metre.is_finite() && r.steps_per_metre > 0.0) {
        return Err(format!("--steps-per-metre must be finite and > 0, got {}", r.steps_per_metre).into());
    }
    let mut configs = NamedConfig::presets();
    for path in &r.config {
        configs.push(NamedConfig {
            name: path
                .file_stem()
                .map_or("config".into(), |s| s.to_string_lossy().into_owned()),
            config: BenchmarkConfig::load(path)?,
        });
    }
    if let Some(mode) = r.pedestrians {
        for c in &mut configs {
            c.config.crowd.mode = mode;
        }
    }
    let filter = filter_config(r)?;
    let mut methods = select(&configs, &r.methods)?;
    if let Some(f) = &filter {
        let filtered: Vec<_> = methods.iter().map(|m| m.filtered(f)).collect();
        methods.extend(filtered);
    }
    let datasets = args
        .data
        .iter()
        .map(|p| ethucy::load(p, args.frame_step))
        .collect::<Result<Vec<_>, _>>()?;
    // Scenarios follow the first method's robot step (0.1 s in both presets).
    let plan = ScenarioPlan {
        windows: r.windows,
        steps_per_metre: r.steps_per_metre,
        dt: f64::from(methods[0].config.mppi.dt),
        ..ScenarioPlan::default()
    };
    let mut scenes = Vec::new();
    let mut scene_info = Vec::new();
    for data in &datasets {
        let name = data.file_name();
        let geometry =
            SceneGeometry::estimate(data).ok_or_else(|| format!("{name}: no pedestrian moves, no main flow"))?;
        let mut all = Vec::new();
        let mut skipped = Vec::new();
        for &kind in &r.kinds {
            let mut set = scenarios(data, &geometry, kind, &plan).map_err(|e| format!("{name}: {e}"))?;
            let generated = set.scenarios.len();
            if let Some(half) = r.split {
                set.scenarios.retain(|s| split_of(data, s, plan.dt) == Some(half));
            }
            eprintln!(
                "{name}: {} {} scenarios ({} windows skipped, {} outside the split), {:.1} m, {} steps",
                set.scenarios.len(),
                kind.as_str(),
                set.skipped,
                generated - set.scenarios.len(),
                set.scenarios.first().map_or(f64::NAN, |s| s.distance()),
                set.scenarios.first().map_or(0, |s| s.max_steps),
            );
            skipped.push(serde_json::json!({"kind": kind, "scenarios": set.scenarios.len(), "skipped": set.skipped, "outside_split": generated - set.scenarios.len()}));
            all.extend(set.scenarios);
        }
        scene_info.push(serde_json::json!({"file": name, "geometry": geometry, "scenario_sets": skipped}));
        scenes.push(ReplayScene {
            name,
            data,
            scenarios: all,
        });
    }
    let predictor = ConstantVelocity { window: r.cv_window };
    let perception = Perception {
        predictor: &predictor,
        history: r.history,
    };
    if let Some(target) = &r.record {
        record(args, target, &scenes, &methods, perception)?;
    }
    let pedestrians = r
        .pedestrians
        .map_or("as each config says".into(), |m| format!("{m:?}").to_lowercase());
    // What every shard of this run shares; the scene infos count the whole run's scenarios.
    let run = serde_json::json!({
        "frame_step": args.frame_step,
        "plan": plan,
        "cv_window": r.cv_window,
        "history": r.history,
        "pedestrians": pedestrians,
        "split": r.split,
        "methods": methods.iter().map(ReplayMethod::label).collect::<Vec<_>>(),
        "configs": configs.iter().map(|c| (c.name.clone(), c.config.to_toml())).collect::<std::collections::BTreeMap<_, _>>(),
        "filter": filter,
        "scenes": scene_info,
    });
    if let Some(shard) = r.shard {
        restrict(&mut scenes, shard, r.windows);
    }
    let started = std::time::Instant::now();
    let records = run_replays(&scenes, &methods, perception, r.threads, &|| {})?;
    let wall_s = started.elapsed().as_secs_f64();
    if let Some(shard) = r.shard {
        let output = ReplayShardOutput {
            run: serde_json::to_string(&run)?,
            files: scenes.iter().map(|s| s.name.clone()).collect(),
            kinds: r.kinds.clone(),
            windows: r.windows,
            shard,
            records,
        };
        let path = output.write(&args.out)?;
        println!(
            "shard {shard}: {} episodes in {wall_s:.1} s wall time; wrote {}",
            output.records.len(),
            path.display()
        );
        return Ok(());
    }
    write_replay(&args.out, run, &records, wall_s)
}

/// `ethucy merge`: the shard files of one run as that run's files.
fn merge_shards(files: &[PathBuf], out: &Path) -> Result<(), Box<dyn std::error::Error>> {
    let outputs = files
        .iter()
        .map(|f| ReplayShardOutput::load(f))
        .collect::<Result<Vec<_>, _>>()?;
    let records = merge(&outputs)?;
    let run = serde_json::from_str(&outputs[0].run).map_err(|e| format!("merge: the shards' run: {e}"))?;
    write_replay(out, run, &records, f64::NAN)?;
    eprintln!("{} episodes from {} shards", records.len(), outputs.len());
    Ok(())
}

/// Writes replay_table.md, replay_summary.json (`run` with the wall time and summaries) and
/// replay_episodes.json into `out`; `wall_s` is NaN for a merge (the shards ran apart).
fn write_replay(
    out: &Path,
    mut run: serde_json::Value,
    records: &[ReplayRecord],
    wall_s: f64,
) -> Result<(), Box<dyn std::error::Error>> {
    let summaries = summarize(records);
    let wall = if wall_s.is_nan() {
        " (merged shards)".into()
    } else {
        format!(" in {wall_s:.1} s")
    };
    let mut table = format!(
        "Replay benchmark: frame step {} s, {} windows per scene and kind, step limit {:.2} per \
         metre, constant-velocity predictions (window {}, history {}), pedestrians {}, {} \
         episodes{wall}.\n\n",
        run["frame_step"],
        run["plan"]["windows"],
        run["plan"]["steps_per_metre"].as_f64().unwrap_or(f64::NAN),
        run["cv_window"],
        run["history"],
        run["pedestrians"].as_str().unwrap_or_default(),
        records.len()
    );
    table += &ethucy::report::replay_table(&summaries);
    print!("{table}");
    write(out, "replay_table.md", &table)?;
    run["wall_s"] = serde_json::json!(wall_s.is_finite().then_some(wall_s));
    run["summaries"] = serde_json::to_value(&summaries)?;
    write(
        out,
        "replay_summary.json",
        &(serde_json::to_string_pretty(&run)? + "\n"),
    )?;
    write(out, "replay_episodes.json", &(serde_json::to_string(records)? + "\n"))?;
    eprintln!("wrote {}", out.display());
    Ok(())
}

/// The safety filter of `--filter`: `--filter-config` or the built-in parameters, validated.
fn filter_config(r: &ReplayArgs) -> Result<Option<SafetyFilterConfig>, Box<dyn std::error::Error>> {
    if !r.filter {
        return Ok(None);
    }
    let config = match &r.filter_config {
        Some(path) => {
            let text = mppi::files::read_config(path)?;
            toml::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?
        }
        None => SafetyFilterConfig::paper(),
    };
    config.validate()?;
    Ok(Some(config))
}

/// Every method's episode of the scenario `FILE:KIND:WINDOW`, recorded step by step into --out.
fn record(
    args: &Args,
    target: &str,
    scenes: &[ReplayScene<'_>],
    methods: &[ReplayMethod<'_>],
    perception: Perception<'_>,
) -> Result<(), Box<dyn std::error::Error>> {
    let bad = || format!("--record {target}: expected FILE:KIND:WINDOW of a replayed scenario");
    let [file, kind, window] = target.split(':').collect::<Vec<_>>()[..] else {
        return Err(bad().into());
    };
    let kind: ScenarioKind = kind.parse().map_err(|_| bad())?;
    let window: usize = window.parse().map_err(|_| bad())?;
    let scene = scenes.iter().find(|s| s.name == file).ok_or_else(bad)?;
    let scenario = scene
        .scenarios
        .iter()
        .find(|s| s.kind == kind && s.window == window)
        .ok_or_else(bad)?;
    for method in methods {
        let stem = format!("{}_{file}_{}_{window}", method.label(), kind.as_str()).replace(['+', '@', '.'], "_");
        let path = args.out.join(format!("record_{stem}.json"));
        let recording = record_one(method, scene.data, scenario, perception, args.replay_args.record_stride)?;
        write(&args.out, &format!("record_{stem}.json"), &recording.to_json())?;
        eprintln!("wrote {}", path.display());
    }
    Ok(())
}

/// One replay episode with a step recorder.
fn record_one(
    method: &ReplayMethod<'_>,
    data: &ethucy::Dataset,
    scenario: &Scenario,
    perception: Perception<'_>,
    stride: usize,
) -> Result<EpisodeRecording, Box<dyn std::error::Error>> {
    let config = method.config;
    let title = format!(
        "{} on {} window {} ({})",
        method.label(),
        data.source,
        scenario.window,
        scenario.kind.as_str()
    );
    let dt = f64::from(config.mppi.dt);
    let mut recorder = Recorder::new(title, dt, scenario.goal, config.episode.collision_distance, stride);
    let seed = noise_seed(scenario.window as u32, 0);
    let episode = run_one(method, data, scenario, perception, seed, &mut [&mut recorder])?;
    Ok(recorder.finish(&episode.result.episode))
}
