// WGSL twin of AgentClearance: data = an AgentClearanceHeader, then (x, y) per obstacle (f32).
fn agent_clearance_initial(base: u32) -> f32 {
    return 0.0f;
}

fn agent_clearance_running(base: u32, point: u32, x: State, u: Control, acc: f32) -> f32 {
    let header = AgentClearanceHeader_load(base);
    let r2 = header.radius_squared;
    let at = base + AgentClearanceHeader_WORDS;
    var a = acc;
    for (var i = 0u; i < header.count; i++) {
        let dx = x[0] - mppi_f32(at + 2u * i);
        let dy = x[1] - mppi_f32(at + 2u * i + 1u);
        a += max(r2 - (dx * dx + dy * dy), 0.0f);
    }
    return a;
}

fn agent_clearance_terminal(base: u32, x: State, acc: f32) -> f32 {
    return acc;
}

fn agent_clearance_finish(base: u32, acc: f32) -> f32 {
    return acc * AgentClearanceHeader_load(base).weight;
}
