//! The specs of `kinds_unlinked.rs` read once the program calls `mppi_costs::link()` and
//! `mppi_dynamics::link()` (its only references to those crates), and the core's lists of
//! built-in kinds are the crates' registries.

use mppi::problem::{BUILT_IN_COST_KINDS, BUILT_IN_DYNAMICS_KINDS};
use mppi::{CostSpec, DynamicsSpec, ProblemSpec};

#[test]
fn with_the_link_calls_the_built_in_kinds_read() {
    mppi_costs::link();
    mppi_dynamics::link();
    let text = "dynamics = { kind = \"cart_pole\" }\n\
                costs = [{ kind = \"state_tracking\", reference = [[0, 0, 0, 0]], weights = [1, 1, 1, 1] }]";
    let problem = toml::from_str::<ProblemSpec>(text).unwrap().build().unwrap();
    assert_eq!(problem.cost_names().collect::<Vec<_>>(), ["state_tracking"]);
    // A misspelt kind keeps the parser's message, which lists the registered kinds.
    let err = toml::from_str::<ProblemSpec>(&text.replace("state_tracking", "state_trackin")).unwrap_err();
    assert!(
        err.to_string()
            .contains("unknown variant `state_trackin`, expected one of"),
        "{err}"
    );
}

/// The kinds a registry holds, as its unknown-variant error lists them.
fn registered(err: impl std::fmt::Display) -> Vec<String> {
    let err = err.to_string();
    let (_, list) = err.split_once("expected one of ").unwrap_or_else(|| panic!("{err}"));
    let mut kinds: Vec<String> = list.split('`').skip(1).step_by(2).map(str::to_owned).collect();
    kinds.sort();
    kinds
}

#[test]
fn the_core_lists_every_built_in_kind_and_no_other() {
    let unknown = r#"{"kind": "no such kind"}"#;
    let costs = serde_json::from_str::<Box<dyn CostSpec>>(unknown).unwrap_err();
    let dynamics = serde_json::from_str::<Box<dyn DynamicsSpec>>(unknown).unwrap_err();
    let sorted = |list: &[&str]| {
        let mut list: Vec<String> = list.iter().map(|s| s.to_string()).collect();
        list.sort();
        list
    };
    assert_eq!(registered(costs), sorted(BUILT_IN_COST_KINDS));
    assert_eq!(registered(dynamics), sorted(BUILT_IN_DYNAMICS_KINDS));
}
