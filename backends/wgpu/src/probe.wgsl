// Evaluates the noise and math twins at given inputs, for parity checks against the CPU.
// Per input i: (counter, x) in `inputs`; 14 words out: the generator's two noise words and
// normal pair, exp(x), ln(x), sin(x), cos(x), sin and cos of x turns, then fast_ln(x), the
// fast sin and cos of x turns and fast_exp(x) (floats as their bits).

@group(0) @binding(0) var<uniform> probe: vec4<u32>;
@group(0) @binding(1) var<storage, read> inputs: array<u32>;
@group(0) @binding(2) var<storage, read_write> out: array<u32>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if i >= probe.z {
        return;
    }
    let counter = inputs[2u * i];
    let x = bitcast<f32>(inputs[2u * i + 1u]);
    let w = mppi_generator_words(probe.xy, counter);
    let n = mppi_generator_pair(probe.xy, counter);
    let sc = mppi_sincos(x);
    let turns = mppi_sincos_turns(x);
    let fast_turns = mppi_fast_sincos_turns(x);
    let o = 14u * i;
    out[o] = w.x;
    out[o + 1u] = w.y;
    out[o + 2u] = bitcast<u32>(n.x);
    out[o + 3u] = bitcast<u32>(n.y);
    out[o + 4u] = bitcast<u32>(mppi_exp(x));
    out[o + 5u] = bitcast<u32>(mppi_ln(x));
    out[o + 6u] = bitcast<u32>(sc.x);
    out[o + 7u] = bitcast<u32>(sc.y);
    out[o + 8u] = bitcast<u32>(turns.x);
    out[o + 9u] = bitcast<u32>(turns.y);
    out[o + 10u] = bitcast<u32>(mppi_fast_ln(x));
    out[o + 11u] = bitcast<u32>(fast_turns.x);
    out[o + 12u] = bitcast<u32>(fast_turns.y);
    out[o + 13u] = bitcast<u32>(mppi_fast_exp(x));
}
