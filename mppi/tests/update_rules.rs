//! The update rules in closed form: CEM converges on a quadratic, predictive sampling never
//! makes the nominal worse.

use mppi::UpdateSettings;
use mppi::{Controller, FnCost, FnDynamics, MppiConfig, Problem, SerialBackend, SolveContext, UpdateRuleSpec};

/// Controls that track `target(t)` on two channels, whatever the state (a quadratic in the
/// controls with its minimum inside the bounds), plus a pull of the state to the origin.
fn quadratic() -> Problem {
    let model = FnDynamics::new("integrator", 2, 2, |x: &mut [f32], u: &[f32], dt| {
        x[0] += u[0] * dt;
        x[1] += u[1] * dt;
    })
    .unwrap();
    Problem::new(model).with_cost(FnCost::new("track", |x: &[f32], u: &[f32], t| {
        let target = target(t);
        (u[0] - target[0]).powi(2) + 2.0 * (u[1] - target[1]).powi(2) + 0.1 * (x[0] * x[0] + x[1] * x[1])
    }))
}

fn target(t: usize) -> [f32; 2] {
    [0.3 + 0.01 * t as f32, -0.2]
}

fn config(rule: UpdateRuleSpec) -> MppiConfig {
    let base = MppiConfig::for_bounds(&[-1.0; 2], &[1.0; 2]);
    MppiConfig {
        samples: 256,
        horizon: 10,
        shift_nominal: false,
        update: UpdateSettings {
            smoothing: None,
            control_cost_weight: 0.0,
            rule,
            ..base.update
        },
        ..base
    }
}

#[test]
fn cem_converges_on_a_quadratic_and_its_spread_shrinks_to_the_floor() {
    let rule = UpdateRuleSpec::Cem(mppi::update::Cem {
        elite_fraction: 0.1,
        spread_floor: 0.02,
    });
    let mut ctrl = Controller::new(config(rule), quadratic(), SerialBackend::default()).unwrap();
    let state = [0.0, 0.0];
    for _ in 0..40 {
        ctrl.solve(&SolveContext::new(0.0, &state)).unwrap();
    }
    // The minimiser of the stage cost along the horizon: the state term is small but moves it
    // off the target, so compare with a tolerance well below the noise (sigma 0.5).
    for (t, u) in ctrl.nominal().chunks_exact(2).enumerate() {
        let want = target(t);
        assert!(
            (u[0] - want[0]).abs() < 0.05 && (u[1] - want[1]).abs() < 0.05,
            "step {t}: {u:?} vs {want:?}"
        );
    }
    assert!(ctrl.spread().iter().all(|&s| s < 0.1), "spread {:?}", ctrl.spread());
    let third = 1.0 / 26.0;
    assert!(
        ctrl.weights().iter().all(|&w| w == 0.0 || w == third),
        "26 elites of equal weight"
    );
    ctrl.reset();
    assert_eq!(ctrl.spread(), [1.0, 1.0]);
}

#[test]
fn predictive_sampling_never_increases_the_nominal_cost() {
    let config = {
        let base = config(UpdateRuleSpec::Mppi);
        MppiConfig {
            update: UpdateSettings {
                rule: UpdateRuleSpec::PredictiveSampling,
                ..base.update
            },
            ..base
        }
    };
    let mut ctrl = Controller::new(config, quadratic(), SerialBackend::default()).unwrap();
    let state = [0.5, -0.5];
    let mut previous: Option<f32> = None;
    // The cost of the initial nominal: rollout 0 of the first solve.
    let mut first = 0.0;
    for solve in 0..40 {
        let nominal_before = ctrl.nominal().to_vec();
        let report = ctrl.solve(&SolveContext::new(0.0, &state)).unwrap().clone();
        let best = report.best_rollout;
        assert!(report.nominal_cost <= ctrl.rollout_costs()[0], "solve {solve}");
        assert_eq!(report.nominal_cost, ctrl.rollout_costs()[best], "solve {solve}");
        assert_eq!(ctrl.weights()[best], 1.0);
        if let Some(p) = previous {
            assert!(
                report.nominal_cost <= p,
                "solve {solve}: {} after {p}",
                report.nominal_cost
            );
        } else {
            first = ctrl.rollout_costs()[0];
        }
        assert!(nominal_before.iter().all(|u| u.abs() <= 1.0));
        previous = Some(report.nominal_cost);
    }
    assert!(previous.unwrap() < 0.9 * first, "{first} -> {previous:?}");
}

#[test]
fn predictive_sampling_rejects_a_divisor_and_smoothing_by_name() {
    let mut ps = MppiConfig::paper();
    ps.update.rule = UpdateRuleSpec::PredictiveSampling;
    assert_eq!(ps.validate().unwrap_err().field(), Some("update_divisor"));
    ps.quirks.update_divisor = 1.0;
    assert!(ps.validate().is_ok());
    let mut smoothed = MppiConfig::for_bounds(&[-1.0], &[1.0]);
    smoothed.update.rule = UpdateRuleSpec::PredictiveSampling;
    assert_eq!(smoothed.validate().unwrap_err().field(), Some("smoothing"));
}

/// A rule of one's own, written outside the crate: the best two rollouts, weighed alike, and a
/// spread halved every iteration; it refuses a config with one sample.
#[derive(Debug)]
struct BestTwo;

impl mppi::UpdateRule for BestTwo {
    fn check(&self, config: &MppiConfig) -> Result<(), mppi::ConfigError> {
        mppi::error::ensure(config.samples >= 2, "samples", config.samples, "best-two needs two")
    }

    fn weigh(&self, costs: &[f32], _: &mppi::update::WeightStats, order: &mut Vec<usize>, weights: &mut [f32]) -> f32 {
        order.clear();
        order.extend(0..costs.len());
        order.sort_by(|&a, &b| costs[a].total_cmp(&costs[b]));
        weights.fill(0.0);
        weights[order[0]] = 0.5;
        weights[order[1]] = 0.5;
        2.0
    }

    fn refit_spread(&self, _: &mut mppi::update::SpreadFit<'_>, spread: &mut [f32]) {
        spread.iter_mut().for_each(|s| *s *= 0.5);
    }
}

#[test]
fn a_rule_of_ones_own_plugs_in() {
    let ctrl = Controller::new(config(UpdateRuleSpec::Mppi), quadratic(), SerialBackend::default()).unwrap();
    let mut ctrl = ctrl.with_update_rule(BestTwo).unwrap();
    let report = ctrl.solve(&SolveContext::new(0.0, &[0.0, 0.0])).unwrap().clone();
    let mut order: Vec<usize> = (0..256).collect();
    order.sort_by(|&a, &b| ctrl.rollout_costs()[a].total_cmp(&ctrl.rollout_costs()[b]));
    let weighted: Vec<usize> = (0..256).filter(|&k| ctrl.weights()[k] > 0.0).collect();
    let mut best_two = order[..2].to_vec();
    best_two.sort();
    assert_eq!(weighted, best_two);
    assert_eq!(report.effective_sample_size, 2.0);
    assert_eq!(ctrl.spread(), [0.5, 0.5]);
    ctrl.solve(&SolveContext::new(0.1, &[0.0, 0.0])).unwrap();
    assert_eq!(ctrl.spread(), [0.25, 0.25]);
    ctrl.reset();
    assert_eq!(ctrl.spread(), [1.0, 1.0]);
    // The rule's own check runs against the config.
    let one = MppiConfig {
        samples: 1,
        ..config(UpdateRuleSpec::Mppi)
    };
    let ctrl = Controller::new(one, quadratic(), SerialBackend::default()).unwrap();
    let err = ctrl.with_update_rule(BestTwo).err().unwrap();
    assert_eq!(err.field(), Some("samples"));
}
