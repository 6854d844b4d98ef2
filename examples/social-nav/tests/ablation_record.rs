//! `ablation --record LEVEL:SEED:REPEAT` writes one step recording per row and mode, named
//! `record_ROW_MODE_LEVEL_SEED_REPEAT.json`, and refuses to go with `--shard`.

use std::process::Command;

const ABLATION: &str = env!("CARGO_BIN_EXE_ablation");

#[test]
fn a_study_records_one_episode_per_row_and_mode() {
    let dir = std::env::temp_dir().join(format!("ablation-record-{}", std::process::id()));
    let presets = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/ablation");
    let out = Command::new(ABLATION)
        .arg("--presets")
        .arg(presets)
        .args(["--seeds", "1", "--levels", "easy", "--rows", "vanilla,pgif"])
        .args(["--modes", "oracle,cv-0.05", "--no-figures", "--record", "easy:0:0"])
        .arg("--out")
        .arg(&dir)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let mut recordings: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|name| name.starts_with("record_"))
        .collect();
    recordings.sort();
    assert_eq!(
        recordings,
        [
            "record_pgif_cv-0.05_easy_0_0.json",
            "record_pgif_oracle_easy_0_0.json",
            "record_vanilla_cv-0.05_easy_0_0.json",
            "record_vanilla_oracle_easy_0_0.json",
        ]
    );
    let text = std::fs::read_to_string(dir.join(&recordings[0])).unwrap();
    assert!(text.contains("mppi-episode-recording/2"), "not a recording");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_shard_records_nothing() {
    let out = Command::new(ABLATION)
        .args(["--record", "easy:0:0", "--shard", "0/2"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--record"));
}
