// WGSL twin of StateTracking: data = a StateTrackingHeader, running weights (NX f32),
// terminal weights (NX f32, zeros for none), angle flags (NX f32, 1 for a wrapped component),
// then the reference rows (NX f32 each).
fn state_tracking_initial(base: u32) -> f32 {
    return 0.0f;
}

// wrap_angle's twin: the same literals for a turn and its reciprocal.
fn state_tracking_wrap(e: f32) -> f32 {
    return e - 6.2831855f * floor(e * 0.15915494f + 0.5f);
}

fn state_tracking_squares(base: u32, weights: u32, row: u32, x: State, acc: f32) -> f32 {
    var a = acc;
    var s = x;
    let angles = base + StateTrackingHeader_WORDS + 2u * NX;
    let r = angles + NX + row * NX;
    for (var i = 0u; i < NX; i++) {
        var e = s[i] - mppi_f32(r + i);
        if mppi_f32(angles + i) != 0.0f {
            e = state_tracking_wrap(e);
        }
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
