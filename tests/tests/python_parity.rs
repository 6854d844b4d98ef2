//! The Python package's expected commands: a closed loop of the controller in
//! `python/tests/data/parity.toml` among one walking pedestrian, whose states, times and
//! command bits are in `parity_commands.json` beside it. `python/tests/test_parity.py` feeds
//! the same states and times to the Python controller and asserts the same bits. This test
//! fails when the committed file no longer matches the Rust API; `MPPI_BLESS=1` rewrites it.

use mppi::step_single;
use mppi::{AgentPredictions, AgentState, Controller, MppiConfig, ProblemSpec, SerialBackend, SolveContext};
use serde::{Deserialize, Serialize};

use mppi_costs as _;
use mppi_dynamics as _;

const STEPS: usize = 12;
const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../python/tests/data/");

#[derive(Deserialize)]
struct File {
    mppi: MppiConfig,
    problem: ProblemSpec,
}

/// Everything as `f32::to_bits`, so the comparison is exact.
#[derive(Debug, PartialEq, Serialize, Deserialize)]
struct Expected {
    agents: Vec<[u32; 4]>,
    times: Vec<u32>,
    states: Vec<Vec<u32>>,
    commands: Vec<Vec<u32>>,
}

fn bits(v: &[f32]) -> Vec<u32> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// The pedestrian's constant-velocity predictions, as the Python package makes them when a
/// solve gets current states only.
fn constant_velocity(ctrl: &Controller, now: f32, agent: AgentState) -> AgentPredictions {
    let times: Vec<f32> = ctrl.prediction_times(now).collect();
    AgentPredictions::from_fn(&times, &[agent], |_, t| {
        let dt = times[t] - now;
        AgentState::new(
            agent.position[0] + agent.velocity[0] * dt,
            agent.position[1] + agent.velocity[1] * dt,
            agent.velocity[0],
            agent.velocity[1],
        )
    })
}

fn closed_loop() -> Expected {
    let text = std::fs::read_to_string(format!("{DATA}parity.toml")).unwrap();
    let file: File = toml::from_str(&text).unwrap();
    let dt = file.mppi.dt;
    let model = file.problem.dynamics.build().unwrap();
    let mut ctrl = Controller::new(file.mppi, file.problem.build().unwrap(), SerialBackend::default()).unwrap();
    let agent = AgentState::new(2.0, 0.6, 0.0, -0.3);
    let mut x = vec![0.0f32; 3];
    let mut out = Expected {
        agents: vec![[2.0f32, 0.6, 0.0, -0.3].map(f32::to_bits)],
        times: Vec::new(),
        states: Vec::new(),
        commands: Vec::new(),
    };
    for i in 0..STEPS {
        let now = i as f32 * dt;
        let agents = constant_velocity(&ctrl, now, agent);
        let u = ctrl
            .solve(&SolveContext::new(now, &x).with_agents(&agents))
            .unwrap()
            .command()
            .to_vec();
        out.times.push(now.to_bits());
        out.states.push(bits(&x));
        out.commands.push(bits(&u));
        step_single(model.as_ref(), &mut x, &u, dt);
    }
    out
}

#[test]
fn python_fixture_matches_the_rust_api() {
    let path = format!("{DATA}parity_commands.json");
    let expected = closed_loop();
    if std::env::var_os("MPPI_BLESS").is_some() {
        std::fs::write(&path, serde_json::to_string(&expected).unwrap() + "\n").unwrap();
    }
    let committed: Expected = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    assert_eq!(committed, expected, "rerun with MPPI_BLESS=1 to rewrite {path}");
}
