// WGSL twin of TerminalGoal: data = a TerminalGoal.
fn terminal_goal_initial(base: u32) -> f32 {
    return 0.0f;
}

fn terminal_goal_running(base: u32, point: u32, x: State, u: Control, acc: f32) -> f32 {
    return acc;
}

fn terminal_goal_terminal(base: u32, x: State, acc: f32) -> f32 {
    let p = TerminalGoal_load(base);
    let dx = x[0] - p.goal[0];
    let dy = x[1] - p.goal[1];
    return acc + p.weight * (dx * dx + dy * dy);
}

fn terminal_goal_finish(base: u32, acc: f32) -> f32 {
    return acc;
}
