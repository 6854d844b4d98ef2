// WGSL twin of PathDeviation: data = a PathHeader, then one Segment per path segment.
fn path_deviation_initial(base: u32) -> f32 {
    return 0.0f;
}

fn path_deviation_running(base: u32, point: u32, x: State, u: Control, acc: f32) -> f32 {
    let header = PathHeader_load(base);
    var best = header.initial;
    for (var s = 0u; s < header.segments; s++) {
        let g = Segment_load(base + PathHeader_WORDS + Segment_WORDS * s);
        let px = x[0] - g.a[0];
        let py = x[1] - g.a[1];
        let t = mppi_clip((px * g.d[0] + py * g.d[1]) * g.inv_len2, g.lo, g.hi);
        let ex = px - t * g.d[0];
        let ey = py - t * g.d[1];
        best = min(best, ex * ex + ey * ey);
    }
    return acc + best;
}

fn path_deviation_terminal(base: u32, x: State, acc: f32) -> f32 {
    return acc;
}

fn path_deviation_finish(base: u32, acc: f32) -> f32 {
    let header = PathHeader_load(base);
    return header.weight * select(acc, sqrt(acc), header.norm != 0u);
}
