// WGSL twin of ControlRate: data = the weights (NU f32); the change is against the step before's
// controls, which the rollout kernel keeps in mppi_previous_control.
fn control_rate_initial(base: u32) -> f32 {
    return 0.0f;
}

fn control_rate_running(base: u32, point: u32, x: State, u: Control, acc: f32) -> f32 {
    var a = acc;
    var now = u;
    for (var j = 0u; j < NU; j++) {
        let du = now[j] - mppi_previous_control[j];
        a += mppi_f32(base + j) * du * du;
    }
    return a;
}

fn control_rate_terminal(base: u32, x: State, acc: f32) -> f32 {
    return acc;
}

fn control_rate_finish(base: u32, acc: f32) -> f32 {
    return acc;
}
