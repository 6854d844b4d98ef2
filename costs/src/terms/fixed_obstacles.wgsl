// WGSL twin of FixedObstacles: data = a FixedObstaclesHeader, then (x, y, r) per disc,
// (ax, ay, bx, by) per segment and (n: u32, then n (x, y)) per polygon, all f32 but n.
fn fixed_obstacles_initial(base: u32) -> f32 {
    return 0.0f;
}

fn fixed_obstacles_segment(p: vec2<f32>, a: vec2<f32>, b: vec2<f32>) -> f32 {
    let d = b - a;
    let q = p - a;
    let len2 = d.x * d.x + d.y * d.y;
    var s = 0.0f;
    if (len2 > 0.0f) {
        s = clamp((q.x * d.x + q.y * d.y) / len2, 0.0f, 1.0f);
    }
    let e = q - s * d;
    return sqrt(e.x * e.x + e.y * e.y);
}

fn fixed_obstacles_penalty(margin: f32, d: f32) -> f32 {
    let h = max(margin - d, 0.0f);
    return h * h;
}

fn fixed_obstacles_point(i: u32) -> vec2<f32> {
    return vec2<f32>(mppi_f32(i), mppi_f32(i + 1u));
}

fn fixed_obstacles_running(base: u32, point: u32, x: State, u: Control, acc: f32) -> f32 {
    let header = FixedObstaclesHeader_load(base);
    let margin = header.margin;
    let p = vec2<f32>(x[0], x[1]);
    var a = acc;
    var i = base + FixedObstaclesHeader_WORDS;
    for (var k = 0u; k < header.discs; k++) {
        let dx = p.x - mppi_f32(i);
        let dy = p.y - mppi_f32(i + 1u);
        a += fixed_obstacles_penalty(margin, sqrt(dx * dx + dy * dy) - mppi_f32(i + 2u));
        i += 3u;
    }
    for (var k = 0u; k < header.segments; k++) {
        let d = fixed_obstacles_segment(p, fixed_obstacles_point(i), fixed_obstacles_point(i + 2u));
        a += fixed_obstacles_penalty(margin, d);
        i += 4u;
    }
    for (var k = 0u; k < header.polygons; k++) {
        let n = data[i];
        let first = i + 1u;
        var distance = 1e38f;
        var min_cross = 1e38f;
        var max_cross = -1e38f;
        for (var j = 0u; j < n; j++) {
            let va = fixed_obstacles_point(first + 2u * j);
            let vb = fixed_obstacles_point(first + 2u * ((j + 1u) % n));
            distance = min(distance, fixed_obstacles_segment(p, va, vb));
            let cross = (vb.x - va.x) * (p.y - va.y) - (vb.y - va.y) * (p.x - va.x);
            min_cross = min(min_cross, cross);
            max_cross = max(max_cross, cross);
        }
        // Inside a convex polygon the point is on the same side of every edge.
        if (min_cross >= 0.0f || max_cross <= 0.0f) {
            distance = -distance;
        }
        a += fixed_obstacles_penalty(margin, distance);
        i = first + 2u * n;
    }
    return a;
}

fn fixed_obstacles_terminal(base: u32, x: State, acc: f32) -> f32 {
    return acc;
}

fn fixed_obstacles_finish(base: u32, acc: f32) -> f32 {
    return acc * FixedObstaclesHeader_load(base).weight;
}
