//! The lap task on fixed seeds.

use car_lap::figures::plot_lap;
use mppi::SerialBackend;
use mppi_cpu::RayonBackend;
use mppi_problems::car_lap::lap::{LapConfig, run_lap};

#[test]
fn default_lap_is_completed_without_contact() {
    let config = LapConfig::default();
    let result = run_lap(&config, SerialBackend::default()).unwrap();
    assert!(result.achieved, "contact {:?}", result.contact);
    assert_eq!(result.contact, None);
    let lap_time = result.lap_time.unwrap();
    // 52 m at about 3 m/s from rest.
    assert!((15.0..25.0).contains(&lap_time), "lap time {lap_time}");
    assert!(result.min_obstacle_gap > 0.0 && result.min_edge_gap > 0.0, "{result:?}");
    // The whole path stays on the track and clear of every obstacle.
    for s in &result.states {
        assert_eq!(config.contact(s[0], s[1]), None, "{s:?}");
    }
}

#[test]
fn other_seeds_and_threads_also_complete_the_lap_and_threads_do_not_change_it() {
    let mut config = LapConfig::default();
    config.mppi.samples = 256;
    config.mppi.seed = 3;
    let serial = run_lap(&config, SerialBackend::new(32)).unwrap();
    assert!(serial.achieved, "contact {:?}", serial.contact);
    let parallel = run_lap(&config, RayonBackend::new(2, 64).unwrap()).unwrap();
    assert_eq!(serial.states, parallel.states);
    assert_eq!(serial.lap_time, parallel.lap_time);
}

#[test]
fn figure_is_written() {
    let config = LapConfig {
        time_limit: 1.0,
        ..LapConfig::default()
    };
    let result = run_lap(&config, SerialBackend::default()).unwrap();
    assert!(!result.achieved && result.contact.is_none());
    let dir = std::env::temp_dir().join(format!("car-lap-figure-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let files = plot_lap(&config, &result, &dir.join("lap")).unwrap();
    assert_eq!(files.len(), 2);
    for f in &files {
        assert!(std::fs::metadata(f).unwrap().len() > 1000, "{}", f.display());
    }
    let svg = std::fs::read_to_string(&files[1]).unwrap();
    assert!(svg.contains("lap not completed"), "title in the SVG");
    std::fs::remove_dir_all(&dir).unwrap();
}
