// WGSL twin of StateLimits: data = [weight, min (NX), max (NX)].
fn state_limits_initial(base: u32) -> f32 {
    return 0.0f;
}

fn state_limits_running(base: u32, point: u32, x: State, u: Control, acc: f32) -> f32 {
    var a = acc;
    var s = x;
    for (var i = 0u; i < NX; i++) {
        let over = max(s[i] - data[base + 1u + NX + i], 0.0f);
        let under = max(data[base + 1u + i] - s[i], 0.0f);
        a += over * over + under * under;
    }
    return a;
}

fn state_limits_terminal(base: u32, x: State, acc: f32) -> f32 {
    return acc;
}

fn state_limits_finish(base: u32, acc: f32) -> f32 {
    return acc * data[base];
}
