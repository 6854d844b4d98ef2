//! Replay shards: two shards of a run's windows, written and read back as shard files and
//! merged, give the records of one full run bit for bit except the timings.

use mppi_ethucy::benchmark::{ReplayRecord, ReplaySummary, summarize};
use mppi_ethucy::metrics::ReplayResult;
use mppi_ethucy::scenarios::{Scenario, ScenarioKind};
use mppi_ethucy::setup::{ReplayOptions, ReplaySetup, SetupError};
use mppi_ethucy::shard::{ReplayShardOutput, merge};
use mppi_social::benchmark::Hooks;
use mppi_social::shard::{Shard, ShardFile, Sourced};

const WINDOWS: usize = 3;
const KINDS: [ScenarioKind; 2] = [ScenarioKind::Crossing, ScenarioKind::Along];

/// The records without the wall-clock planning times.
fn untimed(mut records: Vec<ReplayRecord>) -> Vec<ReplayRecord> {
    for r in &mut records {
        r.result.episode.step_ms.clear();
    }
    records
}

/// The summaries of `records` without the planning times (NaN without any).
fn summaries(records: &[ReplayRecord]) -> Vec<ReplaySummary> {
    let mut out = summarize(records);
    for s in &mut out {
        (s.stats.ms_per_step_mean, s.stats.ms_per_step_p95) = (0.0, 0.0);
    }
    out
}

/// Vanilla MPPI (paper preset) on `windows` windows of each kind of biwi_hotel.
fn hotel(windows: usize) -> ReplayOptions {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/ethucy/biwi_hotel.txt");
    ReplayOptions {
        windows,
        kinds: KINDS.to_vec(),
        methods: vec!["vanilla@paper".into()],
        ..ReplayOptions::new(vec![path.into()])
    }
}

#[test]
fn a_setup_refuses_bad_options_and_names_them() {
    let err = |o: ReplayOptions| ReplaySetup::new(o, &mut |_| {}).unwrap_err();
    let e = err(hotel(0));
    assert!(
        matches!(e, SetupError::Config(_)) && e.to_string().contains("windows"),
        "{e}"
    );
    let e = err(ReplayOptions {
        methods: vec!["pgif@nowhere".into()],
        ..hotel(1)
    });
    assert!(e.to_string().contains("unknown method; known: vanilla@paper"), "{e}");
    let e = err(ReplayOptions {
        kinds: Vec::new(),
        ..hotel(1)
    });
    assert!(e.to_string().contains("need at least one each"), "{e}");
    let e = err(ReplayOptions {
        data: vec!["no/such/file.txt".into()],
        ..hotel(1)
    });
    assert!(
        matches!(e, SetupError::Load(_)) && e.to_string().contains("no/such/file.txt"),
        "{e}"
    );
    let mut lines = Vec::new();
    ReplaySetup::new(hotel(2), &mut |l| lines.push(l)).unwrap();
    assert!(
        lines.len() == 2 && lines[0].starts_with("biwi_hotel.txt: 2 crossing scenarios"),
        "{lines:?}"
    );
}

#[test]
fn two_shards_merged_equal_one_full_run() {
    let setup = ReplaySetup::new(hotel(WINDOWS), &mut |_| {}).unwrap();
    let run = |shard| setup.run(shard, 2, Hooks::NONE).unwrap();
    let full = run(None);
    assert_eq!(full.len(), KINDS.len() * WINDOWS, "no window skipped on hotel");
    let outputs: Vec<Sourced<ReplayShardOutput>> = (0..2)
        .map(|i| {
            let shard = Shard::new(i, 2).unwrap();
            let output = setup.shard_output(shard, run(Some(shard)));
            // The shard file reads back exactly, timings included.
            let text = output.to_toml();
            assert_eq!(ReplayShardOutput::from_toml(&text, "shard").unwrap(), output);
            Sourced::by_file_name(output)
        })
        .collect();
    // Windows 0, 1 and then 2 of each kind.
    let windows =
        |o: &Sourced<ReplayShardOutput>| o.output.records.iter().map(|r| r.scenario.window).collect::<Vec<_>>();
    assert_eq!(
        (windows(&outputs[0]), windows(&outputs[1])),
        (vec![0, 1, 0, 1], vec![2, 2])
    );
    let merged = merge(&[outputs[1].clone(), outputs[0].clone()]).unwrap();
    assert_eq!(
        merged[..2],
        outputs[0].output.records[..2],
        "each shard's records come back exactly"
    );
    assert_eq!(summaries(&merged), summaries(&full));
    assert_eq!(untimed(merged), untimed(full));

    // A missing shard, a shard of another run, a record outside its shard: errors.
    assert!(merge(&outputs[..1]).unwrap_err().contains("shard 1/2 is missing"));
    let mut other = outputs[1].clone();
    other.output.windows = 4;
    assert!(merge(&[outputs[0].clone(), other]).unwrap_err().contains("another run"));
    let mut stray = outputs[1].clone();
    stray.output.records.push(outputs[0].output.records[0].clone());
    let err = merge(&[outputs[0].clone(), stray]).unwrap_err();
    assert!(
        err.contains(
            "shard-1-of-2.toml (shard 1/2): episode vanilla@paper biwi_hotel.txt crossing:0: not in the part of the run"
        ),
        "{err}"
    );
}

/// A record of `method` on window `window` of hotel's crossings, with plain values.
fn plain_record(method: &str, window: usize) -> ReplayRecord {
    let scenario = Scenario {
        kind: ScenarioKind::Crossing,
        window,
        start_time: 10.0 * window as f64,
        start: [0.0, 0.0],
        goal: [3.0, 4.0],
        max_steps: 100,
    };
    let positions = [[0.0, 0.0], [1.0, 1.0], [2.0, 3.0], [3.0, 4.0]];
    ReplayRecord {
        file: "biwi_hotel.txt".into(),
        method: method.into(),
        scenario,
        noise_seed: 1000 * window as u64,
        result: ReplayResult::new(mppi_social::testing::result(), &positions, &[2.0; 3], 0.4, 0.55, 5.0),
    }
}

/// Two shards of a replay run of two methods over two crossing windows of hotel, with plain
/// records, named by their file names.
fn plain_shards() -> Vec<Sourced<ReplayShardOutput>> {
    let methods = ["vanilla@paper", "pgif@paper"];
    (0..2)
        .map(|window| ReplayShardOutput {
            run: "{}".into(),
            files: vec!["biwi_hotel.txt".into()],
            kinds: vec![ScenarioKind::Crossing],
            windows: 2,
            methods: methods.map(String::from).to_vec(),
            shard: Shard::new(window as u32, 2).unwrap(),
            records: methods.iter().map(|m| plain_record(m, window)).collect(),
        })
        .map(Sourced::by_file_name)
        .collect()
}

#[test]
fn a_replay_merge_refuses_a_duplicated_record_or_one_of_another_method() {
    let outputs = plain_shards();
    assert_eq!(merge(&outputs).unwrap().len(), 4, "the plain shards merge");
    let mut twice = outputs.clone();
    twice[1].output.records.push(plain_record("pgif@paper", 1));
    let err = merge(&twice).unwrap_err();
    assert!(
        err.contains(
            "merge: shard-1-of-2.toml (shard 1/2): episode pgif@paper biwi_hotel.txt crossing:1: in more than one record"
        ),
        "{err}"
    );
    let mut other = outputs.clone();
    other[0].output.records[0].method = "orca@paper".into();
    let err = merge(&other).unwrap_err();
    assert!(
        err.contains("episode orca@paper biwi_hotel.txt crossing:0: not in the part of the run"),
        "{err}"
    );
}

#[test]
fn a_replay_merge_refuses_a_non_finite_value_naming_the_shard_file_and_the_record() {
    let outputs = plain_shards();
    let merge = |o: &[Sourced<ReplayShardOutput>]| merge(o);
    let at = |field| {
        (
            "shard-0-of-2.toml (shard 0/2)",
            "pgif@paper biwi_hotel.txt crossing:0",
            field,
        )
    };
    mppi_harness::testing::refuses_non_finite(
        &outputs,
        |o, v| o[0].output.records[1].result.share_under_0_5 = v,
        merge,
        at("result.share_under_0_5"),
    );
    mppi_harness::testing::refuses_non_finite(
        &outputs,
        |o, v| o[0].output.records[1].result.episode.path_length = v,
        merge,
        at("result.path_length"),
    );
    mppi_harness::testing::refuses_non_finite(
        &outputs,
        |o, v| o[0].output.records[1].result.time_to_goal = Some(v),
        merge,
        at("result.time_to_goal"),
    );
    mppi_harness::testing::refuses_non_finite(
        &outputs,
        |o, v| o[0].output.records[1].scenario.goal[1] = v,
        merge,
        at("scenario.goal[1]"),
    );
    // Stated exceptions: no pedestrian ever present, a robot that ended where it started.
    let mut stated = outputs.clone();
    let r = &mut stated[0].output.records[1].result;
    (r.min_clearance, r.path_ratio, r.time_to_goal, r.mean_jerk) = (f64::INFINITY, f64::NAN, None, None);
    assert!(merge(&stated).is_ok());
    stated[0].output.records[1].result.min_clearance = f64::NAN;
    let err = merge(&stated).unwrap_err();
    assert!(err.contains("result.min_clearance = NaN: must be finite"), "{err}");
}

/// `value` without its wall-clock fields: each episode's `step_ms`, the summaries' planning
/// times and `wall_s`.
fn strip_timings(value: &mut serde_json::Value) {
    match value {
        serde_json::Value::Object(map) => {
            for key in ["step_ms", "ms_per_step_mean", "ms_per_step_p95", "wall_s"] {
                map.remove(key);
            }
            map.values_mut().for_each(strip_timings);
        }
        serde_json::Value::Array(items) => items.iter_mut().for_each(strip_timings),
        _ => {}
    }
}

/// `ethucy --replay --shard` twice, then `ethucy merge`: the files of one full run, except
/// the timings.
#[test]
fn the_cli_merge_writes_the_full_runs_files() {
    let dir = std::env::temp_dir().join(format!("ethucy-cli-shards-{}", std::process::id()));
    let data = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/ethucy/biwi_hotel.txt");
    let ethucy = |extra: &[&str]| {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_ethucy"))
            .args(extra)
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        String::from_utf8_lossy(&out.stdout).into_owned()
    };
    let run = ["--replay", "--data", data, "--windows", "3", "--kinds", "crossing"];
    let options = [&run[..], &["--methods", "vanilla@paper", "--threads", "1", "--out"]].concat();
    let path = |p: &str| dir.join(p).to_string_lossy().into_owned();
    ethucy(&[&options[..], &[&path("full")]].concat());
    for shard in ["0/2", "1/2"] {
        let stdout = ethucy(&[&options[..], &[&path("shards"), "--shard", shard]].concat());
        assert!(stdout.contains(&format!("shard {shard}")), "{stdout}");
    }
    let shards = [path("shards/shard-1-of-2.toml"), path("shards/shard-0-of-2.toml")];
    let stdout = ethucy(&["merge", &shards[0], &shards[1], "--out", &path("merged")]);
    assert!(stdout.contains("3 episodes (merged shards)"), "{stdout}");
    for file in ["replay_episodes.json", "replay_summary.json"] {
        let read = |run: &str| -> serde_json::Value {
            let mut v = serde_json::from_str(&std::fs::read_to_string(dir.join(run).join(file)).unwrap()).unwrap();
            strip_timings(&mut v);
            v
        };
        assert_eq!(read("merged"), read("full"), "{file}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
