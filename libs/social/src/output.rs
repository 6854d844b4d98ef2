//! Output files: summary.json, episodes.csv, scenes.json, the markdown table and the run's config.

use std::fmt::Write as _;
use std::io;
use std::path::{Path, PathBuf};

use mppi_harness::output::write;

use crate::benchmark::{EpisodeRecord, Summary};
use crate::config::BenchmarkConfig;
use crate::driver::metrics::{EpisodeMetrics, FairStats};
use crate::scenario::Scene;

/// One CSV row per episode: method, level, seed, repeat, noise seed, outcome, steps, path
/// length, minimum distance, failed solves, mean yaw-rate change, the fair metrics
/// ([`EpisodeMetrics::csv_cells`]), ms per step (mean). Deterministic for fixed seeds except
/// the last column, which is a wall-clock measurement.
pub fn episodes_csv(records: &[EpisodeRecord]) -> String {
    let mut s = format!(
        "method,level,seed,repeat,noise_seed,outcome,steps,path_length,min_distance,failed_solves,yaw_rate_change,{},\
         ms_per_step\n",
        EpisodeMetrics::CSV_HEADER
    );
    for r in records {
        let e = &r.result;
        writeln!(
            s,
            "{},{},{},{},{},{},{},{:.6},{:.6},{},{:.6},{},{:.4}",
            r.method,
            r.level,
            r.seed,
            r.repeat,
            r.noise_seed,
            e.outcome.as_str(),
            e.steps,
            e.path_length,
            e.min_distance,
            e.failed_solves,
            e.yaw_rate_change,
            e.metrics.csv_cells(),
            e.mean_ms()
        )
        .expect("writing to a String");
    }
    s
}

/// The results beside the paper's Table 1, then the fair metrics, as markdown.
pub fn markdown_table(summaries: &[Summary]) -> String {
    let mut s = String::new();
    writeln!(
        s,
        "| method | level | success % (paper) | collision % (paper) | timeout % (paper) | path all, m (paper) | path successes, m | min dist, m | yaw-rate change, rad/s | ms/step mean / p95 (paper GPU) | {} |",
        FairStats::HEADER
    )
    .expect("writing to a String");
    writeln!(s, "|---|---|---|---|---|---|---|---|---|---|{}|", FairStats::SEPARATOR).expect("writing to a String");
    for x in summaries {
        let paper = |f: fn(&crate::paper::PaperRow) -> f64, digits: usize| {
            x.paper
                .as_ref()
                .map_or("-".to_string(), |p| format!("{:.*}", digits, f(p)))
        };
        let [success, collision, timeout] = x.stats.rate_cells();
        writeln!(
            s,
            "| {} | {} | {} ({}) | {} ({}) | {} ({}) | {:.2} ({}) | {} | {:.2} | {:.3} | {:.3} / {:.3} ({}) | {} |",
            x.method,
            x.level,
            success,
            paper(|p| p.success, 0),
            collision,
            paper(|p| p.collision, 0),
            timeout,
            paper(|p| p.timeout, 0),
            x.stats.path_length_mean,
            paper(|p| p.path_length, 2),
            x.stats
                .path_length_success_mean
                .map_or("-".into(), |v| format!("{v:.2}")),
            x.stats.min_distance_mean,
            x.stats.yaw_rate_change_mean,
            x.stats.ms_per_step_mean,
            x.stats.ms_per_step_p95,
            paper(|p| p.ms_per_step, 2),
            x.stats.fair.cells(),
        )
        .expect("writing to a String");
    }
    s
}

/// Writes summary.json, episodes.csv, scenes.json, table.md and the run's config.toml (which
/// `--config` reads back: the perception, the pedestrians' mode and every setting) into `dir`
/// (created if needed).
pub fn write_all(
    dir: &Path,
    config: &BenchmarkConfig,
    scenes: &[Scene],
    records: &[EpisodeRecord],
    summaries: &[Summary],
) -> io::Result<Vec<PathBuf>> {
    mppi::files::create_dir(dir)?;
    Ok(vec![
        write(dir, "config.toml", &config.to_toml())?,
        write(dir, "summary.json", &to_json(summaries))?,
        write(dir, "episodes.csv", &episodes_csv(records))?,
        write(dir, "scenes.json", &to_json(scenes))?,
        write(dir, "table.md", &markdown_table(summaries))?,
    ])
}

/// Pretty JSON (infinite distances become null).
fn to_json<T: serde::Serialize + ?Sized>(value: &T) -> String {
    serde_json::to_string_pretty(value).expect("outputs serialise")
}
