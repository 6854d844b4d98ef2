//! Every built-in model steps a batch of rollouts bit for bit as its lane-form copy
//! (`mppi_benches::models`) does, in lanes and one rollout at a time in `f32`.

use mppi::{Batch, BatchMut, Dynamics, Real, RealDynamics};
use mppi_benches::models::{LaneBicycle, LaneCartPole, LaneDoubleIntegrator, LanePendulum, LaneUnicycle, model_pairs};
use mppi_dynamics::{CartPole, Pendulum};

/// Rollouts per batch: two whole groups of lanes and a remainder.
const N: usize = 2 * mppi::math::LANES + 5;
/// Steps per check.
const STEPS: usize = 40;
const DT: f32 = 0.05;

/// Uniform values in `[-scale, scale)` from a fixed SplitMix64 stream.
struct Uniform(u64);

impl Uniform {
    fn next(&mut self, scale: f32) -> f32 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        ((z >> 40) as f32 / (1u64 << 24) as f32 * 2.0 - 1.0) * scale
    }
}

/// Random states (component-major, `N` rollouts) and `STEPS` control batches for `model`.
fn random_inputs(model: &dyn Dynamics, seed: u64) -> (Vec<f32>, Vec<Vec<f32>>) {
    let mut rng = Uniform(seed);
    let state = (0..model.state_dim() * N).map(|_| rng.next(3.0)).collect();
    let controls = (0..STEPS)
        .map(|_| (0..model.control_dim() * N).map(|_| rng.next(1.2)).collect())
        .collect();
    (state, controls)
}

fn run_batched(model: &dyn Dynamics, mut state: Vec<f32>, controls: &[Vec<f32>]) -> Vec<f32> {
    for u in controls {
        model.step(&mut BatchMut::new(&mut state, N), &Batch::new(u, N), DT);
    }
    state
}

/// The copy's `f32` form, one rollout at a time: the scalar formula.
fn run_scalar<M: RealDynamics>(model: &M, state: &[f32], controls: &[Vec<f32>]) -> Vec<f32> {
    let (nx, nu) = (model.state_dim(), model.control_dim());
    let mut out = state.to_vec();
    for k in 0..N {
        let mut x: Vec<f32> = (0..nx).map(|i| state[i * N + k]).collect();
        for u in controls {
            let u: Vec<f32> = (0..nu).map(|j| u[j * N + k]).collect();
            model.step::<f32>(&mut x, &u, DT);
        }
        for (i, v) in x.iter().enumerate() {
            out[i * N + k] = *v;
        }
    }
    out
}

fn bits(values: &[f32]) -> Vec<u32> {
    values.iter().map(|v| v.to_bits()).collect()
}

#[test]
fn built_in_models_match_their_lane_form_copies_bit_for_bit() {
    for pair in model_pairs() {
        for seed in 0..4 {
            let (state, controls) = random_inputs(pair.built_in.as_ref(), seed);
            let ours = run_batched(pair.built_in.as_ref(), state.clone(), &controls);
            let lanes = run_batched(pair.lane.as_ref(), state, &controls);
            assert!(ours.iter().all(|v| v.is_finite()), "{}: {ours:?}", pair.name);
            assert_eq!(bits(&ours), bits(&lanes), "{} seed {seed}", pair.name);
        }
    }
}

fn check_scalar<M: RealDynamics>(built_in: &dyn Dynamics, copy: &M) {
    for seed in 10..14 {
        let (state, controls) = random_inputs(built_in, seed);
        let scalar = run_scalar(copy, &state, &controls);
        let ours = run_batched(built_in, state, &controls);
        assert_eq!(bits(&ours), bits(&scalar), "{} seed {seed}", built_in.name());
    }
}

#[test]
fn built_in_models_match_the_scalar_formula_bit_for_bit() {
    let bicycle = mppi_dynamics::KinematicBicycle::new(2.5).unwrap();
    check_scalar(&mppi_dynamics::Unicycle, &LaneUnicycle);
    check_scalar(
        &bicycle,
        &LaneBicycle {
            inv_wheelbase: 1.0 / 2.5,
        },
    );
    check_scalar(&mppi_dynamics::DoubleIntegrator, &LaneDoubleIntegrator);
    let p = Pendulum {
        damping: 0.3,
        ..Pendulum::default()
    };
    let lane_pendulum = LanePendulum {
        gravity_over_length: p.gravity / p.length,
        inv_inertia: 1.0 / (p.mass * p.length * p.length),
        damping: p.damping,
    };
    check_scalar(&p, &lane_pendulum);
    for substeps in [1, 5] {
        let cart = CartPole {
            substeps,
            pole_mass: 0.3,
            ..CartPole::default()
        };
        check_scalar(&cart, &LaneCartPole(cart));
    }
}

/// The scalar check above is not vacuous: a copy that differs in one rounding fails it.
#[test]
fn a_copy_off_by_one_rounding_is_caught() {
    struct Reassociated;
    impl RealDynamics for Reassociated {
        fn name(&self) -> &str {
            "reassociated"
        }
        fn state_dim(&self) -> usize {
            3
        }
        fn control_dim(&self) -> usize {
            2
        }
        fn step<R: Real>(&self, x: &mut [R], u: &[R], dt: R) {
            x[2] += u[1] * dt;
            let (s, c) = x[2].sin_cos();
            x[0] += u[0] * (c * dt);
            x[1] += u[0] * s * dt;
        }
    }
    let (state, controls) = random_inputs(&mppi_dynamics::Unicycle, 3);
    let scalar = run_scalar(&Reassociated, &state, &controls);
    let ours = run_batched(&mppi_dynamics::Unicycle, state, &controls);
    assert_ne!(bits(&ours), bits(&scalar));
}
