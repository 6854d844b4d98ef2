// WGSL twin of Unicycle::step: heading first, then position along the new heading.
fn unicycle_step(base: u32, x: State, u: Control, dt: f32) -> State {
    var next = x;
    next[2] = x[2] + u[1] * dt;
    let sc = mppi_sincos(next[2]);
    next[0] = x[0] + u[0] * sc.y * dt;
    next[1] = x[1] + u[0] * sc.x * dt;
    return next;
}
