//! The QP against hand-solved cases, infeasibility, fallbacks and validation.

use mppi_safety_filter::{Fallback, Pedestrian, SafetyFilterConfig};

fn ped(position: [f64; 2], velocity: [f64; 2]) -> Pedestrian {
    Pedestrian { position, velocity }
}

/// One pedestrian, one active barrier row, solved by hand.
///
/// Robot at the origin heading along +x, l = 0.5, so p_l = (0.5, 0); a standing pedestrian
/// at (1.1, 0.8) gives d = p_l - q = (-0.6, -0.8), |d| = 1, n = d. With e = (1, 0) and
/// e_perp = (0, 1) the row is a_v = n . e = -0.6, a_w = l n . e_perp = -0.4.
/// r_s = keep_out + l + sag + margin = 0.4 + 0.5 + (2 * 0.1)^2 / (8 * 0.4) + 0 = 0.9125;
/// delta = v_max dt theta_max + l theta_max^2 / 2 = 0.2 * 0.15 + 0.5 * 0.0225 / 2 = 0.035625;
/// c = n . w - alpha (|d|^2 - r_s^2) / (2 |d|) + delta / dt
///   = 0 - 2 * (1 - 0.83265625) / 2 + 0.35625 = 0.18890625.
/// The reference (1.5, 0) gives a . u = -0.9 < c, so the row is active and, with unit
/// weights, u = u_ref + lambda a with lambda = (c - a . u_ref) / |a|^2 = 1.08890625 / 0.52.
#[test]
fn one_active_constraint_matches_the_hand_solution() {
    let config = SafetyFilterConfig {
        look_ahead: 0.5,
        keep_out: 0.4,
        margin: 0.0,
        anticipation_time: 0.0,
        max_pedestrian_speed: 0.0,
        alpha: 2.0,
        speed_weight: 1.0,
        yaw_rate_weight: 1.0,
        ..SafetyFilterConfig::paper()
    };
    assert!((config.safety_radius() - 0.9125).abs() < 1e-12);
    assert!((config.step_error_bound() - 0.035625).abs() < 1e-12);
    let mut filter = config.build().unwrap();
    let out = filter.filter([0.0, 0.0, 0.0], [1.5, 0.0], &[ped([1.1, 0.8], [0.0, 0.0])]);

    let c: f64 = 0.18890625;
    let lambda = (c + 0.9) / 0.52;
    let (v, w) = (1.5 - 0.6 * lambda, -0.4 * lambda);
    assert!((v - 0.243569711).abs() < 1e-8 && (w + 0.837620192).abs() < 1e-8);
    assert!(out.changed && !out.slack_active && out.fallback.is_none(), "{out:?}");
    assert!((out.command[0] - v).abs() < 1e-6, "{:?} vs {v}", out.command);
    assert!((out.command[1] - w).abs() < 1e-6, "{:?} vs {w}", out.command);
    // The row is active at the solution and the filter reports it as built.
    let row = filter.rows()[0];
    assert!((row[0] + 0.6).abs() < 1e-12 && (row[1] + 0.4).abs() < 1e-12 && (row[2] - c).abs() < 1e-12);
    assert!((row[0] * out.command[0] + row[1] * out.command[1] - c).abs() < 1e-6);
    assert_eq!(
        filter.rows()[1],
        [0.0, 0.0, -1.0],
        "unused rows are trivially satisfied"
    );
    assert_eq!(out.pedestrians, 1);
    assert!((out.min_clearance - (1.0 - 0.9125)).abs() < 1e-12);
}

#[test]
fn a_safe_command_passes_bit_for_bit() {
    let mut filter = SafetyFilterConfig::paper().build().unwrap();
    let command = [1.234567, -0.3456];
    let peds = [ped([8.0, 3.0], [0.0, -1.0]), ped([-5.0, -3.0], [0.1, 1.0])];
    let out = filter.filter([0.5, 0.2, 0.1], command, &peds);
    assert_eq!(out.command, command);
    assert!(!out.changed && out.slack == 0.0 && out.fallback.is_none());
    assert_eq!(out.status, clarabel::solver::SolverStatus::Solved);
    // Out-of-bounds references are clamped, which is not a change by the filter.
    let out = filter.filter([0.5, 0.2, 0.1], [3.0, 2.0], &[]);
    assert_eq!(out.command, [2.0, 1.5]);
    assert!(!out.changed);
}

/// A pedestrian inside the safety radius, beside the look-ahead point, walking into it at
/// 1.6 m/s: the row is a_v = 0, a_w = l, and even the largest yaw rate (l * 1.5 = 0.45 m/s)
/// cannot meet it. The slack takes the shortfall, the rest of the command stays optimal.
#[test]
fn an_infeasible_step_takes_the_slack_and_reports_it() {
    let config = SafetyFilterConfig {
        anticipation_time: 0.0,
        ..SafetyFilterConfig::paper()
    };
    let mut filter = config.build().unwrap();
    let (l, r) = (config.look_ahead, config.safety_radius());
    let d = 0.8;
    let out = filter.filter([0.0, 0.0, 0.0], [1.0, 0.2], &[ped([l, -d], [0.0, 1.6])]);
    let c = 1.6 - config.alpha * (d * d - r * r) / (2.0 * d) + config.step_error_bound() / config.dt;
    let shortfall = c - l * config.yaw_rate_bounds[1];
    assert!(shortfall > 1.0, "{shortfall}");
    assert!(out.changed && out.slack_active && out.fallback.is_none(), "{out:?}");
    assert!((out.slack - shortfall).abs() < 1e-5, "{} vs {shortfall}", out.slack);
    assert!((out.command[1] - 1.5).abs() < 1e-6, "{:?}", out.command);
    assert!(
        (out.command[0] - 1.0).abs() < 1e-5,
        "speed does not help here: {:?}",
        out.command
    );
    assert_eq!(filter.counters().slack_active, 1);
    assert!(out.min_clearance < 0.0);
}

#[test]
fn bad_input_takes_the_fallback_without_panicking() {
    let config = SafetyFilterConfig::paper();
    let mut filter = config.build().unwrap();
    let out = filter.filter([0.0, f64::NAN, 0.0], [1.0, 0.5], &[]);
    assert_eq!(out.fallback, Some(Fallback::InvalidInput));
    assert_eq!(out.command, [config.speed_bounds[0], 0.5]);
    let out = filter.filter([0.0, 0.0, 0.0], [1.0, 0.5], &[ped([1.0, f64::INFINITY], [0.0, 0.0])]);
    assert_eq!(out.fallback, Some(Fallback::InvalidInput));
    let out = filter.filter([0.0, 0.0, 0.0], [f64::NAN, f64::NAN], &[]);
    assert_eq!(out.command, [config.speed_bounds[0], 0.0]);
    assert_eq!(filter.counters().fallbacks, 3);
    // The solver still works afterwards.
    let out = filter.filter([0.0, 0.0, 0.0], [1.0, 0.5], &[ped([1.0, 0.3], [0.0, -1.0])]);
    assert!(out.fallback.is_none() && out.changed, "{out:?}");
}

#[test]
fn more_pedestrians_than_rows_keeps_the_nearest() {
    let config = SafetyFilterConfig {
        max_pedestrians: 2,
        ..SafetyFilterConfig::paper()
    };
    let mut filter = config.build().unwrap();
    let near = ped([1.2, 0.3], [0.0, -1.0]);
    let far = [ped([9.0, 4.0], [0.0, -1.0]), ped([7.0, -4.0], [0.0, 1.0])];
    let all = [far[0], near, far[1]];
    let out = filter.filter([0.0, 0.0, 0.0], [2.0, 0.0], &all);
    assert_eq!((out.pedestrians, out.dropped), (2, 1));
    let mut alone = config.build().unwrap();
    let reference = alone.filter([0.0, 0.0, 0.0], [2.0, 0.0], &[near, far[1]]);
    assert!((out.command[0] - reference.command[0]).abs() < 1e-9 && out.changed);
}

#[test]
fn bad_values_name_their_field() {
    let field = |f: fn(&mut SafetyFilterConfig)| {
        let mut c = SafetyFilterConfig::paper();
        f(&mut c);
        c.build().unwrap_err().to_string()
    };
    assert!(field(|c| c.alpha = 20.0).contains("alpha"));
    assert!(field(|c| c.look_ahead = 0.0).contains("look_ahead"));
    assert!(field(|c| c.speed_bounds = [2.0, 1.0]).contains("speed_bounds"));
    assert!(field(|c| c.slack_penalty = f64::NAN).contains("slack_penalty"));
    assert!(field(|c| c.max_pedestrians = 0).contains("max_pedestrians"));
    let text = toml::to_string(&SafetyFilterConfig::paper()).unwrap();
    let back: SafetyFilterConfig = toml::from_str(&text).unwrap();
    assert_eq!(back, SafetyFilterConfig::paper());
    let typo = text.replacen("alpha", "alpah", 1);
    assert!(
        toml::from_str::<SafetyFilterConfig>(&typo)
            .unwrap_err()
            .to_string()
            .contains("alpah")
    );
}

/// A feasible, well-scaled step from the benchmark (vanilla, medium seed 146, step 31) on
/// which clarabel 0.11.1 with its default step fraction hits the iteration limit when the
/// QP has unused rows: the retry solver solves it, and the answer equals the QP without them.
#[test]
fn a_stalled_solve_is_retried_not_dropped() {
    let peds = [
        ped(
            [6.376193523406982, -0.20454397797584534],
            [-0.03322601268848758, -1.0175078955664054],
        ),
        ped(
            [11.087759017944336, -0.39027678966522217],
            [0.052185057816132044, 1.1613571470773645],
        ),
        ped(
            [7.782877445220947, -0.04279894009232521],
            [0.048365592235839486, 0.7980048910080658],
        ),
        ped(
            [5.7651495933532715, -0.9923095107078552],
            [-0.8911800251725313, -0.03882527293525229],
        ),
    ];
    let pose = [4.154302835735593, 0.3447697438951618, 0.392440697376043];
    let command = [1.9964184761047363, -0.5770082473754883];
    let config = SafetyFilterConfig {
        anticipation_time: 0.0,
        ..SafetyFilterConfig::paper()
    };
    let out = config.build().unwrap().filter(pose, command, &peds);
    assert!(out.changed && out.fallback.is_none() && !out.slack_active, "{out:?}");
    let exact = SafetyFilterConfig {
        max_pedestrians: 4,
        ..config
    }
    .build()
    .unwrap()
    .filter(pose, command, &peds);
    assert!(!exact.retried);
    assert!((out.command[0] - exact.command[0]).abs() < 1e-6 && (out.command[1] - exact.command[1]).abs() < 1e-6);
}

/// A pedestrian 2.2 m left of the robot's path, 3 m ahead, walking across it at 1 m/s: its
/// current position is far enough, but the closest point of its next 0.75 s is not, so only
/// the anticipation row slows the robot down.
#[test]
fn anticipation_yields_before_the_pedestrian_arrives() {
    let plain = SafetyFilterConfig {
        anticipation_time: 0.0,
        ..SafetyFilterConfig::paper()
    };
    let crossing = [ped([3.0, 2.2], [0.0, -1.0])];
    let out = plain.build().unwrap().filter([0.0, 0.0, 0.0], [2.0, 0.0], &crossing);
    assert!(!out.changed, "{out:?}");
    let anticipating = SafetyFilterConfig::paper();
    assert_eq!(anticipating.rows(), 2 * anticipating.max_pedestrians);
    let mut filter = anticipating.build().unwrap();
    let out = filter.filter([0.0, 0.0, 0.0], [2.0, 0.0], &crossing);
    assert!(
        out.changed && !out.slack_active && out.anticipation_slack < 1e-6,
        "{out:?}"
    );
    assert!(out.command[0] < 2.0);
    // The anticipation row is the current row moved 0.75 s along the pedestrian's path.
    let n = anticipating.max_pedestrians;
    let mut ahead = plain.build().unwrap();
    ahead.filter([0.0, 0.0, 0.0], [2.0, 0.0], &[ped([3.0, 1.45], [0.0, -1.0])]);
    for (a, b) in filter.rows()[n].iter().zip(&ahead.rows()[0]) {
        assert!((a - b).abs() < 1e-12, "{:?} vs {:?}", filter.rows()[n], ahead.rows()[0]);
    }
}
