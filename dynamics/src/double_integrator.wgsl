// WGSL twin of DoubleIntegrator::step: velocity first, then position with the new velocity.
fn double_integrator_step(base: u32, x: State, u: Control, dt: f32) -> State {
    var next = x;
    next[2] = x[2] + u[0] * dt;
    next[3] = x[3] + u[1] * dt;
    next[0] = x[0] + next[2] * dt;
    next[1] = x[1] + next[3] * dt;
    return next;
}
