// WGSL twin of KinematicBicycle::step, reading a KinematicBicycleData.
fn kinematic_bicycle_step(base: u32, x: State, u: Control, dt: f32) -> State {
    var next = x;
    next[3] = x[3] + u[0] * dt;
    let steer = mppi_sincos(u[1]);
    next[2] = x[2] + next[3] * (steer.x / steer.y) * KinematicBicycleData_load(base).inv_wheelbase * dt;
    let sc = mppi_sincos(next[2]);
    next[0] = x[0] + next[3] * sc.y * dt;
    next[1] = x[1] + next[3] * sc.x * dt;
    return next;
}
