//! The binary end to end on a tiny protocol: every task, variant and budget measured, the
//! page's block replaced, bad input named.

use std::path::{Path, PathBuf};
use std::process::Command;

/// A fresh folder of this test process holding `file` with `text`: the folder and the file.
fn scratch(name: &str, file: &str, text: &str) -> (PathBuf, PathBuf) {
    let dir = std::env::temp_dir().join(format!("sampling-study-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(file);
    std::fs::write(&path, text).unwrap();
    (dir, path)
}

fn study(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_sampling-study"))
        .args(args)
        .output()
        .expect("the binary runs")
}

#[test]
fn a_tiny_study_fills_every_row_and_the_page() {
    let page_text = "before\n<!-- generated: sampling-study -->\nold\n<!-- end -->\nafter\n";
    let (dir, page) = scratch("cli", "page.md", page_text);
    let factors = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/two-factors.toml");
    let out = dir.join("out");
    let run = study(&[
        "--runs",
        "1",
        "--seeds",
        "1",
        "--factors",
        factors.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--write",
        page.to_str().unwrap(),
    ]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let results: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    let rows = results["rows"].as_array().unwrap();
    // 4 tasks x (baseline, 2 singles, their pair) x 2 budgets.
    assert_eq!(rows.len(), 4 * 4 * 2);
    assert_eq!(results["combined"], serde_json::json!(["ar1+savgol"]));
    for row in rows {
        let s = &row["summary"];
        assert!(s["median_ms"].as_f64().unwrap() > 0.0, "{row}");
        assert!(s["mean_cost"].as_f64().unwrap().is_finite(), "{row}");
    }
    let written = std::fs::read_to_string(&page).unwrap();
    assert!(written.starts_with("before\n<!-- generated: sampling-study -->\nMeasured by"));
    assert!(written.ends_with("<!-- end -->\nafter\n") && !written.contains("\nold\n"));
    assert!(written.contains("#### social-nav (3 runs per variant"), "{written}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_bad_factor_file_is_named() {
    let factor = "[[factor]]\nkey = \"x\"\nname = \"x\"\nset = { noise_sigmaa = 1.0 }\n";
    let (dir, bad) = scratch("bad", "bad.toml", factor);
    let run = study(&["--runs", "1", "--seeds", "1", "--factors", bad.to_str().unwrap()]);
    assert!(!run.status.success());
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(err.contains("noise_sigmaa"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn zero_counts_and_a_page_without_its_block_are_errors_before_the_study() {
    for (option, message) in [
        ("--runs", "--runs <N>"),
        ("--seeds", "--seeds <N>"),
        ("--threads", "--threads <N>"),
    ] {
        let run = study(&[option, "0"]);
        assert!(!run.status.success());
        let err = String::from_utf8_lossy(&run.stderr);
        assert!(err.contains(message) && err.contains("zero"), "{err}");
    }
    // A full-size study (the defaults) would take minutes: failing at once shows the page is
    // checked before any work.
    let (dir, page) = scratch("no-block", "page.md", "no generated block here\n");
    let out = dir.join("out");
    let run = study(&["--out", out.to_str().unwrap(), "--write", page.to_str().unwrap()]);
    assert!(!run.status.success());
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(err.contains(&format!("--write {}: no `", page.display())), "{err}");
    assert!(!out.join("results.json").exists());
    let missing = dir.join("missing.md");
    let run = study(&["--out", out.to_str().unwrap(), "--write", missing.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(
        !run.status.success() && err.contains(&missing.display().to_string()),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
