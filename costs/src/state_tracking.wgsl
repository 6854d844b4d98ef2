// WGSL twin of StateTracking: data = [rows, running weights (NX), terminal weights (NX, zeros
// for none), then the reference rows (NX each)].
fn state_tracking_initial(base: u32) -> f32 {
    return 0.0f;
}

fn state_tracking_squares(base: u32, weights: u32, row: u32, x: State, acc: f32) -> f32 {
    var a = acc;
    var s = x;
    let r = base + 1u + 2u * NX + row * NX;
    for (var i = 0u; i < NX; i++) {
        let e = s[i] - data[r + i];
        a += data[weights + i] * e * e;
    }
    return a;
}

fn state_tracking_running(base: u32, point: u32, x: State, u: Control, acc: f32) -> f32 {
    let row = min(point, u32(data[base]) - 1u);
    return state_tracking_squares(base, base + 1u, row, x, acc);
}

fn state_tracking_terminal(base: u32, x: State, acc: f32) -> f32 {
    return state_tracking_squares(base, base + 1u + NX, u32(data[base]) - 1u, x, acc);
}

fn state_tracking_finish(base: u32, acc: f32) -> f32 {
    return acc;
}
