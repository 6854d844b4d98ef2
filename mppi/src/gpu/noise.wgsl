// WGSL twin of noise.rs: the same 32-bit words (integer arithmetic wraps in both) and the same
// Box-Muller transforms through the math twin, for both generators (mppi_* the standard one,
// mppi_fast_* the fast one; a kernel picks one with mppi::gpu::noise_generator). Needs
// math.wgsl.

fn mppi_mix32(x0: u32) -> u32 {
    var x = x0;
    x ^= x >> 16u;
    x *= 0x7feb352du;
    x ^= x >> 15u;
    x *= 0x846ca68bu;
    x ^= x >> 16u;
    return x;
}

// The two words at `counter` of the key (k0, k1).
fn mppi_words(key: vec2<u32>, counter: u32) -> vec2<u32> {
    return vec2<u32>(
        mppi_mix32(mppi_mix32(counter ^ key.x) ^ key.y),
        mppi_mix32(mppi_mix32(counter ^ key.x ^ 0xa511e9b3u) ^ key.y),
    );
}

fn mppi_open_unit(word: u32) -> f32 {
    return (f32(i32(word >> 9u)) + 0.5f) * 1.1920929e-07f;
}

fn mppi_half_open_unit(word: u32) -> f32 {
    return f32(i32(word >> 8u)) * 5.9604645e-08f;
}

fn mppi_box_muller(words: vec2<u32>) -> vec2<f32> {
    let radius = sqrt(-2.0f * mppi_ln(mppi_open_unit(words.x)));
    let sc = mppi_sincos_turns(mppi_half_open_unit(words.y));
    return vec2<f32>(radius * sc.y, radius * sc.x);
}

// NoiseKey::log_normal.
fn mppi_log_normal_key(key: vec2<u32>) -> vec2<u32> {
    return vec2<u32>(mppi_mix32(key.x ^ 0x6c8e9cf5u), key.y);
}

fn mppi_normal_pair(key: vec2<u32>, counter: u32) -> vec2<f32> {
    return mppi_box_muller(mppi_words(key, counter));
}

// The fast generator: a = mix32(counter * 0x9e3779b9 ^ k0), b = mix32(a ^ k1).
fn mppi_fast_words(key: vec2<u32>, counter: u32) -> vec2<u32> {
    let a = mppi_mix32((counter * 0x9e3779b9u) ^ key.x);
    return vec2<u32>(a, mppi_mix32(a ^ key.y));
}

fn mppi_fast_box_muller(words: vec2<u32>) -> vec2<f32> {
    let radius = sqrt(-2.0f * mppi_fast_ln(mppi_open_unit(words.x)));
    let sc = mppi_fast_sincos_turns(mppi_half_open_unit(words.y));
    return vec2<f32>(radius * sc.y, radius * sc.x);
}

fn mppi_fast_normal_pair(key: vec2<u32>, counter: u32) -> vec2<f32> {
    return mppi_fast_box_muller(mppi_fast_words(key, counter));
}
