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

/// Asserts that `err` names `kind` as a built-in `part` kind of `krate` and the line to add.
fn assert_names_the_crate(err: &str, part: &str, kind: &str, krate: &str) {
    let cause = format!("unknown {part} kind `{kind}`: it is built into {krate}");
    assert!(
        err.contains(&cause) && err.contains(&format!("add `{krate}::link();`")),
        "{err}"
    );
}

#[test]
fn a_built_in_cost_kind_names_its_crate_and_the_line_to_add() {
    let err = read_error(&format!("dynamics = {{ kind = \"test_line\" }}\ncosts = {TRACKING}"));
    assert_names_the_crate(&err, "cost", "state_tracking", "mppi_costs");
    // The same from JSON.
    let json = r#"{"dynamics": {"kind": "test_line"}, "costs": [{"kind": "pgif"}]}"#;
    let err = serde_json::from_str::<ProblemSpec>(json).unwrap_err().to_string();
    assert_names_the_crate(&err, "cost", "pgif", "mppi_costs");
}

#[test]
fn a_built_in_dynamics_kind_names_its_crate_and_the_line_to_add() {
    let err = read_error("dynamics = { kind = \"cart_pole\" }\ncosts = []");
    assert_names_the_crate(&err, "dynamics", "cart_pole", "mppi_dynamics");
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
