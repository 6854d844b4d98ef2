// WGSL twin of Pgif: data = [weight, pedestrians, then per point and pedestrian the precomputed field
// (h x, h y, u x, u y, front, back, perp, blend, iso, amplitude)], point-major as on the
// CPU. An amplitude of 1 (the published field) leaves the kernel's value unchanged, bit for bit.
fn pgif_initial(base: u32) -> f32 {
    return 0.0f;
}

fn pgif_running(base: u32, point: u32, x: State, u: Control, acc: f32) -> f32 {
    let agents = u32(data[base + 1u]);
    var a = acc;
    for (var i = 0u; i < agents; i++) {
        let f = base + 2u + 10u * (point * agents + i);
        let dx = x[0] - data[f];
        let dy = x[1] - data[f + 1u];
        let along = dx * data[f + 2u] + dy * data[f + 3u];
        let across = dy * data[f + 2u] - dx * data[f + 3u];
        let spread = select(data[f + 5u], data[f + 4u], along >= 0.0f);
        let anisotropic = mppi_exp(-(along * along * spread + across * across * data[f + 6u]));
        let blend = data[f + 7u];
        var value = anisotropic;
        if blend < 1.0f {
            value = blend * anisotropic + (1.0f - blend) * mppi_exp(-(dx * dx + dy * dy) * data[f + 8u]);
        }
        a += data[f + 9u] * value;
    }
    return a;
}

fn pgif_terminal(base: u32, x: State, acc: f32) -> f32 {
    return acc;
}

fn pgif_finish(base: u32, acc: f32) -> f32 {
    return acc * data[base];
}
