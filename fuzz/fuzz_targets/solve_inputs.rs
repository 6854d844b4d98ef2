//! The paper's problem solved from arbitrary inputs, finite and not: state, time, agent
//! positions and velocities, read as f32 from the bytes. A solve either fails with a typed
//! error or gives a finite command, trajectory and nominal.
#![no_main]

use libfuzzer_sys::fuzz_target;
use mppi::{AgentPredictions, AgentState, Controller, MppiConfig, Problem, SerialBackend, SolveContext};
use mppi_costs::{AgentClearanceConfig, GoalDistance, PgifConfig, TerminalGoal};
use mppi_dynamics::Unicycle;

fn controller() -> Controller {
    let goal = [14.0, 0.0];
    let problem = Problem::new(Unicycle)
        .with_cost(GoalDistance { goal, weight: 1000.0 })
        .with_cost(TerminalGoal { goal, weight: 1000.0 })
        .with_cost(AgentClearanceConfig::paper().build().unwrap())
        .with_cost(PgifConfig::paper().build().unwrap());
    let config = MppiConfig {
        samples: 32,
        horizon: 8,
        ..MppiConfig::paper()
    };
    Controller::new(config, problem, SerialBackend::default()).unwrap()
}

fuzz_target!(|data: &[u8]| {
    let mut values = data
        .chunks_exact(4)
        .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]));
    let mut next = || values.next().unwrap_or(0.0);
    let state = [next(), next(), next()];
    let time = next();
    let mut ctrl = controller();
    let times: Vec<f32> = ctrl.prediction_times(time).collect();
    let agents: Vec<AgentState> = (0..3)
        .map(|_| AgentState::new(next(), next(), next(), next()))
        .collect();
    let predictions = AgentPredictions::from_fn(&times, &agents, |i, t| {
        let a = agents[i];
        let dt = times[t] - time;
        AgentState::new(
            a.position[0] + a.velocity[0] * dt,
            a.position[1] + a.velocity[1] * dt,
            a.velocity[0],
            a.velocity[1],
        )
    });
    let nominal = ctrl.nominal().to_vec();
    match ctrl.solve(&SolveContext::new(time, &state).with_agents(&predictions)) {
        Ok(report) => {
            assert!(report.optimal.iter().chain(&report.trajectory).all(|v| v.is_finite()));
            assert!(report.nominal_cost.is_finite());
        }
        Err(_) => assert_eq!(ctrl.nominal(), nominal),
    }
});
