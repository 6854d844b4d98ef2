//! Replay shards: two shards of a run's windows, written and read back as shard files and
//! merged, give the records of one full run bit for bit except the timings.

use ethucy::benchmark::{ReplayRecord, ReplaySummary, summarize};
use ethucy::scenarios::ScenarioKind;
use ethucy::setup::{ReplayOptions, ReplaySetup, SetupError};
use ethucy::shard::{ReplayShardOutput, merge};
use social_nav::shard::{Shard, ShardFile};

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
    let run = |shard| setup.run(shard, 2, &|| {}).unwrap();
    let full = run(None);
    assert_eq!(full.len(), KINDS.len() * WINDOWS, "no window skipped on hotel");
    let outputs: Vec<ReplayShardOutput> = (0..2)
        .map(|i| {
            let shard = Shard::new(i, 2).unwrap();
            let output = setup.shard_output(shard, run(Some(shard)));
            // The shard file reads back exactly, timings included.
            let text = output.to_toml();
            assert_eq!(ReplayShardOutput::from_toml(&text, "shard").unwrap(), output);
            output
        })
        .collect();
    // Windows 0, 1 and then 2 of each kind.
    let windows = |o: &ReplayShardOutput| o.records.iter().map(|r| r.scenario.window).collect::<Vec<_>>();
    assert_eq!(
        (windows(&outputs[0]), windows(&outputs[1])),
        (vec![0, 1, 0, 1], vec![2, 2])
    );
    let merged = merge(&[outputs[1].clone(), outputs[0].clone()]).unwrap();
    assert_eq!(
        merged[..2],
        outputs[0].records[..2],
        "each shard's records come back exactly"
    );
    assert_eq!(summaries(&merged), summaries(&full));
    assert_eq!(untimed(merged), untimed(full));

    // A missing shard, a shard of another run, a record outside its shard: errors.
    assert!(merge(&outputs[..1]).unwrap_err().contains("shard 1/2 is missing"));
    let mut other = outputs[1].clone();
    other.windows = 4;
    assert!(merge(&[outputs[0].clone(), other]).unwrap_err().contains("another run"));
    let mut stray = outputs[1].clone();
    stray.records.push(outputs[0].records[0].clone());
    let err = merge(&[outputs[0].clone(), stray]).unwrap_err();
    assert!(
        err.contains("vanilla@paper biwi_hotel.txt crossing:0 is outside the shard"),
        "{err}"
    );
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
