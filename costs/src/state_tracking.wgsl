// WGSL twin of StateTracking: data = a StateTrackingHeader, running weights (NX f32),
// terminal weights (NX f32, zeros for none), then the reference rows (NX f32 each).
fn state_tracking_initial(base: u32) -> f32 {
    return 0.0f;
}

fn state_tracking_squares(base: u32, weights: u32, row: u32, x: State, acc: f32) -> f32 {
    var a = acc;
    var s = x;
    let r = base + StateTrackingHeader_WORDS + 2u * NX + row * NX;
    for (var i = 0u; i < NX; i++) {
        let e = s[i] - mppi_f32(r + i);
        a += mppi_f32(weights + i) * e * e;
    }
    return a;
}

fn state_tracking_running(base: u32, point: u32, x: State, u: Control, acc: f32) -> f32 {
    let row = min(point, StateTrackingHeader_load(base).rows - 1u);
    return state_tracking_squares(base, base + StateTrackingHeader_WORDS, row, x, acc);
}

fn state_tracking_terminal(base: u32, x: State, acc: f32) -> f32 {
    let last = StateTrackingHeader_load(base).rows - 1u;
    return state_tracking_squares(base, base + StateTrackingHeader_WORDS + NX, last, x, acc);
}

fn state_tracking_finish(base: u32, acc: f32) -> f32 {
    return acc;
}
