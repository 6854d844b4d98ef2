//! CPU vs wgpu parity, layer by layer: generator words, normals and math, per-rollout costs,
//! the updated nominal and the winning rollout. Without an adapter these tests fail, unless
//! `MPPI_SKIP_GPU=1` says to skip them (they then say so and pass).

use mppi::conformance::{Case, Tolerance, agrees_with_serial};
use mppi::gpu::{DeviceData, GpuForm, WgslCode, WgslData};
use mppi::sampling::NoiseKey;
use mppi::sampling::{Interpolation, NoiseKnots};
use mppi::{AgentState, Backend, Controller, MppiConfig, NoiseGenerator, Problem, SerialBackend, SolveContext};
use mppi::{NoiseSettings, ReferenceQuirks, UpdateSettings};
use mppi_costs::{
    AgentClearanceConfig, ControlEffort, ControlRate, ControlTracking, Exponential, FixedObstacles, GoalDistance,
    PathDeviation, PathForm, PgifConfig, PredictedClearanceConfig, PredictionUncertainty, StandingAgents, StateLimits,
    StateTracking, TerminalGoal,
};
use mppi_dynamics::{CartPole, DoubleIntegrator, KinematicBicycle, Pendulum, Unicycle};
use mppi_wgpu::{Gpu, WgpuBackend};

/// The device, or `None` when there is none and the run says to skip (`MPPI_SKIP_GPU=1`).
fn gpu() -> Option<Gpu> {
    Gpu::for_tests().expect("no GPU adapter: install Mesa's lavapipe, or set MPPI_SKIP_GPU=1 to skip")
}

#[test]
fn generator_words_are_equal_and_normals_and_math_agree() {
    let Some(gpu) = gpu() else { return };
    let inputs: Vec<(u32, f32)> = (0..65_536u32)
        .map(|i| {
            let counter = i.wrapping_mul(2_654_435_761);
            // x over (0, 80]: exp's range below overflow, ln's positive domain, many periods.
            (counter, (i as f32 + 0.5) * (80.0 / 65_536.0))
        })
        .collect();
    for generator in [NoiseGenerator::Standard, NoiseGenerator::Fast] {
        let key = NoiseKey::new(1234, 7).with_generator(generator);
        let gpu_values = mppi_wgpu::probe::probe(&gpu, key, &inputs).unwrap();
        let (mut normal, mut exp, mut ln, mut trig) = (0.0f32, 0.0f32, 0.0f32, 0.0f32);
        let mut unequal_normals = 0;
        for (&(counter, x), g) in inputs.iter().zip(&gpu_values) {
            let (w0, w1) = key.words(counter);
            assert_eq!(g.words, [w0, w1], "{generator:?} words at counter {counter}");
            let (z0, z1) = key.normal_pair(counter);
            unequal_normals += usize::from(g.normals != [z0, z1]);
            normal = normal.max((g.normals[0] - z0).abs()).max((g.normals[1] - z1).abs());
            let (e, fe) = (mppi::math::exp(x), mppi::math::fast_exp(x));
            exp = exp.max((g.exp - e).abs() / e).max((g.fast_exp - fe).abs() / fe);
            ln = ln
                .max((g.ln - mppi::math::ln(x)).abs())
                .max((g.fast_ln - mppi::math::fast_ln(x)).abs());
            let (s, c) = mppi::math::sincos(x);
            let (st, ct) = mppi::math::sincos_turns(x);
            let (sf, cf) = mppi::math::fast_sincos_turns(x);
            for d in [
                g.sincos[0] - s,
                g.sincos[1] - c,
                g.sincos_turns[0] - st,
                g.sincos_turns[1] - ct,
                g.fast_sincos_turns[0] - sf,
                g.fast_sincos_turns[1] - cf,
            ] {
                trig = trig.max(d.abs());
            }
        }
        eprintln!(
            "{generator:?}: {unequal_normals} normal pairs not bit-equal, max |normal| diff {normal:e}, \
             exp rel {exp:e}, ln {ln:e}, sin/cos {trig:e}"
        );
        assert!(normal <= 1e-6, "{generator:?} normals differ by {normal}");
        assert!(exp <= 1e-6 && ln <= 1e-6 && trig <= 1e-6, "{exp} {ln} {trig}");
    }
}

/// Seven pedestrians crossing the robot's path (a paper-like scene), some standing.
fn walkers() -> Vec<AgentState> {
    vec![
        AgentState::new(4.0, -3.0, 0.1, 0.9),
        AgentState::new(6.5, 2.5, 0.0, -1.0),
        AgentState::new(8.0, -0.5, 0.0, 0.0),
        AgentState::new(9.5, 3.0, -0.2, -0.8),
        AgentState::new(11.0, -2.0, 0.05, 0.7),
        AgentState::new(2.5, 1.0, 0.6, -0.1),
        AgentState::new(12.5, 0.4, -0.9, 0.0),
    ]
}

fn navigation(pgif: PgifConfig) -> Problem {
    let goal = [14.0, 0.0];
    Problem::new(Unicycle)
        .with_cost(GoalDistance { goal, weight: 1000.0 })
        .with_cost(TerminalGoal { goal, weight: 1000.0 })
        .with_cost(PathDeviation {
            path: vec![[0.0, 0.0], [15.0, 0.0]],
            weight: 5000.0,
            form: PathForm::Norm,
            extend_ends: true,
        })
        .with_cost(pgif.build().unwrap())
}

fn vanilla() -> Problem {
    let goal = [14.0, 0.0];
    Problem::new(Unicycle)
        .with_cost(GoalDistance { goal, weight: 1000.0 })
        .with_cost(AgentClearanceConfig::paper().build().unwrap())
}

fn bicycle() -> Problem {
    Problem::new(KinematicBicycle::new(0.8).unwrap())
        .with_cost(TerminalGoal {
            goal: [6.0, 2.0],
            weight: 10.0,
        })
        .with_cost(ControlEffort {
            weights: vec![0.1, 0.5],
        })
        .with_cost(PathDeviation {
            path: vec![[0.0, 0.0], [3.0, 0.5], [6.0, 2.0]],
            weight: 2.0,
            form: PathForm::SumOfSquares,
            extend_ends: false,
        })
        .with_cost(AgentClearanceConfig::paper().build().unwrap())
}

/// Runs `solves` closed-loop solves among the walkers on both backends from the same states
/// and compares costs, winners and nominals at each (the conformance suite's check).
fn compare(
    gpu: &Gpu,
    name: &str,
    config: MppiConfig,
    problem: impl Fn() -> Problem + Send + Sync + 'static,
    start: &[f32],
    solves: usize,
) {
    let case = Case::new(name, config, problem, start)
        .with_solves(solves)
        .with_agents(walkers());
    agrees_with_serial(WgpuBackend::new(gpu), &case, Tolerance::GPU);
}

// The whole suite on the paper's problem and a built-in model, on the device.
mppi::backend_conformance!(
    backend: || gpu().map(|gpu| WgpuBackend::new(&gpu)),
    cases: [
        Case::new("pgif paper", MppiConfig::paper(), || navigation(PgifConfig::paper()), &[0.0, 0.0, 0.0])
            .with_agents(walkers()),
        Case::new("pgif paper, fast generator", {
            let base = MppiConfig::paper();
            MppiConfig {
                noise: NoiseSettings {
                    generator: NoiseGenerator::Fast,
                    ..base.noise
                },
                ..base
            }
        }, || navigation(PgifConfig::paper()), &[0.0, 0.0, 0.0])
            .with_agents(walkers()),
        Case::new("pgif paper, fast exponential", MppiConfig::paper(), || navigation(PgifConfig {
            exponential: Exponential::Fast,
            ..PgifConfig::paper()
        }), &[0.0, 0.0, 0.0])
            .with_agents(walkers()),
        Case::new("double integrator", MppiConfig { samples: 256, ..MppiConfig::for_bounds(&[-1.0; 2], &[1.0; 2]) }, double_integrator, &[0.0; 4]),
    ],
    tolerance: Tolerance::GPU,
);

#[test]
fn paper_preset_costs_winners_and_nominals_agree() {
    let Some(gpu) = gpu() else { return };
    compare(
        &gpu,
        "pgif paper",
        MppiConfig::paper(),
        || navigation(PgifConfig::paper()),
        &[0.0, 0.0, 0.0],
        8,
    );
    compare(&gpu, "vanilla paper", MppiConfig::paper(), vanilla, &[0.0, 0.0, 0.0], 4);
}

#[test]
fn library_default_noise_shapes_and_control_cost_agree() {
    let Some(gpu) = gpu() else { return };
    let base = MppiConfig {
        samples: 256,
        ..MppiConfig::for_bounds(&[0.0, -1.0], &[1.5, 1.0])
    };
    // Standing pedestrians blended, and both field options beyond the paper (amplitude != 1).
    let blended = PgifConfig {
        standing: StandingAgents::Isotropic {
            blend_speed: 0.2,
            sigma: 0.6,
        },
        discount: 0.95,
        uncertainty: Some(PredictionUncertainty {
            growth: 0.3,
            normalize: true,
        }),
        ..PgifConfig::paper()
    };
    compare(
        &gpu,
        "library default",
        base.clone(),
        move || navigation(blended),
        &[0.0, 0.0, 0.0],
        4,
    );
    let correlated = MppiConfig {
        noise: NoiseSettings {
            covariance: Some(vec![vec![0.09, 0.03], vec![0.03, 0.16]]),
            sigma: vec![0.3, 0.4],
            ..base.noise.clone()
        },
        quirks: ReferenceQuirks {
            rollout_points: mppi::RolloutPoints::AfterEachControl,
            ..base.quirks
        },
        ..base.clone()
    };
    compare(&gpu, "correlated", correlated, bicycle, &[0.0, 0.0, 0.0, 0.5], 4);
}

/// CEM (its spread refit each solve, on correlated AR(1) noise) and predictive sampling (the
/// nominal as rollout 0, white noise) on both backends.
#[test]
fn update_rules_agree() {
    let Some(gpu) = gpu() else { return };
    let cem = {
        let base = MppiConfig::for_bounds(&[0.0, -1.0], &[1.5, 1.0]);
        MppiConfig {
            samples: 256,
            noise: NoiseSettings {
                covariance: Some(vec![vec![0.09, 0.03], vec![0.03, 0.16]]),
                sigma: vec![0.3, 0.4],
                ..base.noise
            },
            update: UpdateSettings {
                rule: mppi::UpdateRuleSpec::Cem(mppi::update::Cem {
                    elite_fraction: 0.1,
                    spread_floor: 0.05,
                }),
                ..base.update
            },
            ..base
        }
    };
    compare(&gpu, "cem", cem, bicycle, &[0.0, 0.0, 0.0, 0.5], 4);
    let predictive = {
        let base = MppiConfig::paper();
        MppiConfig {
            update: UpdateSettings {
                rule: mppi::UpdateRuleSpec::PredictiveSampling,
                ..base.update
            },
            quirks: ReferenceQuirks {
                update_divisor: 1.0,
                ..base.quirks
            },
            ..base
        }
    };
    compare(&gpu, "predictive sampling", predictive, vanilla, &[0.0, 0.0, 0.0], 4);
}

/// Normal-log-normal draws (with AR(1) noise, and with coloured noise on correlated channels),
/// coloured draws alone, and draws on knots (zero-order hold, Catmull-Rom) on both backends.
#[test]
fn noise_draws_agree() {
    let Some(gpu) = gpu() else { return };
    let base = MppiConfig {
        samples: 256,
        ..MppiConfig::for_bounds(&[0.0, -1.0], &[1.5, 1.0])
    };
    let log_normal = MppiConfig {
        noise: NoiseSettings {
            log_normal_sigma: 0.5,
            ..base.noise.clone()
        },
        ..base.clone()
    };
    compare(&gpu, "log-normal", log_normal, vanilla, &[0.0, 0.0, 0.0], 4);
    let pink = MppiConfig {
        noise: NoiseSettings {
            colour_exponent: 1.0,
            time_correlation: 0.0,
            ..base.noise.clone()
        },
        ..base.clone()
    };
    compare(&gpu, "pink", pink, vanilla, &[0.0, 0.0, 0.0], 4);
    let both = MppiConfig {
        noise: NoiseSettings {
            covariance: Some(vec![vec![0.09, 0.03], vec![0.03, 0.16]]),
            sigma: vec![0.3, 0.4],
            colour_exponent: 1.5,
            log_normal_sigma: 0.3,
            time_correlation: 0.0,
            ..base.noise.clone()
        },
        ..base.clone()
    };
    compare(&gpu, "coloured log-normal", both, bicycle, &[0.0, 0.0, 0.0, 0.5], 4);
    for (count, interpolation) in [(4, Interpolation::ZeroOrderHold), (8, Interpolation::CatmullRom)] {
        let knotted = MppiConfig {
            noise: NoiseSettings {
                knots: Some(NoiseKnots {
                    count,
                    interpolation,
                    nominal: false,
                }),
                log_normal_sigma: 0.2,
                ..base.noise.clone()
            },
            ..base.clone()
        };
        compare(&gpu, "knots", knotted, vanilla, &[0.0, 0.0, 0.0], 4);
    }
    // The fast generator through the non-plain draws (log-normal keys, the FIR's sums).
    let fast = MppiConfig {
        noise: NoiseSettings {
            generator: NoiseGenerator::Fast,
            colour_exponent: 1.0,
            log_normal_sigma: 0.3,
            time_correlation: 0.0,
            ..base.noise.clone()
        },
        ..base.clone()
    };
    compare(&gpu, "fast coloured log-normal", fast, vanilla, &[0.0, 0.0, 0.0], 4);
}

/// The state-generic terms for a model with `nx` states and `nu` controls: tracking of a
/// reference trajectory with a terminal term (the components `angles` wrapped), control
/// tracking and soft limits.
fn tracking(problem: Problem, reference: Vec<Vec<f32>>, angles: Vec<usize>, nu: usize, limit: f32) -> Problem {
    let nx = reference[0].len();
    problem
        .with_cost(StateTracking {
            reference,
            weights: (0..nx).map(|i| 1.0 / (1 + i) as f32).collect(),
            terminal_weights: vec![5.0; nx],
            angles,
        })
        .with_cost(ControlTracking {
            target: vec![0.2; nu],
            weights: vec![0.1; nu],
        })
        .with_cost(StateLimits {
            min: vec![-limit; nx],
            max: vec![limit; nx],
            weight: 50.0,
        })
}

fn double_integrator() -> Problem {
    let reference = (0..30)
        .map(|t| vec![0.1 * t as f32, 0.05 * t as f32, 1.0, 0.5])
        .collect();
    tracking(Problem::new(DoubleIntegrator), reference, vec![], 2, 1.5).with_cost(FixedObstacles {
        discs: vec![[1.0, 0.6, 0.4], [2.0, 1.0, 0.3]],
        segments: vec![[[0.0, -0.5], [4.0, -0.5]]],
        polygons: vec![vec![[1.5, -0.2], [2.5, -0.2], [2.0, 0.4]]],
        ..FixedObstacles::new(100.0, 0.3)
    })
}

fn pendulum() -> Problem {
    let model = Pendulum {
        damping: 0.1,
        ..Pendulum::default()
    };
    tracking(Problem::new(model), vec![vec![0.0, 0.0]], vec![0], 1, 8.0)
}

fn cart_pole() -> Problem {
    tracking(Problem::new(CartPole::default()), vec![vec![0.0; 4]], vec![2], 1, 6.0)
}

/// The double integrator with a control-rate term, which reads the step before's controls.
fn smooth_double_integrator() -> Problem {
    tracking(
        Problem::new(DoubleIntegrator),
        vec![vec![2.0, 1.0, 0.0, 0.0]],
        vec![],
        2,
        1.5,
    )
    .with_cost(ControlRate {
        weights: vec![1.0, 3.0],
    })
}

#[test]
fn new_models_and_costs_agree() {
    let Some(gpu) = gpu() else { return };
    let config = |bound: f32, nu: usize| MppiConfig {
        samples: 256,
        ..MppiConfig::for_bounds(&vec![-bound; nu], &vec![bound; nu])
    };
    let pi = std::f32::consts::PI;
    compare(
        &gpu,
        "double integrator",
        config(1.0, 2),
        double_integrator,
        &[0.0; 4],
        4,
    );
    compare(&gpu, "pendulum", config(3.0, 1), pendulum, &[pi, 0.0], 4);
    compare(&gpu, "cart-pole", config(10.0, 1), cart_pole, &[0.0, 0.0, pi, 0.0], 4);
    compare(
        &gpu,
        "control rate",
        config(1.0, 2),
        smooth_double_integrator,
        &[0.0, 0.0, 0.5, -0.5],
        4,
    );
}

#[test]
fn kernels_are_cached_by_source() {
    let Some(gpu) = gpu() else { return };
    let mut a = WgpuBackend::new(&gpu);
    let mut b = WgpuBackend::new(&gpu);
    let problem = navigation(PgifConfig::paper());
    // The second prepare of the same kernel reuses the compiled pipeline: both must work.
    a.prepare(&problem, 128, 40).unwrap();
    b.prepare(&problem, 256, 40).unwrap();
    let mut controller = Controller::new(MppiConfig::paper(), problem, b).unwrap();
    let report = controller.solve(&SolveContext::new(0.0, &[0.0, 0.0, 0.0])).unwrap();
    assert!(report.min_cost.is_finite());
}

/// The walkers with three weighted modes each (walking on, turning, slowing to a stop): PGIF's
/// weighted sum over modes on both backends, closed loop over 4 solves.
#[test]
fn pgif_over_modes_agrees() {
    let pgif = PgifConfig {
        uncertainty: Some(PredictionUncertainty {
            growth: 0.5,
            normalize: true,
        }),
        ..PgifConfig::paper()
    };
    modes_agree(|| navigation(pgif));
}

/// The clearance from every mode's prediction (the planner's side of passive safety), over
/// the first 10 points, with the paper's PGIF beside it.
#[test]
fn predicted_clearance_over_modes_agrees() {
    let clearance = PredictedClearanceConfig {
        weight: 1e6,
        radius: 1.29,
        points: 10,
    };
    modes_agree(|| navigation(PgifConfig::paper()).with_cost(clearance.build().unwrap()));
}

/// Closed loop over 4 solves among the walkers, each with three weighted modes: per-rollout
/// costs and nominals of `problem` on both backends.
fn modes_agree(problem: impl Fn() -> Problem) {
    let Some(gpu) = gpu() else { return };
    let config = MppiConfig::paper();
    let mut cpu = Controller::new(config.clone(), problem(), SerialBackend::default()).unwrap();
    let mut wgpu = Controller::new(config.clone(), problem(), WgpuBackend::new(&gpu)).unwrap();
    let mut state = vec![0.0f32; 3];
    let mut agents = mppi::AgentPredictions::new();
    for step in 0..4 {
        let now = step as f32 * config.dt;
        let times: Vec<f32> = cpu.prediction_times(now).collect();
        agents.reset(&times, &walkers());
        agents.set_modes(3);
        for (i, w) in walkers().iter().enumerate() {
            let [vx, vy] = w.velocity;
            for (m, weight) in [0.5, 0.3, 0.2].into_iter().enumerate() {
                let (states, share) = agents.mode_mut(i, m);
                *share = weight;
                for (s, &t) in states.iter_mut().zip(&times) {
                    // On, turned by 0.5 rad/s (velocity rotated), or slowed by a factor.
                    let (c, sn) = (0.5 * t * m as f32).sin_cos();
                    let (ux, uy) = if m == 1 {
                        (vx * sn - vy * c, vx * c + vy * sn)
                    } else {
                        (vx, vy)
                    };
                    let k = if m == 2 { 1.0 / (1.0 + t) } else { 1.0 };
                    *s = AgentState::new(w.position[0] + ux * k * t, w.position[1] + uy * k * t, ux * k, uy * k);
                }
            }
        }
        let ctx = SolveContext::new(now, &state).with_agents(&agents);
        let command = cpu.solve(&ctx).unwrap().command().to_vec();
        wgpu.solve(&ctx).unwrap();
        for (k, (a, b)) in cpu.rollout_costs().iter().zip(wgpu.rollout_costs()).enumerate() {
            let rel = f64::from((a - b).abs()) / f64::from(a.abs()).max(1.0);
            assert!(rel <= Tolerance::GPU.cost, "solve {step} rollout {k}: cpu {a} wgpu {b}");
        }
        for (a, b) in cpu.nominal().iter().zip(wgpu.nominal()) {
            assert!(
                (a - b).abs() <= Tolerance::GPU.nominal,
                "solve {step} nominal: cpu {a} wgpu {b}"
            );
        }
        mppi::problem::step_single(cpu.problem().dynamics(), &mut state, &command, config.dt);
    }
}

/// A point in the plane driven by its velocity whose position turns NaN past `x = 1`.
struct Cliff;

impl mppi::Dynamics for Cliff {
    fn name(&self) -> &str {
        "cliff"
    }

    fn state_dim(&self) -> usize {
        2
    }

    fn control_dim(&self) -> usize {
        2
    }

    fn step(&self, state: &mut mppi::BatchMut<'_>, control: &mppi::Batch<'_>, dt: f32) {
        let [x, y] = state.columns_mut();
        let [vx, vy] = control.columns();
        for (((x, y), vx), vy) in x.iter_mut().zip(y.iter_mut()).zip(vx).zip(vy) {
            *x += vx * dt;
            *y = if *x > 1.0 { f32::NAN } else { *y + vy * dt };
        }
    }

    fn gpu(&self) -> Option<&dyn GpuForm> {
        Some(self)
    }
}

impl GpuForm for Cliff {
    fn code(&self) -> WgslCode {
        // The NaN is written as bits: WGSL arithmetic need not produce one.
        mppi::WgslCode::new(
            "cliff",
            "fn cliff_step(base: u32, x: State, u: Control, dt: f32) -> State {\n\
             \x20   var next = x;\n    next[0] = x[0] + u[0] * dt;\n    next[1] = x[1] + u[1] * dt;\n\
             \x20   if next[0] > 1.0f {\n        next[1] = bitcast<f32>(0x7fc00000u);\n    }\n\
             \x20   return next;\n}\n",
        )
    }
}

/// Rollouts the model makes NaN, which `GoalDistance` alone would hide, are excluded on both
/// backends alike, and the nominals agree.
#[test]
fn non_finite_rollouts_are_excluded_alike() {
    let Some(gpu) = gpu() else { return };
    let problem = || {
        Problem::new(Cliff).with_cost(GoalDistance {
            goal: [3.0, 0.0],
            weight: 1.0,
        })
    };
    let mut config = MppiConfig::for_bounds(&[-2.0, -2.0], &[2.0, 2.0]);
    (config.samples, config.horizon, config.noise.sigma) = (256, 20, vec![1.5, 0.5]);
    let mut cpu = Controller::new(config.clone(), problem(), SerialBackend::default()).unwrap();
    let mut wgpu = Controller::new(config, problem(), WgpuBackend::new(&gpu)).unwrap();
    let ctx = SolveContext::new(0.0, &[0.0, 0.0]);
    let excluded = cpu.solve(&ctx).unwrap().non_finite;
    assert!(excluded > 10, "the test needs rollouts that fall: {excluded}");
    assert_eq!(wgpu.solve(&ctx).unwrap().non_finite, excluded);
    for (k, (a, b)) in cpu.rollout_costs().iter().zip(wgpu.rollout_costs()).enumerate() {
        assert_eq!(a.is_nan(), b.is_nan(), "rollout {k}: cpu {a} wgpu {b}");
    }
    for (a, b) in cpu.nominal().iter().zip(wgpu.nominal()) {
        assert!((a - b).abs() <= 1e-3, "nominal: cpu {a} wgpu {b}");
    }
}

/// More rollouts than one dispatch can hold is a typed error before any buffer is created.
#[test]
fn a_dispatch_over_the_device_limit_is_a_size_error() {
    let Some(gpu) = gpu() else { return };
    let config = MppiConfig {
        samples: 10_000_000,
        horizon: 2,
        // The host's own limit is not what this test is about.
        memory_limit_bytes: Some(u64::MAX),
        ..MppiConfig::for_bounds(&[-1.0, -1.0], &[1.0, 1.0])
    };
    let problem = Problem::new(DoubleIntegrator).with_cost(ControlEffort {
        weights: vec![1.0, 1.0],
    });
    match Controller::new(config, problem, WgpuBackend::new(&gpu)) {
        Err(mppi::ConfigError::TooLarge { what, .. }) => assert!(what.contains("workgroups"), "{what}"),
        Err(other) => panic!("not a size error: {other}"),
        Ok(_) => panic!("accepted"),
    }
}

/// A 40 x 30 map of 0.1 m cells turned by 0.3 rad, with a wall and a block, inflated.
fn costmap_grid(door_open: bool) -> mppi_costs::OccupancyGrid {
    let (w, h) = (40, 30);
    let cells = (0..w * h)
        .map(|i| {
            let (col, row) = (i % w, i / w);
            let wall = col == 20 && !(door_open && (12..18).contains(&row));
            let block = (8..12).contains(&col) && (20..24).contains(&row);
            if wall || block { 1.0 } else { 0.05 * (col % 3) as f32 }
        })
        .collect();
    mppi_costs::OccupancyGrid::new(w, h, 0.1, [-0.5, -1.0, 0.3], cells).unwrap()
}

fn costmap() -> mppi_costs::Costmap {
    let inflation = mppi_costs::Inflation {
        inscribed_radius: 0.15,
        radius: 0.6,
        decay: 5.0,
    };
    let mut costmap = mppi_costs::Costmap::new(costmap_grid(true), Some(inflation), 50.0).unwrap();
    costmap.outside = 0.5;
    costmap
}

/// A named change of a part through its handle.
type Change<'a, T> = (&'a str, &'a dyn Fn(&mut T));

/// A term read from device data (`part`) alone on the double integrator, whose linear steps
/// round alike on both sides, so that the rollout costs can be compared exactly: first as
/// built, then after each change through its handle, the CPU and wgpu controllers changed
/// alike. A third controller keeps the part as built, and each change named in `must_change`
/// must move its costs away from that one's, for the check to mean anything.
fn device_part_follows_its_handle<T: mppi::Cost + Clone>(part: T, changes: &[Change<'_, T>], must_change: &[&str]) {
    let Some(gpu) = gpu() else { return };
    let config = {
        let base = MppiConfig::for_bounds(&[-2.0, -2.0], &[2.0, 2.0]);
        MppiConfig {
            samples: 256,
            horizon: 30,
            noise: NoiseSettings {
                sigma: vec![1.0, 1.0],
                ..base.noise
            },
            ..base
        }
    };
    let problem = || {
        let mut problem = Problem::new(DoubleIntegrator);
        let handle = problem.add_cost(part.clone());
        (problem, handle)
    };
    let (cpu_problem, cpu_part) = problem();
    let (gpu_problem, gpu_part) = problem();
    let (stale_problem, _) = problem();
    let mut cpu = Controller::new(config.clone(), cpu_problem, SerialBackend::default()).unwrap();
    let mut stale = Controller::new(config.clone(), stale_problem, SerialBackend::default()).unwrap();
    let mut wgpu = Controller::new(config, gpu_problem, WgpuBackend::new(&gpu)).unwrap();
    let ctx = SolveContext::new(0.0, &[0.2, 0.3, 0.5, 0.2]);
    let mut solve_and_compare = |cpu: &mut Controller, wgpu: &mut Controller<WgpuBackend>, what: &str| {
        cpu.solve(&ctx).unwrap();
        stale.solve(&ctx).unwrap();
        wgpu.solve(&ctx).unwrap();
        let (a, b) = (cpu.rollout_costs(), wgpu.rollout_costs());
        let differ = a.iter().zip(b).filter(|(a, b)| a != b).count();
        let worst = a
            .iter()
            .zip(b)
            .map(|(a, b)| (a - b).abs() / a.abs().max(1.0))
            .fold(0.0, f32::max);
        eprintln!(
            "{what}: {differ} of {} rollout costs differ, largest relative difference {worst:e}",
            a.len()
        );
        assert!(worst <= 1e-5, "{what}: relative difference {worst}");
        if must_change.contains(&what) {
            assert_ne!(stale.rollout_costs(), a, "{what} changes the costs");
        }
    };
    solve_and_compare(&mut cpu, &mut wgpu, "as built");
    for (what, change) in changes {
        cpu.update_part(cpu_part, |p| change(p)).unwrap();
        wgpu.update_part(gpu_part, |p| change(p)).unwrap();
        solve_and_compare(&mut cpu, &mut wgpu, what);
    }
}

/// A weight change keeps the cells on the device; a new map replaces them.
#[test]
fn costmap_costs_agree_and_follow_a_new_map_through_its_handle() {
    device_part_follows_its_handle(
        costmap(),
        &[
            ("new weight", &|m: &mut mppi_costs::Costmap| m.weight = 80.0),
            ("door closed", &|m: &mut mppi_costs::Costmap| {
                m.set_grid(costmap_grid(false))
            }),
        ],
        &["door closed"],
    );
}

/// The navigation function's route is the costmap's lookup of new cells: a new weight, a goal
/// moved and a door closed through its handle.
#[test]
fn navigation_costs_agree_and_follow_a_new_goal_through_its_handle() {
    use mppi_costs::NavigationFunction;
    let nav = NavigationFunction::new(costmap_grid(true), [3.0, 0.5], 0.15, 20.0).unwrap();
    device_part_follows_its_handle(
        nav,
        &[
            ("new weight", &|n: &mut NavigationFunction| n.weight = 35.0),
            ("goal moved", &|n: &mut NavigationFunction| n.set_goal([0.5, 1.0])),
            ("door closed", &|n: &mut NavigationFunction| {
                n.set_grid(costmap_grid(false))
            }),
        ],
        &["goal moved", "door closed"],
    );
}

#[test]
fn costmap_navigation_agrees_with_serial() {
    let Some(gpu) = gpu() else { return };
    let problem = || {
        Problem::new(Unicycle).with_cost(costmap()).with_cost(GoalDistance {
            goal: [2.5, 1.5],
            weight: 100.0,
        })
    };
    let config = MppiConfig {
        samples: 256,
        ..MppiConfig::for_bounds(&[0.0, -1.5], &[1.0, 1.5])
    };
    compare(&gpu, "costmap", config, problem, &[0.0, 0.0, 0.0], 4);
}

/// `sum_t table[t] * x_0^2`, the per-point table in device data and a scale in the data.
#[derive(Clone)]
struct PointTable {
    table: mppi::DeviceData,
    scale: f32,
}

impl mppi::Cost for PointTable {
    fn name(&self) -> &str {
        "point table"
    }

    fn running(&self, point: usize, state: &mppi::Batch<'_>, _control: &mppi::Batch<'_>, acc: &mut [f32]) {
        let w = self.scale * self.table.words()[point];
        for (a, &x) in acc.iter_mut().zip(state.column(0)) {
            *a += w * (x * x);
        }
    }

    fn gpu(&self) -> Option<&dyn GpuForm> {
        Some(self)
    }
}

impl GpuForm for PointTable {
    fn code(&self) -> WgslCode {
        mppi::WgslCode::new(
            "point_table",
            "
fn point_table_initial(base: u32) -> f32 { return 0.0f; }
fn point_table_running(base: u32, point: u32, x: State, u: Control, acc: f32) -> f32 {
    let w = mppi_f32(base) * device_data[mppi_device_base + point];
    return acc + w * (x[0] * x[0]);
}
fn point_table_terminal(base: u32, x: State, acc: f32) -> f32 { return acc; }
fn point_table_finish(base: u32, acc: f32) -> f32 { return acc; }
",
        )
    }

    fn write_data(&self, data: &mut WgslData) {
        data.push(self.scale);
    }

    fn device_data(&self) -> Option<&DeviceData> {
        Some(&self.table)
    }
}

fn ramp(horizon: usize, slope: f32) -> mppi::DeviceData {
    mppi::DeviceData::new((0..horizon).map(|t| 1.0 + slope * t as f32).collect())
}

#[test]
fn device_data_is_uploaded_once_and_again_only_when_it_changes() {
    let Some(gpu) = gpu() else { return };
    let config = MppiConfig {
        samples: 256,
        ..MppiConfig::for_bounds(&[-1.0; 2], &[1.0; 2])
    };
    let horizon = config.horizon;
    // Beside the navigation terms, so other parts' data and the model's surround the table's.
    let problem = move || {
        let table = PointTable {
            table: ramp(horizon, 0.1),
            scale: 3.0,
        };
        double_integrator().with_cost(table)
    };
    let case = Case::new("point table", config.clone(), problem, &[0.5, 0.0, 0.2, 0.0]);
    agrees_with_serial(WgpuBackend::new(&gpu), &case, Tolerance::GPU);

    let mut problem = double_integrator();
    let table = problem.add_cost(PointTable {
        table: ramp(horizon, 0.1),
        scale: 3.0,
    });
    let mut controller = Controller::new(config, problem, WgpuBackend::new(&gpu)).unwrap();
    let solve = |c: &mut Controller<WgpuBackend>| {
        c.solve(&SolveContext::new(0.0, &[0.5, 0.0, 0.2, 0.0])).unwrap();
        c.backend().device_data_uploads()
    };
    assert_eq!([solve(&mut controller), solve(&mut controller)], [1, 1]);
    controller.update_part(table, |t| t.scale = 0.5).unwrap();
    assert_eq!(
        solve(&mut controller),
        1,
        "a scale change keeps the table on the device"
    );
    controller
        .update_part(table, |t| t.table = ramp(horizon, -0.02))
        .unwrap();
    assert_eq!([solve(&mut controller), solve(&mut controller)], [2, 2]);
}
