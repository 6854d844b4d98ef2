// WGSL twin of TerminalGoal: data = [goal x, goal y, weight].
fn terminal_goal_initial(base: u32) -> f32 {
    return 0.0f;
}

fn terminal_goal_running(base: u32, point: u32, x: State, u: Control, acc: f32) -> f32 {
    return acc;
}

fn terminal_goal_terminal(base: u32, x: State, acc: f32) -> f32 {
    let dx = x[0] - data[base];
    let dy = x[1] - data[base + 1u];
    return acc + data[base + 2u] * (dx * dx + dy * dy);
}

fn terminal_goal_finish(base: u32, acc: f32) -> f32 {
    return acc;
}
