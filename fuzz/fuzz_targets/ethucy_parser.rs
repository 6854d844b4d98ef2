//! An ETH/UCY annotation file: parse, then the protocol's windows and the replay scenarios
//! built from it. Any input may be an error; none may panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use mppi_ethucy::eval::{self, Protocol};
use mppi_ethucy::scenarios::{ScenarioKind, ScenarioPlan, SceneGeometry, scenarios};
use mppi_predictors::ConstantVelocity;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(dataset) = mppi_ethucy::parse(text, "fuzz", 0.4) else {
        return;
    };
    let protocol = Protocol::default();
    let windows = eval::windows(&dataset, &protocol);
    if let Ok(score) = eval::evaluate(&dataset, &windows, &protocol, &ConstantVelocity::default()) {
        assert!(score.ade.is_none_or(f64::is_finite), "{score:?}");
    }
    let Some(geometry) = SceneGeometry::estimate(&dataset) else {
        return;
    };
    let plan = ScenarioPlan {
        windows: 2,
        ..ScenarioPlan::default()
    };
    for kind in [ScenarioKind::Crossing, ScenarioKind::Along] {
        if let Ok(set) = scenarios(&dataset, &geometry, kind, &plan) {
            assert!(
                set.scenarios
                    .iter()
                    .all(|s| s.distance() >= mppi_ethucy::scenarios::MIN_DISTANCE)
            );
        }
    }
});
