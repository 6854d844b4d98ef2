// WGSL twin of Pgif: data = a PgifHeader, then per point, pedestrian and mode the precomputed
// Field, point-major as on the CPU (`agents`: fields per point, pedestrians times modes; a
// mode's weight is in its amplitude). An amplitude of 1 (the published field) leaves the
// kernel's value unchanged, bit for bit.
fn pgif_initial(base: u32) -> f32 {
    return 0.0f;
}

// The field's exponential: `mppi_fast_exp` when the header asks for it (`exponential = "fast"`).
fn pgif_exp(fast: bool, x: f32) -> f32 {
    if fast {
        return mppi_fast_exp(x);
    }
    return mppi_exp(x);
}

fn pgif_running(base: u32, point: u32, x: State, u: Control, acc: f32) -> f32 {
    let header = PgifHeader_load(base);
    let agents = header.agents;
    let fast = header.fast_exp != 0u;
    let fields = base + PgifHeader_WORDS;
    var a = acc;
    for (var i = 0u; i < agents; i++) {
        let f = Field_load(fields + Field_WORDS * (point * agents + i));
        let dx = x[0] - f.hx;
        let dy = x[1] - f.hy;
        let along = dx * f.ux + dy * f.uy;
        let across = dy * f.ux - dx * f.uy;
        let spread = select(f.back, f.front, along >= 0.0f);
        let anisotropic = pgif_exp(fast, -(along * along * spread + across * across * f.perp));
        var value = anisotropic;
        if f.blend < 1.0f {
            value = f.blend * anisotropic + (1.0f - f.blend) * pgif_exp(fast, -(dx * dx + dy * dy) * f.iso);
        }
        a += f.amplitude * value;
    }
    return a;
}

fn pgif_terminal(base: u32, x: State, acc: f32) -> f32 {
    return acc;
}

fn pgif_finish(base: u32, acc: f32) -> f32 {
    return acc * PgifHeader_load(base).weight;
}
