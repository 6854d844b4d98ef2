// WGSL twin of GoalDistance: data = [goal x, goal y, weight, +inf (the initial minimum)].
fn goal_distance_initial(base: u32) -> f32 {
    return data[base + 3u];
}

fn goal_distance_running(base: u32, point: u32, x: State, u: Control, acc: f32) -> f32 {
    let dx = x[0] - data[base];
    let dy = x[1] - data[base + 1u];
    return min(acc, sqrt(dx * dx + dy * dy));
}

fn goal_distance_terminal(base: u32, x: State, acc: f32) -> f32 {
    return acc;
}

fn goal_distance_finish(base: u32, acc: f32) -> f32 {
    return acc * data[base + 2u];
}
