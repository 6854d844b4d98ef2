// WGSL twin of AgentClearance: data = [count, radius^2, weight, then (x, y) per obstacle].
fn agent_clearance_initial(base: u32) -> f32 {
    return 0.0f;
}

fn agent_clearance_running(base: u32, point: u32, x: State, u: Control, acc: f32) -> f32 {
    let count = u32(data[base]);
    let r2 = data[base + 1u];
    var a = acc;
    for (var i = 0u; i < count; i++) {
        let dx = x[0] - data[base + 3u + 2u * i];
        let dy = x[1] - data[base + 4u + 2u * i];
        a += max(r2 - (dx * dx + dy * dy), 0.0f);
    }
    return a;
}

fn agent_clearance_terminal(base: u32, x: State, acc: f32) -> f32 {
    return acc;
}

fn agent_clearance_finish(base: u32, acc: f32) -> f32 {
    return acc * data[base + 2u];
}
