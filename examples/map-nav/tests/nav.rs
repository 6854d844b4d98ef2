//! The drive through the office on fixed seeds, and the shipped map.

use map_nav::figures::plot_nav;
use map_nav::nav::{DoorClosing, NavConfig, NavResult, clearance, run_nav};
use map_nav::office;
use mppi::SerialBackend;
use mppi_costs::OccupancyGrid;
use mppi_cpu::RayonBackend;

/// Panics if any applied state, or any of 20 points along each step's segment, lies in an
/// occupied (or unknown) cell of the raw map, or off the map.
fn assert_never_in_an_occupied_cell(map: &OccupancyGrid, result: &NavResult) {
    for (k, pair) in result.states.windows(2).enumerate() {
        let ([x0, y0, _], [x1, y1, _]) = (pair[0], pair[1]);
        for i in 0..=20 {
            let s = i as f32 / 20.0;
            let (x, y) = (x0 + s * (x1 - x0), y0 + s * (y1 - y0));
            let (col, row) = map
                .cell_at(x, y)
                .unwrap_or_else(|| panic!("step {k}: ({x}, {y}) is off the map"));
            assert!(
                map.value(col, row) < 1.0,
                "step {k}: ({x}, {y}) is in occupied cell ({col}, {row})"
            );
        }
    }
}

#[test]
fn the_goal_is_reached_without_entering_an_occupied_cell_on_three_seeds() {
    let mut config = NavConfig::default();
    let map = config.load_map().unwrap();
    for seed in [1, 2, 3] {
        config.mppi.seed = seed;
        let result = run_nav(&config, RayonBackend::new(2, 64).unwrap()).unwrap();
        assert!(result.reached, "seed {seed}: ended at {:?}", result.states.last());
        // About 17 m of route at up to 1 m/s.
        assert!(
            (100..200).contains(&result.steps),
            "seed {seed}: {} steps",
            result.steps
        );
        assert_never_in_an_occupied_cell(&map, &result);
        // The inflation keeps the robot's 0.2 m disc off the walls.
        assert!(
            result.min_clearance() > 0.2,
            "seed {seed}: clearance {}",
            result.min_clearance()
        );
    }
}

/// What the navigation function is for: the costmaps and the terminal pull alone (its weight
/// 0) keep the robot in the start room, against the wall between it and the goal.
#[test]
fn without_the_navigation_function_the_robot_stalls_at_a_wall() {
    let mut config = NavConfig::default();
    config.weights.route = 0.0;
    config.time_limit = 20.0;
    for seed in [1, 2] {
        config.mppi.seed = seed;
        let result = run_nav(&config, RayonBackend::new(2, 64).unwrap()).unwrap();
        let [x, y, _] = *result.states.last().unwrap();
        assert!(!result.reached, "seed {seed}");
        let left = (x - config.goal[0]).hypot(y - config.goal[1]);
        assert!(left > 5.0, "seed {seed}: ended {left} m from the goal at ({x}, {y})");
    }
}

#[test]
fn when_a_door_closes_on_the_way_the_robot_turns_back_and_takes_another() {
    let config = NavConfig {
        door_closing: Some(DoorClosing {
            door: office::DOOR_B,
            when_x: 0.0,
        }),
        ..NavConfig::default()
    };
    let result = run_nav(&config, RayonBackend::new(2, 64).unwrap()).unwrap();
    let closed = result.door_closed_at.expect("the door closes");
    assert!(result.reached, "ended at {:?}", result.states.last());
    // The final map has the door closed: no state, before or after, was in its cells.
    assert_never_in_an_occupied_cell(&result.map, &result);
    assert!(result.min_clearance() > 0.2, "clearance {}", result.min_clearance());
    // After the door closed the robot went back west, past door C at x = -5.4 to -4.6.
    assert!(
        result.states[closed..].iter().any(|s| s[0] < -4.0 && s[1] > 1.0),
        "not through door C"
    );
}

#[test]
fn threads_do_not_change_the_drive() {
    let config = NavConfig {
        time_limit: 3.0,
        ..NavConfig::default()
    };
    let serial = run_nav(&config, SerialBackend::new(64)).unwrap();
    let parallel = run_nav(&config, RayonBackend::new(2, 64).unwrap()).unwrap();
    assert_eq!(serial.states, parallel.states);
}

#[test]
fn the_check_and_the_clearance_see_walls() {
    let config = NavConfig::default();
    let map = config.load_map().unwrap();
    // A made-up drive straight through the wall between the lower rooms (x = 0 to 0.15).
    let through = NavResult {
        reached: false,
        steps: 1,
        states: vec![[-0.5, -2.0, 0.0], [0.5, -2.0, 0.0]],
        map: map.clone(),
        door_closed_at: None,
        solves: Default::default(),
    };
    let caught = std::panic::catch_unwind(|| assert_never_in_an_occupied_cell(&map, &through));
    assert!(caught.is_err(), "a segment through a wall must be caught");
    // The second state is 0.35 m right of the wall face at x = 0.15.
    assert!(
        (through.min_clearance() - 0.35).abs() < 1e-5,
        "{}",
        through.min_clearance()
    );
    // 0.3 m right of the same face.
    assert!((clearance(&map, 0.45, -2.0) - 0.3).abs() < 1e-5);
}

#[test]
fn the_shipped_map_is_what_the_generator_writes() {
    let dir = office::map_path().parent().unwrap().to_path_buf();
    assert_eq!(std::fs::read(dir.join("office.pgm")).unwrap(), office::pgm());
    assert_eq!(
        std::fs::read_to_string(dir.join("office.yaml")).unwrap(),
        office::yaml()
    );
    let map = NavConfig::default().load_map().unwrap();
    assert_eq!((map.width(), map.height(), map.resolution()), (240, 160, 0.05));
    assert_eq!(map.origin(), office::ORIGIN);
    let unknown = NavConfig::default().unknown_cells().unwrap();
    assert_eq!(unknown.iter().filter(|&&u| u).count(), 15 * 19, "the storage corner");
}

#[test]
fn a_closed_door_is_occupied() {
    let map = NavConfig::default().load_map().unwrap();
    let [ox, oy, _] = office::ORIGIN;
    let (x, y) = (ox + 9.5, oy + 5.07);
    let (col, row) = map.cell_at(x, y).unwrap();
    assert_eq!(map.value(col, row), 0.0);
    let closed = office::close(&map, office::DOOR_B).unwrap();
    assert_eq!(closed.value(col, row), 1.0);
}

#[test]
fn figure_is_written() {
    let config = NavConfig {
        time_limit: 0.5,
        ..NavConfig::default()
    };
    let result = run_nav(&config, SerialBackend::default()).unwrap();
    let dir = std::env::temp_dir().join(format!("map-nav-figure-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let files = plot_nav(&config, &result, &config.unknown_cells().unwrap(), &dir.join("map-nav")).unwrap();
    assert_eq!(files.len(), 2);
    for f in &files {
        assert!(std::fs::metadata(f).unwrap().len() > 1000, "{}", f.display());
    }
    let svg = std::fs::read_to_string(&files[1]).unwrap();
    assert!(svg.contains("goal not reached"), "title in the SVG");
    std::fs::remove_dir_all(&dir).unwrap();
}
