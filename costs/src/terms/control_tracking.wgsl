// WGSL twin of ControlTracking: data = the weights (NU f32), then the targets (NU f32).
fn control_tracking_initial(base: u32) -> f32 {
    return 0.0f;
}

fn control_tracking_running(base: u32, point: u32, x: State, u: Control, acc: f32) -> f32 {
    var a = acc;
    var v = u;
    for (var j = 0u; j < NU; j++) {
        let e = v[j] - mppi_f32(base + NU + j);
        a += mppi_f32(base + j) * e * e;
    }
    return a;
}

fn control_tracking_terminal(base: u32, x: State, acc: f32) -> f32 {
    return acc;
}

fn control_tracking_finish(base: u32, acc: f32) -> f32 {
    return acc;
}
