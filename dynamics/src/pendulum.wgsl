// WGSL twin of Pendulum::step: data = [g / l, 1 / (m l^2), damping].
fn pendulum_step(base: u32, x: State, u: Control, dt: f32) -> State {
    var next = x;
    let sc = mppi_sincos(x[0]);
    next[1] = x[1] + (data[base] * sc.x + (u[0] - data[base + 2u] * x[1]) * data[base + 1u]) * dt;
    next[0] = x[0] + next[1] * dt;
    return next;
}
