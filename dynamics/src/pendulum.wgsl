// WGSL twin of Pendulum::step, reading a PendulumData.
fn pendulum_step(base: u32, x: State, u: Control, dt: f32) -> State {
    let p = PendulumData_load(base);
    var next = x;
    let sc = mppi_sincos(x[0]);
    next[1] = x[1] + (p.gravity_over_length * sc.x + (u[0] - p.damping * x[1]) * p.inv_inertia) * dt;
    next[0] = x[0] + next[1] * dt;
    return next;
}
