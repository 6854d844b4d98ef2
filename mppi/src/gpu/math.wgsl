// WGSL twin of math.rs: the same reductions and polynomials, term for term, so that a GPU
// rollout computes what the CPU computes (up to the shader compiler's rounding freedom).
// WGSL's `round` rounds ties to even like the CPU's magic-number rounding.

fn mppi_exp(x: f32) -> f32 {
    let clamped = clamp(x, -87.33f, 88.0f);
    let n = round(clamped * 1.442695f);
    let ni = i32(n);
    let r = (clamped - n * 0.69314575f) - n * 1.4286068e-06f;
    let p = 1.0f
        + r * (1.0f
            + r * (0.5f
                + r * (0.16666667f + r * (0.041666668f + r * (0.008333334f + r * (0.0013888889f + r * 0.0001984127f))))));
    let scale = bitcast<f32>(u32(ni + 127) << 23u);
    return select(p * scale, 0.0f, x < -87.33f);
}

fn mppi_fast_exp(x: f32) -> f32 {
    let clamped = clamp(x, -87.33f, 88.0f);
    let n = round(clamped * 1.442695f);
    let ni = i32(n);
    let r = (clamped - n * 0.69314575f) - n * 1.4286068e-06f;
    let p = 1.0f + r * (0.9999623f + r * (0.4999937f + r * (0.16792143f + r * 0.041875644f)));
    let scale = bitcast<f32>(u32(ni + 127) << 23u);
    return select(p * scale, 0.0f, x < -87.33f);
}

// x = 2^e m with m in [sqrt(1/2), sqrt(2)), as (e, m).
fn mppi_log_reduce(x: f32) -> vec2<f32> {
    let bits = bitcast<u32>(x);
    let exponent = i32((bits >> 23u) & 0xffu) - 127;
    let mantissa = bitcast<f32>((bits & 0x007fffffu) | 0x3f800000u);
    let big = mantissa > 1.4142135f;
    let m = select(mantissa, mantissa * 0.5f, big);
    return vec2<f32>(f32(exponent + select(0, 1, big)), m);
}

fn mppi_ln(x: f32) -> f32 {
    let em = mppi_log_reduce(x);
    let e = em.x;
    let m = em.y;
    let s = (m - 1.0f) / (m + 1.0f);
    let s2 = s * s;
    let series = 2.0f * s * (1.0f + s2 * (0.33333334f + s2 * (0.2f + s2 * (0.14285715f + s2 * 0.11111111f))));
    return e * 0.69314575f + (series + e * 1.4286068e-06f);
}

fn mppi_fast_ln(x: f32) -> f32 {
    let em = mppi_log_reduce(x);
    let f = em.y - 1.0f;
    let p = 1.0000011f
        + f * (-0.50000876f
            + f * (0.33313563f + f * (-0.24920337f + f * (0.20525444f + f * (-0.1857384f + f * 0.116578065f)))));
    return em.x * 0.6931472f + f * p;
}

// (sin, cos) on [-pi/4, pi/4].
fn mppi_sincos_reduced(r: f32) -> vec2<f32> {
    let r2 = r * r;
    let s = r * (1.0f + r2 * (-0.16666667f + r2 * (0.008333334f + r2 * (-0.0001984127f + r2 * 2.7557319e-06f))));
    let c = 1.0f
        + r2 * (-0.5f + r2 * (0.041666668f + r2 * (-0.0013888889f + r2 * (2.4801588e-05f + r2 * -2.755732e-07f))));
    return vec2<f32>(s, c);
}

fn mppi_quadrant(sc: vec2<f32>, q: i32) -> vec2<f32> {
    let swapped = select(sc, vec2<f32>(sc.y, -sc.x), (q & 1) != 0);
    return select(swapped, -swapped, (q & 2) != 0);
}

// (sin x, cos x).
fn mppi_sincos(x: f32) -> vec2<f32> {
    let q = round(x * 0.63661975f);
    let r = ((x - q * 1.5703125f) - q * 0.0004837513f) - q * 7.54979e-08f;
    return mppi_quadrant(mppi_sincos_reduced(r), i32(q));
}

// (sin, cos) of 2 pi turns, reduced exactly in turns.
fn mppi_sincos_turns(turns: f32) -> vec2<f32> {
    let q = round(turns * 4.0f);
    let r = (turns - q * 0.25f) * 6.2831855f;
    return mppi_quadrant(mppi_sincos_reduced(r), i32(q));
}

// mppi_sincos_turns with the lower-degree polynomials in turns.
fn mppi_fast_sincos_turns(turns: f32) -> vec2<f32> {
    let q = round(turns * 4.0f);
    let r = turns - q * 0.25f;
    let r2 = r * r;
    let s = r * (6.2831764f + r2 * (-41.3313f + r2 * 79.824684f));
    let c = 1.0f + r2 * (-19.739202f + r2 * (64.931206f + r2 * -84.05567f));
    return mppi_quadrant(vec2<f32>(s, c), i32(q));
}

fn mppi_clip(x: f32, lo: f32, hi: f32) -> f32 {
    return min(max(x, lo), hi);
}
