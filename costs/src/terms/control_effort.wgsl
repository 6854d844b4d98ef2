// WGSL twin of ControlEffort: data = the weights (NU f32).
fn control_effort_initial(base: u32) -> f32 {
    return 0.0f;
}

fn control_effort_running(base: u32, point: u32, x: State, u: Control, acc: f32) -> f32 {
    var a = acc;
    var v = u;
    for (var j = 0u; j < NU; j++) {
        a += mppi_f32(base + j) * v[j] * v[j];
    }
    return a;
}

fn control_effort_terminal(base: u32, x: State, acc: f32) -> f32 {
    return acc;
}

fn control_effort_finish(base: u32, acc: f32) -> f32 {
    return acc;
}
