//! `ethucy`: scores pedestrian predictors on ETH/UCY files with the standard protocol
//! (8 observed, 12 predicted frames; ADE, FDE) and writes table.md and results.json; with
//! `--replay`, runs the replay navigation benchmark on the same files instead and writes
//! replay_table.md, replay_summary.json and replay_episodes.json.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Parser;
use mppi_ethucy::benchmark::{ReplayRecord, run_one, summarize};
use mppi_ethucy::eval::{self, Protocol};
use mppi_ethucy::methods::ReplayMethod;
use mppi_ethucy::options::ReplayRun;
use mppi_ethucy::replay::Perception;
use mppi_ethucy::scenarios::{Scenario, ScenarioKind};
use mppi_ethucy::setup::ReplaySetup;
use mppi_ethucy::shard::ReplayShardOutput;
use mppi_ethucy::split::Split;
use mppi_harness::exit::{self, Exit};
use mppi_harness::output::write;
use mppi_social::benchmark::{Hooks, noise_seed};
use mppi_social::cli::RecordArgs;
use mppi_social::driver::record::{EpisodeRecording, Recorder};
use mppi_social::merge::MergeArgs;
use mppi_social::shard::ShardFile;

/// Scores constant velocity (last step and observation mean), constant turn rate and circular
/// orbit predictors on ETH/UCY files; writes table.md and results.json into --out. With
/// --replay: the replay navigation benchmark among the recorded pedestrians instead.
#[derive(Debug, Parser)]
#[command(
    version,
    about,
    // The replay's options, its threads and pedestrians among them, need --replay.
    mut_group("ReplayArgs", |g| g.requires("replay")),
    mut_group("SweepArgs", |g| g.requires("replay")),
    args_conflicts_with_subcommands = true,
    subcommand_negates_reqs = true
)]
struct Args {
    #[command(subcommand)]
    command: Option<Command>,
    /// Output folder.
    #[arg(long, default_value = "results/ethucy")]
    out: PathBuf,
    /// Run the replay navigation benchmark instead of the predictor evaluation.
    #[arg(long)]
    replay: bool,
    /// Instead, print the pedestrians' largest speed, acceleration and velocity-estimate error
    /// (the replay's constant-velocity estimate with --cv-window and --history), recorded and
    /// reactive (the default `[crowd]`, 0.1 s steps, the robot parked out of reach), per file
    /// and over all, as JSON, on the --split half of each timeline.
    #[arg(long, conflicts_with = "replay")]
    pedestrian_bounds: bool,
    /// Instead, calibrate the replay's predictor (--cv-window, --history) on the recorded
    /// pedestrians of the --split half of each timeline at miscoverage ALPHA (split conformal,
    /// per annotated frame up to the planner's look-ahead) and print the
    /// `[perception.calibration.replay]` table.
    #[arg(long, value_name = "ALPHA", conflicts_with_all = ["replay", "pedestrian_bounds"])]
    calibrate: Option<f64>,
    /// Instead, print as JSON how often the `[perception.calibration.replay]` discs of this
    /// config hold the later annotation on the --split half, per file and over all.
    #[arg(long, value_name = "CONFIG", conflicts_with_all = ["replay", "pedestrian_bounds", "calibrate"])]
    coverage: Option<PathBuf>,
    #[command(flatten)]
    run: ReplayRun,
    /// Record every step of one scenario per method as JSON (`record_METHOD_FILE_KIND_WINDOW.json`
    /// in --out; format: docs/episode-metrics.md), e.g. `--record crowds_zara01.txt:crossing:3`.
    #[arg(
        long,
        value_name = "FILE:KIND:WINDOW",
        requires = "replay",
        conflicts_with = "shard",
        help_heading = "Replay (with --replay)"
    )]
    record: Option<String>,
    #[command(flatten)]
    recorded: RecordArgs,
}

/// What to do instead of an evaluation or a replay run.
#[derive(Debug, clap::Subcommand)]
enum Command {
    /// Merge the shard files of one replay run (`--replay --shard`) into the files one run
    /// over all its windows writes (replay_table.md, replay_summary.json,
    /// replay_episodes.json), the same except the timings.
    #[command(mut_arg("out", |a| a.default_value("results/ethucy")))]
    Merge(MergeArgs),
}

fn main() -> ExitCode {
    let args: Args = exit::parse();
    let run = match (&args.command, args.replay) {
        (Some(Command::Merge(merge)), _) => merge_shards(merge),
        (None, _) if args.pedestrian_bounds => pedestrian_bounds(&args),
        (None, _) if args.calibrate.is_some() || args.coverage.is_some() => calibration(&args),
        (None, true) => replay(&args),
        (None, false) => evaluate(&args),
    };
    exit::finish(run.map(|()| Exit::Ok))
}

fn evaluate(args: &Args) -> Result<(), Box<dyn std::error::Error>> {
    let protocol = Protocol::default();
    let rows = eval::evaluate_files(&args.run.data.data, args.run.data.frame_step, &protocol)?;
    let mut table = format!(
        "Standard protocol: {} observed, {} predicted frames, frame step {} s.\n\n\
         | file | predictor | windows | pairs | ADE, m | FDE, m |\n|---|---|---|---|---|---|\n",
        protocol.observed, protocol.predicted, args.run.data.frame_step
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
        "frame_step": args.run.data.frame_step,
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

/// `ethucy --pedestrian-bounds`: the bounds of each file's --split half and of all.
fn pedestrian_bounds(args: &Args) -> Result<(), Box<dyn std::error::Error>> {
    let r = &args.run.replay;
    let predictor = mppi_predictors::ConstantVelocity { window: r.cv_window };
    let mut files = serde_json::Map::new();
    let mut all = mppi_social::bounds::PedestrianBounds::default();
    for path in &args.run.data.data {
        let data = mppi_ethucy::load(path, args.run.data.frame_step)?;
        let span = split_span(&data, r.split);
        let recorded = mppi_ethucy::bounds::recording_bounds(&data, &predictor, r.history, span)?;
        let crowd = mppi_social::crowd::CrowdConfig::reactive();
        let dt = f64::from(mppi::MppiConfig::paper().dt);
        let stride = (args.run.data.frame_step / dt).round().max(1.0) as usize;
        let reactive = mppi_ethucy::bounds::reactive_bounds(&data, &crowd, span, dt, stride, &predictor, r.history)?;
        all = all.merge(recorded).merge(reactive);
        let file = serde_json::json!({ "recorded": recorded, "reactive": reactive });
        files.insert(data.file_name(), file);
    }
    let json = serde_json::json!({ "split": r.split, "files": files, "all": all });
    println!("{}", serde_json::to_string_pretty(&json)?);
    Ok(())
}

/// The times (s) of the --split half of `data`'s timeline.
fn split_span(data: &mppi_ethucy::Dataset, split: Option<Split>) -> [f64; 2] {
    let mid = mppi_ethucy::split::midpoint(data);
    match split {
        Some(Split::Tuning) => [f64::NEG_INFINITY, mid],
        Some(Split::Report) => [mid, f64::INFINITY],
        None => [f64::NEG_INFINITY, f64::INFINITY],
    }
}

/// `ethucy --calibrate ALPHA` and `--coverage CONFIG`: the replay's table, or its coverage.
fn calibration(args: &Args) -> Result<(), Box<dyn std::error::Error>> {
    let r = &args.run.replay;
    let predictor = mppi_predictors::ConstantVelocity { window: r.cv_window };
    let stored = match &args.coverage {
        Some(path) => {
            let config = mppi_social::config::BenchmarkConfig::load(path)?;
            let table = config.perception.calibration.replay;
            Some(table.ok_or_else(|| format!("{} has no [perception.calibration.replay] table", path.display()))?)
        }
        None => None,
    };
    let paper = mppi::MppiConfig::paper();
    let steps =
        mppi_ethucy::calibration::steps_within(f64::from(paper.dt) * paper.horizon as f64, args.run.data.frame_step);
    let mut all = mppi_predictors::ResidualLog::new(steps);
    let mut files = serde_json::Map::new();
    for path in &args.run.data.data {
        let data = mppi_ethucy::load(path, args.run.data.frame_step)?;
        let span = split_span(&data, r.split);
        let log = mppi_ethucy::calibration::recording_residuals(&data, &predictor, r.history, steps, span)?;
        if let Some(table) = &stored {
            files.insert(data.file_name(), serde_json::json!(table.coverage(log.residuals())));
        }
        all.extend(&log);
    }
    if let Some(table) = stored {
        let samples: Vec<usize> = all.residuals().iter().map(Vec::len).collect();
        let json = serde_json::json!({ "split": r.split, "alpha": table.alpha, "radii": table.radii,
            "files": files, "all": table.coverage(all.residuals()),
            "pooled": table.pooled_coverage(all.residuals()), "samples": samples });
        println!("{}", serde_json::to_string_pretty(&json)?);
    } else if let Some(alpha) = args.calibrate {
        let table = mppi_predictors::Calibration::split(all.residuals(), alpha, args.run.data.frame_step)?;
        print!("{}", mppi_social::calibration::toml_table("replay", &table));
    }
    Ok(())
}

fn replay(args: &Args) -> Result<(), Box<dyn std::error::Error>> {
    let sweep = &args.run.sweep;
    let setup = ReplaySetup::new(args.run.options()?, &mut |line| eprintln!("{line}"))?;
    if let Some(target) = &args.record {
        record(args, target, &setup)?;
    }
    let started = std::time::Instant::now();
    let records = setup.run(sweep.shard, sweep.threads, Hooks::NONE)?;
    let wall_s = started.elapsed().as_secs_f64();
    if let Some(shard) = sweep.shard {
        let output = setup.shard_output(shard, records);
        let path = output.write(&args.out)?;
        println!(
            "shard {shard}: {} episodes in {wall_s:.1} s wall time; wrote {}",
            output.records.len(),
            path.display()
        );
        return Ok(());
    }
    write_replay(&args.out, setup.run_info(), &records, wall_s)
}

/// `ethucy merge`: the shard files of one run as that run's files.
fn merge_shards(merge: &MergeArgs) -> Result<(), Box<dyn std::error::Error>> {
    let ((run, records), shards) = merge.merge::<ReplayShardOutput>()?;
    let run = serde_json::from_str(&run).map_err(|e| format!("merge: the shards' run: {e}"))?;
    write_replay(&merge.out, run, &records, f64::NAN)?;
    eprintln!("{} episodes from {shards} shards", records.len());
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
    table += &mppi_ethucy::report::replay_table(&summaries);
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

/// Every method's episode of the scenario `FILE:KIND:WINDOW`, recorded step by step into --out.
fn record(args: &Args, target: &str, setup: &ReplaySetup) -> Result<(), Box<dyn std::error::Error>> {
    let bad = || format!("--record {target}: expected FILE:KIND:WINDOW of a replayed scenario");
    let [file, kind, window] = target.split(':').collect::<Vec<_>>()[..] else {
        return Err(bad().into());
    };
    let kind: ScenarioKind = kind.parse().map_err(|_| bad())?;
    let window: usize = window.parse().map_err(|_| bad())?;
    let scenes = setup.scenes(None);
    let scene = scenes.iter().find(|s| s.name == file).ok_or_else(bad)?;
    let scenario = scene
        .scenarios
        .iter()
        .find(|s| s.kind == kind && s.window == window)
        .ok_or_else(bad)?;
    let methods = setup.methods();
    let named = methods.iter().map(|method| {
        let stem = format!("{}_{file}_{}_{window}", method.label(), kind.as_str()).replace(['+', '@', '.'], "_");
        (format!("record_{stem}.json"), method)
    });
    let files = args.recorded.write_each(&args.out, named, |method, stride| {
        record_one(method, scene.data, scenario, setup.perception(), stride)
    })?;
    for path in files {
        eprintln!("wrote {}", path.display());
    }
    Ok(())
}

/// One replay episode with a step recorder.
fn record_one(
    method: &ReplayMethod<'_>,
    data: &mppi_ethucy::Dataset,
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

#[cfg(test)]
mod tests {
    use clap::Parser;
    use mppi_ethucy::options::DataArgs;

    use super::*;

    #[test]
    fn the_replay_options_default_is_the_command_lines() {
        // Python's `run_replay` takes `ReplayRun::default()` for what it is not given.
        let data = DataArgs {
            data: vec!["a.txt".into()],
            ..DataArgs::default()
        };
        let expected = ReplayRun {
            data,
            ..ReplayRun::default()
        };
        assert_eq!(Args::parse_from(["ethucy", "--data", "a.txt"]).run, expected);
    }
}
