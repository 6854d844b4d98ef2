// WGSL twin of GoalDistance: data = a GoalDistance record, then the accumulator start (+inf).
fn goal_distance_initial(base: u32) -> f32 {
    return mppi_f32(base + GoalDistance_WORDS);
}

fn goal_distance_running(base: u32, point: u32, x: State, u: Control, acc: f32) -> f32 {
    let goal = GoalDistance_load(base).goal;
    let dx = x[0] - goal[0];
    let dy = x[1] - goal[1];
    return min(acc, sqrt(dx * dx + dy * dy));
}

fn goal_distance_terminal(base: u32, x: State, acc: f32) -> f32 {
    return acc;
}

fn goal_distance_finish(base: u32, acc: f32) -> f32 {
    return acc * GoalDistance_load(base).weight;
}
