// WGSL twin of CartPole::step, reading a CartPoleData.
fn cart_pole_step(base: u32, x: State, u: Control, dt: f32) -> State {
    let p = CartPoleData_load(base);
    let total = p.total_mass;
    let m = p.pole_mass;
    let l = p.half_length;
    let g = p.gravity;
    let substeps = p.substeps;
    let h = dt / f32(substeps);
    var s = x;
    for (var i = 0u; i < substeps; i++) {
        let sc = mppi_sincos(s[2]);
        let push = (u[0] + m * l * s[3] * s[3] * sc.x) / total;
        let alpha = (g * sc.x - sc.y * push) / (l * (4.0f / 3.0f - m * sc.y * sc.y / total));
        let accel = push - m * l * alpha * sc.y / total;
        s[1] += accel * h;
        s[0] += s[1] * h;
        s[3] += alpha * h;
        s[2] += s[3] * h;
    }
    return s;
}
