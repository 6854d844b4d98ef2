//! A loader that links neither mppi-costs nor mppi-dynamics (this file never names them): a
//! built-in kind in a `ProblemSpec` is an error naming the crate and the line to add.
//! `kinds_linked.rs` reads the same specs with the line added.

use mppi::{ConfigError, Dynamics, DynamicsSpec, FnDynamics, ProblemSpec};
use serde::{Deserialize, Serialize};

/// A dynamics kind of this test's own, so that a spec gets past its dynamics.
#[derive(Debug, Serialize, Deserialize)]
struct Line {}

#[typetag::serde(name = "test_line")]
impl DynamicsSpec for Line {
    fn build(&self) -> Result<Box<dyn Dynamics>, ConfigError> {
        Ok(Box::new(FnDynamics::new(
            "line",
            4,
            1,
            |x: &mut [f32], u: &[f32], dt| x[0] += u[0] * dt,
        )?))
    }
}

fn read_error(text: &str) -> String {
    toml::from_str::<ProblemSpec>(text).unwrap_err().to_string()
}

const TRACKING: &str = "[{ kind = \"state_tracking\", reference = [[0, 0, 0, 0]], weights = [1, 1, 1, 1] }]";

#[test]
fn a_built_in_cost_kind_names_its_crate_and_the_line_to_add() {
    let err = read_error(&format!("dynamics = {{ kind = \"test_line\" }}\ncosts = {TRACKING}"));
    assert!(
        err.contains("unknown cost kind `state_tracking`: it is built into mppi_costs")
            && err.contains("add `mppi_costs::link();`"),
        "{err}"
    );
    // The same from JSON, and for a term after a good one.
    let json = r#"{"dynamics": {"kind": "test_line"}, "costs": [{"kind": "pgif"}]}"#;
    let err = serde_json::from_str::<ProblemSpec>(json).unwrap_err().to_string();
    assert!(
        err.contains("unknown cost kind `pgif`") && err.contains("mppi_costs::link();"),
        "{err}"
    );
}

#[test]
fn a_built_in_dynamics_kind_names_its_crate_and_the_line_to_add() {
    let err = read_error("dynamics = { kind = \"cart_pole\" }\ncosts = []");
    assert!(
        err.contains("unknown dynamics kind `cart_pole`: it is built into mppi_dynamics")
            && err.contains("add `mppi_dynamics::link();`"),
        "{err}"
    );
}

/// No cost kind at all is registered here: an unknown one names the built-in crate and one's own.
#[test]
fn an_unknown_kind_where_none_is_registered_names_both_places() {
    let err = read_error("dynamics = { kind = \"test_line\" }\ncosts = [{ kind = \"my_cost\" }]");
    assert!(
        err.contains("unknown cost kind `my_cost`: this binary registers no cost kinds")
            && err.contains("mppi_costs::link();")
            && err.contains("your own"),
        "{err}"
    );
    // A misspelt dynamics kind among registered ones keeps the parser's list.
    let err = read_error("dynamics = { kind = \"test_lin\" }\ncosts = []");
    assert!(
        err.contains("unknown variant `test_lin`, expected `test_line`"),
        "{err}"
    );
}
