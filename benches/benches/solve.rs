//! Solve latency and throughput: the paper's configuration against the scalar baseline,
//! scaling in K and T, two public configurations of other MPPI libraries, and each cost term
//! on its own. Run: `cargo bench -p mppi-benches` (smoke run: `cargo test -p mppi-benches --benches`).

use std::hint::black_box;
use std::time::Duration;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use mppi::{
    AgentPredictions, Backend, Controller, Cost, CostSpec, MppiConfig, NoiseGenerator, Problem, SerialBackend,
    SolveContext,
};
use mppi_benches::worker_cpu::{self, PacedTally};
use mppi_benches::{OptIns, paper_controller, paper_controller_with, paper_pgif, predictions, scalar};
use mppi_costs::{
    AgentClearanceConfig, ControlEffort, Costmap, Exponential, GoalDistance, Inflation, OccupancyGrid, PathDeviation,
    PathForm, TerminalGoal,
};
use mppi_cpu::{RayonBackend, SpinBackend};
use mppi_dynamics::Unicycle;

const STATE: [f32; 3] = [0.0, 0.0, 0.0];

fn solve_loop<B: Backend>(b: &mut criterion::Bencher, controller: &mut Controller<B>, agents: &AgentPredictions) {
    b.iter(|| {
        let report = controller
            .solve(&SolveContext::new(0.0, &STATE).with_agents(agents))
            .unwrap();
        black_box(report.command()[0]);
    });
}

fn configure<'a>(c: &'a mut Criterion, name: &str) -> criterion::BenchmarkGroup<'a, criterion::measurement::WallTime> {
    let mut group = c.benchmark_group(name);
    group
        .sample_size(20)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    group
}

/// The paper's solve (K = 512, T = 40) with 1, 4 and 7 pedestrians: the scalar baseline, the
/// serial backend, and rayon and the spin backend on 1 and 2 threads; then the serial backend
/// and rayon and spin on 2 threads with the fast noise generator (`*_fast`), and the serial
/// backend and spin on 2 threads with it and the PGIF cost's fast exponential (`*_fast_exp`).
fn paper_solve(c: &mut Criterion) {
    let mut group = configure(c, "paper_solve");
    group.throughput(Throughput::Elements(512 * 40));
    for peds in [1, 4, 7] {
        let (controller, agents) = paper_controller(512, 40, peds, SerialBackend::default());
        let config = controller.config().clone();
        let mut nominal = controller.nominal().to_vec();
        let mut costs = vec![0.0; config.samples];
        let mut solve_index = 0;
        group.bench_with_input(BenchmarkId::new("scalar", peds), &peds, |b, _| {
            b.iter(|| {
                scalar::solve(&config, STATE, &mut nominal, solve_index, &agents, &mut costs);
                solve_index += 1;
                black_box(nominal[0]);
            })
        });
        let (mut serial, agents) = paper_controller(512, 40, peds, SerialBackend::default());
        group.bench_with_input(BenchmarkId::new("serial", peds), &peds, |b, _| {
            solve_loop(b, &mut serial, &agents)
        });
        for threads in [1, 2] {
            let (mut rayon, agents) = paper_controller(512, 40, peds, RayonBackend::new(threads, 64).unwrap());
            let id = BenchmarkId::new(format!("rayon{threads}"), peds);
            group.bench_with_input(id, &peds, |b, _| solve_loop(b, &mut rayon, &agents));
        }
        for threads in [1, 2] {
            let (mut spin, agents) = paper_controller(512, 40, peds, SpinBackend::new(threads, 64).unwrap());
            let id = BenchmarkId::new(format!("spin{threads}"), peds);
            group.bench_with_input(id, &peds, |b, _| solve_loop(b, &mut spin, &agents));
        }
        // The opt-in fast noise generator (`noise_generator = "fast"`), and with it the PGIF
        // cost's fast exponential (`exponential = "fast"`, `*_fast_exp`).
        let noise = OptIns {
            generator: NoiseGenerator::Fast,
            ..OptIns::default()
        };
        let both = OptIns {
            exponential: Exponential::Fast,
            ..noise
        };
        let fast: [(&str, OptIns, Box<dyn Backend>); 5] = [
            ("serial_fast", noise, Box::new(SerialBackend::default())),
            ("rayon2_fast", noise, Box::new(RayonBackend::new(2, 64).unwrap())),
            ("spin2_fast", noise, Box::new(SpinBackend::new(2, 64).unwrap())),
            ("serial_fast_exp", both, Box::new(SerialBackend::default())),
            ("spin2_fast_exp", both, Box::new(SpinBackend::new(2, 64).unwrap())),
        ];
        for (name, opt_ins, backend) in fast {
            let (mut ctrl, agents) = paper_controller_with(512, 40, peds, opt_ins, backend);
            group.bench_with_input(BenchmarkId::new(name, peds), &peds, |b, _| {
                solve_loop(b, &mut ctrl, &agents)
            });
        }
    }
    group.finish();
}

/// The paper's solve, 7 pedestrians, one solve every 2 ms and every 20 ms (the sleep is not
/// timed), as in a control loop slower than the spin backend's 200 us spin: its worker parks
/// between solves and wakes ahead of the next one. Beside the spin backend's rows,
/// `worker_cpu.json` holds the mean solve time and the worker's CPU time per period over the
/// same solves (warm-up included).
fn paper_solve_paced(c: &mut Criterion) {
    for period_ms in [2, 20] {
        let group_name = format!("paper_solve_paced_{period_ms}ms");
        let mut group = configure(c, &group_name);
        let period = Duration::from_millis(period_ms);
        if period_ms > 2 {
            group.sampling_mode(criterion::SamplingMode::Flat).sample_size(10);
        }
        let backends: [(&str, Box<dyn Backend>); 2] = [
            ("serial", Box::new(SerialBackend::default())),
            ("spin2", Box::new(SpinBackend::new(2, 64).unwrap())),
        ];
        for (name, backend) in backends {
            let (mut ctrl, agents) = paper_controller(512, 40, 7, backend);
            let mut tally = PacedTally::default();
            group.bench_function(name, |b| {
                b.iter_custom(|iterations| paced(&mut ctrl, &agents, period, iterations, &mut tally))
            });
            // A smoke run (`cargo test --benches`: one solve) leaves the measured file alone.
            if name.starts_with("spin") && tally.periods >= MEASURED_PERIODS {
                tally.write(&worker_cpu::criterion_dir(&group_name, name)).unwrap();
            }
        }
        group.finish();
    }
}

/// Fewer paced periods than this are a smoke run, not a measurement.
const MEASURED_PERIODS: u64 = 10;

/// `iterations` solves, each after a sleep of `period`; returns their summed time and adds
/// them and the workers' CPU time over them (sleeps included) to `tally`.
fn paced(
    ctrl: &mut Controller<Box<dyn Backend>>,
    agents: &AgentPredictions,
    period: Duration,
    iterations: u64,
    tally: &mut PacedTally,
) -> Duration {
    let mut timed = Duration::ZERO;
    let before = worker_cpu::spin_workers_ns();
    for _ in 0..iterations {
        std::thread::sleep(period);
        let start = std::time::Instant::now();
        let report = ctrl.solve(&SolveContext::new(0.0, &STATE).with_agents(agents)).unwrap();
        black_box(report.command()[0]);
        timed += start.elapsed();
    }
    let after = worker_cpu::spin_workers_ns();
    tally.periods += iterations;
    tally.solves += timed;
    tally.worker_ns += after.zip(before).map_or(0, |(a, b)| a - b);
    timed
}

/// A solve with almost no work (K = 128 in two chunks, T = 1, an integrator): what a backend's
/// hand-off costs per solve, serial against rayon and the spin backend on 2 threads.
fn handoff(c: &mut Criterion) {
    let mut group = configure(c, "handoff_K128_T1");
    let backends: [(&str, Box<dyn Backend>); 3] = [
        ("serial", Box::new(SerialBackend::default())),
        ("rayon2", Box::new(RayonBackend::new(2, 64).unwrap())),
        ("spin2", Box::new(SpinBackend::new(2, 64).unwrap())),
    ];
    for (name, backend) in backends {
        let model =
            mppi::FnDynamics::new("integrator", 1, 1, |x: &mut [f32], u: &[f32], dt| x[0] += u[0] * dt).unwrap();
        let problem =
            Problem::new(model).with_cost(mppi::FnCost::new("to one", |x: &[f32], _, _| (x[0] - 1.0).powi(2)));
        let config = MppiConfig {
            samples: 128,
            horizon: 1,
            ..MppiConfig::for_bounds(&[-1.0], &[1.0])
        };
        let mut ctrl = Controller::new(config, problem, backend).unwrap();
        group.bench_function(name, |b| {
            b.iter(|| black_box(ctrl.solve(&SolveContext::new(0.0, &[0.0])).unwrap().command()[0]))
        });
    }
    group.finish();
}

/// The library default (shaped noise, control cost, smoothing, adaptive temperature) on the
/// paper's PGIF problem, 7 pedestrians: what its features cost next to `paper_solve`.
fn library_default_solve(c: &mut Criterion) {
    let mut group = configure(c, "library_default_solve");
    group.throughput(Throughput::Elements(512 * 40));
    let adaptive = mppi::AdaptiveTemperature {
        target_ess: 0.05,
        min: 1e-3,
        max: 1e9,
    };
    let default = MppiConfig::for_bounds(&[1e-6, -1.5], &[2.0, 1.5]);
    let mut white = default.clone();
    white.noise.time_correlation = 0.0;
    let mut adaptive_config = default.clone();
    adaptive_config.update.adaptive_temperature = Some(adaptive);
    let variants = [
        ("white_fixed_temperature", white),
        ("default", default),
        ("default_adaptive", adaptive_config),
    ];
    for (name, config) in variants {
        let bench = mppi_social::config::BenchmarkConfig::paper();
        let problem = bench.method("pgif").unwrap().problem().unwrap();
        let mut ctrl = Controller::new(config, problem, SerialBackend::default()).unwrap();
        let times: Vec<f32> = ctrl.prediction_times(0.0).collect();
        let agents = predictions(&mppi_benches::pedestrians(7), &times);
        group.bench_function(name, |b| solve_loop(b, &mut ctrl, &agents));
    }
    group.finish();
}

/// K from 128 to 16384 at T = 40 and T = 100, 7 pedestrians: rayon on 2 threads (rows named
/// by K alone), the spin backend on 1 and 2 threads (`spin1/K`, `spin2/K`).
fn scaling(c: &mut Criterion) {
    for horizon in [40, 100] {
        let mut group = configure(c, &format!("scaling_T{horizon}"));
        for samples in [128, 512, 2048, 8192, 16384] {
            group.throughput(Throughput::Elements((samples * horizon) as u64));
            let (mut ctrl, agents) = paper_controller(samples, horizon, 7, RayonBackend::new(2, 64).unwrap());
            group.bench_with_input(BenchmarkId::from_parameter(samples), &samples, |b, _| {
                solve_loop(b, &mut ctrl, &agents)
            });
            for threads in [1, 2] {
                let backend = SpinBackend::new(threads, 64).unwrap();
                let (mut ctrl, agents) = paper_controller(samples, horizon, 7, backend);
                let id = BenchmarkId::new(format!("spin{threads}"), samples);
                group.bench_with_input(id, &samples, |b, _| solve_loop(b, &mut ctrl, &agents));
            }
        }
        group.finish();
    }
}

fn controller_for<B: Backend>(costs: &[Box<dyn CostSpec>], config: MppiConfig, backend: B) -> Controller<B> {
    controller_with(costs, Vec::new(), config, backend)
}

/// A unicycle controller on the costs of `specs` and the built `costs`.
fn controller_with<B: Backend>(
    specs: &[Box<dyn CostSpec>],
    mut costs: Vec<Box<dyn Cost>>,
    config: MppiConfig,
    backend: B,
) -> Controller<B> {
    costs.extend(specs.iter().map(|c| c.build().unwrap()));
    Controller::new(config, Problem::from_boxed(Box::new(Unicycle), costs), backend).unwrap()
}

/// The obstacle costmap of the differential-drive case: a 4 m x 3 m grid of 5 cm cells around
/// the route from (0, 0) to (2, 1), with three occupied blocks, inflated with an inscribed
/// radius of 0.25 m, a radius of 0.55 m and decay 3 (Nav2's example inflation radius and cost
/// scaling).
fn diff_drive_costmap() -> Costmap {
    let (width, height, resolution) = (80, 60, 0.05);
    let origin = [-1.0, -1.0, 0.0];
    // Blocks as [x0, y0, x1, y1] in metres.
    let blocks = [[0.6, -0.2, 0.9, 0.3], [1.2, 0.6, 1.5, 1.1], [0.2, 0.8, 0.5, 1.2]];
    let cells = (0..width * height)
        .map(|i| {
            let x = origin[0] + (i % width) as f32 * resolution + resolution / 2.0;
            let y = origin[1] + (i / width) as f32 * resolution + resolution / 2.0;
            let inside = |b: &[f32; 4]| (b[0]..b[2]).contains(&x) && (b[1]..b[3]).contains(&y);
            if blocks.iter().any(inside) { 1.0 } else { 0.0 }
        })
        .collect();
    let grid = OccupancyGrid::new(width, height, resolution, origin, cells).unwrap();
    let inflation = Inflation {
        inscribed_radius: 0.25,
        radius: 0.55,
        decay: 3.0,
    };
    Costmap::new(grid, Some(inflation), 100.0).unwrap()
}

/// MPPI-Generic's published differential-drive case: T = 100, dt = 0.02, a terminal goal, an
/// obstacle costmap (ours, [`diff_drive_costmap`], not their map) and control effort; rayon on
/// 2 threads (rows named by K alone) and, at MPPI-Generic's published K, the spin backend on 2
/// threads (`spin2/K`).
fn mppi_generic_diff_drive(c: &mut Criterion) {
    let mut group = configure(c, "mppi_generic_diff_drive_T100");
    for samples in [128, 512, 1024, 2048, 4096, 8192, 16384] {
        group.throughput(Throughput::Elements((samples * 100) as u64));
        let config = MppiConfig {
            samples,
            horizon: 100,
            dt: 0.02,
            ..MppiConfig::for_bounds(&[-1.0, -2.0], &[1.0, 2.0])
        };
        let costs: Vec<Box<dyn CostSpec>> = vec![
            Box::new(TerminalGoal {
                goal: [2.0, 1.0],
                weight: 10.0,
            }),
            Box::new(ControlEffort {
                weights: vec![0.1, 0.1],
            }),
        ];
        let costmap = || vec![Box::new(diff_drive_costmap()) as Box<dyn Cost>];
        let mut ctrl = controller_with(&costs, costmap(), config.clone(), RayonBackend::new(2, 64).unwrap());
        let agents = AgentPredictions::new();
        group.bench_with_input(BenchmarkId::from_parameter(samples), &samples, |b, _| {
            solve_loop(b, &mut ctrl, &agents)
        });
        if [1024, 2048, 4096, 16384].contains(&samples) {
            let mut ctrl = controller_with(&costs, costmap(), config, SpinBackend::new(2, 64).unwrap());
            group.bench_with_input(BenchmarkId::new("spin2", samples), &samples, |b, _| {
                solve_loop(b, &mut ctrl, &agents)
            });
        }
    }
    group.finish();
}

/// Nav2 MPPI's recommended size (K = 2000, T = 56, dt = 0.05) with Nav2-like terms: goal,
/// path following on a polyline, obstacles (10 points), control effort; rayon and the spin
/// backend on 2 threads.
fn nav2_like(c: &mut Criterion) {
    let mut group = configure(c, "nav2_like_K2000_T56");
    group.throughput(Throughput::Elements(2000 * 56));
    let config = MppiConfig {
        samples: 2000,
        horizon: 56,
        dt: 0.05,
        ..MppiConfig::for_bounds(&[0.0, -1.9], &[0.5, 1.9])
    };
    let path: Vec<[f32; 2]> = (0..20).map(|i| [i as f32 * 0.25, (i as f32 * 0.3).sin()]).collect();
    let costs: Vec<Box<dyn CostSpec>> = vec![
        Box::new(GoalDistance {
            goal: [5.0, 0.0],
            weight: 5.0,
        }),
        Box::new(PathDeviation {
            path,
            weight: 5.0,
            form: PathForm::SumOfSquares,
            extend_ends: false,
        }),
        Box::new(AgentClearanceConfig {
            weight: 100.0,
            radius: 0.5,
        }),
        Box::new(ControlEffort {
            weights: vec![0.1, 0.1],
        }),
    ];
    let mut ctrl = controller_for(&costs, config.clone(), RayonBackend::new(2, 64).unwrap());
    let obstacles: Vec<_> = (0..10)
        .map(|i| mppi_predictors::MotionModel::Linear {
            position: [0.5 * i as f64, 0.8],
            velocity: [0.0, 0.0],
        })
        .collect();
    let times: Vec<f32> = ctrl.prediction_times(0.0).collect();
    let agents = predictions(&obstacles, &times);
    group.bench_function("rayon2", |b| solve_loop(b, &mut ctrl, &agents));
    let mut ctrl = controller_for(&costs, config, SpinBackend::new(2, 64).unwrap());
    group.bench_function("spin2", |b| solve_loop(b, &mut ctrl, &agents));
    group.finish();
}

/// The paper's solve with one cost term at a time (and none), 7 pedestrians, one thread.
fn cost_terms(c: &mut Criterion) {
    let mut group = configure(c, "cost_terms_K512_T40");
    let terms: Vec<(&str, Option<Box<dyn CostSpec>>)> = vec![
        ("noise_and_dynamics_only", None),
        (
            "goal_distance",
            Some(Box::new(GoalDistance {
                goal: [14.0, 0.0],
                weight: 1000.0,
            })),
        ),
        (
            "terminal_goal",
            Some(Box::new(TerminalGoal {
                goal: [14.0, 0.0],
                weight: 1000.0,
            })),
        ),
        (
            "path_deviation",
            Some(Box::new(PathDeviation {
                path: vec![[0.0, 0.0], [15.0, 0.0]],
                weight: 5000.0,
                form: PathForm::Norm,
                extend_ends: true,
            })),
        ),
        ("static_obstacles_7", Some(Box::new(AgentClearanceConfig::paper()))),
        ("pgif_7", Some(Box::new(paper_pgif()))),
    ];
    let models = mppi_benches::pedestrians(7);
    for (name, term) in terms {
        let costs = term.map(|t| vec![t.build().unwrap()]).unwrap_or_default();
        let problem = Problem::from_boxed(Box::new(Unicycle), costs);
        let mut ctrl = Controller::new(MppiConfig::paper(), problem, SerialBackend::default()).unwrap();
        let times: Vec<f32> = ctrl.prediction_times(0.0).collect();
        let agents = predictions(&models, &times);
        group.bench_function(name, |b| solve_loop(b, &mut ctrl, &agents));
    }
    group.finish();
}

criterion_group!(
    benches,
    paper_solve,
    paper_solve_paced,
    handoff,
    library_default_solve,
    scaling,
    mppi_generic_diff_drive,
    nav2_like,
    cost_terms
);
criterion_main!(benches);
