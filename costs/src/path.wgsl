// WGSL twin of PathDeviation: data = [segments, weight, 1 for the norm form else 0, +inf,
// then per segment (a x, a y, d x, d y, 1 / |d|^2, lo, hi)].
fn path_deviation_initial(base: u32) -> f32 {
    return 0.0f;
}

fn path_deviation_running(base: u32, point: u32, x: State, u: Control, acc: f32) -> f32 {
    let segments = u32(data[base]);
    var best = data[base + 3u];
    for (var s = 0u; s < segments; s++) {
        let o = base + 4u + 7u * s;
        let px = x[0] - data[o];
        let py = x[1] - data[o + 1u];
        let t = mppi_clip((px * data[o + 2u] + py * data[o + 3u]) * data[o + 4u], data[o + 5u], data[o + 6u]);
        let ex = px - t * data[o + 2u];
        let ey = py - t * data[o + 3u];
        best = min(best, ex * ex + ey * ey);
    }
    return acc + best;
}

fn path_deviation_terminal(base: u32, x: State, acc: f32) -> f32 {
    return acc;
}

fn path_deviation_finish(base: u32, acc: f32) -> f32 {
    return data[base + 1u] * select(acc, sqrt(acc), data[base + 2u] != 0.0f);
}
