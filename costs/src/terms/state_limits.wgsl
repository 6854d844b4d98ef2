// WGSL twin of StateLimits: data = a StateLimitsHeader, then min (NX f32), then max (NX f32).
fn state_limits_initial(base: u32) -> f32 {
    return 0.0f;
}

fn state_limits_running(base: u32, point: u32, x: State, u: Control, acc: f32) -> f32 {
    var a = acc;
    var s = x;
    let min_at = base + StateLimitsHeader_WORDS;
    for (var i = 0u; i < NX; i++) {
        let over = max(s[i] - mppi_f32(min_at + NX + i), 0.0f);
        let under = max(mppi_f32(min_at + i) - s[i], 0.0f);
        a += over * over + under * under;
    }
    return a;
}

fn state_limits_terminal(base: u32, x: State, acc: f32) -> f32 {
    return acc;
}

fn state_limits_finish(base: u32, acc: f32) -> f32 {
    return acc * StateLimitsHeader_load(base).weight;
}
