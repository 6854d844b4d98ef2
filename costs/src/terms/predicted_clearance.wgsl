// WGSL twin of PredictedClearance: data = a PredictedClearanceHeader, then (x, y, weight)
// per centre, `per_point` centres for each of the first `active_points` points (f32).
fn predicted_clearance_initial(base: u32) -> f32 {
    return 0.0f;
}

fn predicted_clearance_running(base: u32, point: u32, x: State, u: Control, acc: f32) -> f32 {
    let header = PredictedClearanceHeader_load(base);
    if point >= header.active_points {
        return acc;
    }
    let r2 = header.radius_squared;
    let at = base + PredictedClearanceHeader_WORDS + 3u * header.per_point * point;
    var a = acc;
    for (var i = 0u; i < header.per_point; i++) {
        let dx = x[0] - mppi_f32(at + 3u * i);
        let dy = x[1] - mppi_f32(at + 3u * i + 1u);
        a += mppi_f32(at + 3u * i + 2u) * max(r2 - (dx * dx + dy * dy), 0.0f);
    }
    return a;
}

fn predicted_clearance_terminal(base: u32, x: State, acc: f32) -> f32 {
    return acc;
}

fn predicted_clearance_finish(base: u32, acc: f32) -> f32 {
    return acc * PredictedClearanceHeader_load(base).weight;
}
