//! The replay benchmark's markdown table.

use std::fmt::Write as _;

use mppi_social::driver::metrics::FairStats;

use crate::benchmark::ReplaySummary;

fn opt(x: Option<f64>, digits: usize) -> String {
    x.map_or("-".into(), |v| format!("{v:.digits$}"))
}

/// One row per (file, scenario kind, method): rates with Wilson 95 % intervals (after the
/// collision rate, how many collisions had the robot under 0.2 m/s and how many were with a
/// pedestrian seen for under 1 s), time to goal and path ratio over successes, then
/// clearance, time near pedestrians, jerk and planning time over all episodes, then the fair
/// metrics.
pub fn replay_table(summaries: &[ReplaySummary]) -> String {
    let mut s = format!(
        "| file | scenarios | method | n | success % | collision % (robot slow / just seen) | timeout % | time to goal, s | path ratio | min clearance, m | clearance < 0.2 m, % time | < 0.5 m, % time | jerk, m/s³ | ms/step mean / p95 | {} |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|---|---|{}|\n",
        FairStats::HEADER,
        FairStats::SEPARATOR
    );
    for x in summaries {
        let st = &x.stats;
        let [success, collision, timeout] = st.rate_cells();
        writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} ({} / {}) | {} | {} | {} | {} | {:.1} | {:.1} | {} | {:.2} / {:.2} | {} |",
            x.file,
            x.kind.as_str(),
            x.method,
            st.episodes,
            success,
            collision,
            x.collisions_robot_slow,
            x.collisions_just_seen,
            timeout,
            opt(x.time_to_goal_mean, 1),
            opt(x.path_ratio_success_mean, 2),
            x.min_clearance_mean.map_or("none".into(), |v| format!("{v:.2}")),
            100.0 * x.share_under_0_2_mean,
            100.0 * x.share_under_0_5_mean,
            opt(x.mean_jerk_mean, 1),
            st.ms_per_step_mean,
            st.ms_per_step_p95,
            st.fair.cells(),
        )
        .expect("writing to a String");
    }
    s
}
