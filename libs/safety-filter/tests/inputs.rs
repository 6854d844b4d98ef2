//! The filter sees exactly what the planner sees: with noisy perception, the pedestrians it
//! uses are the planner's noisy view at every step, never the true positions, with the
//! pedestrians scripted or reactive.

use mppi::SerialBackend;
use mppi_predictors::ConstantVelocity;
use mppi_safety_filter::SafetyFilterConfig;
use mppi_safety_filter::benchmark::{EpisodeFilter, TracedFilter};
use mppi_social::benchmark::noise_seed;
use mppi_social::config::BenchmarkConfig;
use mppi_social::crowd::PedestrianMode;
use mppi_social::driver::{Moved, PedestrianState, Planned, Setup, StepSink, drive};
use mppi_social::episode::SceneWorld;
use mppi_social::scenario::{Level, generate};

/// The planner's current view and the true pedestrians at the start of every step.
#[derive(Default)]
struct Views {
    planner: Vec<Vec<[f64; 2]>>,
    truth: Vec<Vec<PedestrianState>>,
}

impl StepSink for Views {
    fn start(&mut self, _time: f64, _pose: [f64; 3], pedestrians: &[PedestrianState]) {
        self.truth.push(pedestrians.to_vec());
    }

    fn planned(&mut self, view: &Planned<'_>) {
        let current = view.agents.current().iter();
        self.planner.push(
            current
                .map(|a| [f64::from(a.position[0]), f64::from(a.position[1])])
                .collect(),
        );
    }

    fn moved(&mut self, view: &Moved<'_>) {
        self.truth.push(view.pedestrians.to_vec());
    }
}

fn check(mode: PedestrianMode) {
    let mut config = BenchmarkConfig::paper();
    config.perception.predictor = Some(Box::new(ConstantVelocity { window: 3 }));
    config.perception.observation_noise = 0.3;
    config.crowd.mode = mode;
    let scene = generate(Level::Hard, 5);
    let seed = noise_seed(5, 0);
    let mut world = SceneWorld::new(&config, &scene, seed).unwrap();
    let setup = Setup {
        config: &config,
        method: config.method("pgif").unwrap(),
        noise_seed: seed,
    };
    let inner = EpisodeFilter::new(&SafetyFilterConfig::paper()).unwrap();
    let mut filter = TracedFilter {
        inner,
        used: Vec::new(),
    };
    let mut views = Views::default();
    let driven = drive(
        &setup,
        &mut world,
        SerialBackend::default(),
        &mut filter,
        &mut [&mut views],
    )
    .unwrap();
    assert_eq!(filter.used.len(), driven.result.steps);
    let mut error = (0.0, 0usize);
    for (k, (time, used)) in filter.used.iter().enumerate() {
        assert!((time - k as f64 * f64::from(config.mppi.dt)).abs() < 1e-9);
        let used: Vec<[f64; 2]> = used.iter().map(|p| p.position).collect();
        assert_eq!(
            used, views.planner[k],
            "step {k}: the filter and the planner saw different pedestrians"
        );
        for (u, t) in used.iter().zip(&views.truth[k]) {
            let off = (u[0] - t.position[0]).hypot(u[1] - t.position[1]);
            assert!(off > 0.0, "step {k}: the filter saw a true position");
            error = (error.0 + off, error.1 + 1);
        }
    }
    // The noise it saw: about 0.3 m per coordinate.
    let mean = error.0 / error.1 as f64;
    assert!(mean > 0.15 && mean < 0.6, "{mode:?}: mean offset {mean} m");
}

#[test]
fn the_filter_uses_the_planners_noisy_view_of_scripted_pedestrians() {
    check(PedestrianMode::Scripted);
}

#[test]
fn the_filter_uses_the_planners_noisy_view_of_reactive_pedestrians() {
    check(PedestrianMode::Reactive);
}
