//! The fixed protocol's split of the replay windows: no reported window reaches into the
//! tuning half, no tuning window into the report half, and only windows crossing the
//! midpoint are left out.

use mppi_ethucy::load;
use mppi_ethucy::scenarios::{ScenarioKind, ScenarioPlan, SceneGeometry, scenarios};
use mppi_ethucy::split::{Split, midpoint, split_of};

#[test]
fn no_reported_window_lies_in_the_tuning_half() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/ethucy/crowds_zara01.txt");
    let data = load(path, 0.4).unwrap();
    let geometry = SceneGeometry::estimate(&data).unwrap();
    let plan = ScenarioPlan::default();
    let mid = midpoint(&data);
    assert!(mid > data.frame_times[0] && mid < *data.frame_times.last().unwrap());
    for kind in ScenarioKind::ALL {
        let all = scenarios(&data, &geometry, kind, &plan).unwrap().scenarios;
        let (mut tuning, mut report, mut crossing) = (0, 0, 0);
        for s in &all {
            let end = s.start_time + s.max_steps as f64 * plan.dt;
            match split_of(&data, s, plan.dt) {
                Some(Split::Report) => {
                    assert!(s.start_time >= mid, "{s:?} starts before the midpoint {mid}");
                    report += 1;
                }
                Some(Split::Tuning) => {
                    assert!(end <= mid, "{s:?} ends after the midpoint {mid}");
                    tuning += 1;
                }
                None => {
                    assert!(s.start_time < mid && end > mid, "{s:?} was left out");
                    crossing += 1;
                }
            }
        }
        // Windows are spread evenly: about half on each side, few across.
        assert!(
            tuning >= 40 && report >= 40 && crossing <= 10,
            "{kind:?}: {tuning} {report} {crossing}"
        );
        assert_eq!(tuning + report + crossing, all.len());
    }
}
