//! The noise generator and math functions evaluated on the device, to check a device against
//! the CPU (the parity tests use it; so can a user on a new GPU).

use mppi::sampling::NoiseKey;

use crate::error::GpuError;
use crate::gpu::{Binding, Gpu};
use crate::kernel::WORKGROUP;

/// What the device computes at one input `(counter, x)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProbeValues {
    /// [`NoiseKey::words`] at the counter (the key's generator's).
    pub words: [u32; 2],
    /// [`NoiseKey::normal_pair`] at the counter (the key's generator's).
    pub normals: [f32; 2],
    /// `mppi::math::exp(x)`.
    pub exp: f32,
    /// `mppi::math::ln(x)` (meaningful for positive x).
    pub ln: f32,
    /// `mppi::math::sincos(x)`.
    pub sincos: [f32; 2],
    /// `mppi::math::sincos_turns(x)`.
    pub sincos_turns: [f32; 2],
    /// `mppi::math::fast_ln(x)` (meaningful for positive x).
    pub fast_ln: f32,
    /// `mppi::math::fast_sincos_turns(x)`.
    pub fast_sincos_turns: [f32; 2],
    /// `mppi::math::fast_exp(x)`.
    pub fast_exp: f32,
}

/// Words written per input.
const OUT_WORDS: usize = 14;

/// Evaluates the WGSL twins of the noise (with the key's generator) and math modules on `gpu`
/// at each `(counter, x)`.
pub fn probe(gpu: &Gpu, key: NoiseKey, inputs: &[(u32, f32)]) -> Result<Vec<ProbeValues>, GpuError> {
    let source = format!(
        "{}\n{}\n{}\n{}",
        mppi::gpu::MATH,
        mppi::gpu::NOISE,
        mppi::gpu::noise_generator(key.generator()),
        include_str!("probe.wgsl")
    );
    let pipeline = gpu.pipeline(&source, &[Binding::Uniform, Binding::Read, Binding::ReadWrite])?;
    let [k0, k1] = key.raw();
    let header = [k0, k1, inputs.len() as u32, 0];
    let words: Vec<u32> = inputs.iter().flat_map(|&(c, x)| [c, x.to_bits()]).collect();
    let copy = wgpu::BufferUsages::COPY_DST;
    let uniform = gpu.buffer("probe key", 16, wgpu::BufferUsages::UNIFORM | copy);
    let input = gpu.buffer("probe inputs", words.len() * 4, wgpu::BufferUsages::STORAGE | copy);
    let bytes = inputs.len() * OUT_WORDS * 4;
    let output = gpu.buffer(
        "probe out",
        bytes,
        wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
    );
    let staging = gpu.buffer("probe staging", bytes, wgpu::BufferUsages::MAP_READ | copy);
    gpu.queue().write_buffer(&uniform, 0, bytemuck::cast_slice(&header));
    gpu.queue().write_buffer(&input, 0, bytemuck::cast_slice(&words));
    let bind_group = gpu.bind(&pipeline, &[&uniform, &input, &output]);
    let mut out = vec![0u32; inputs.len() * OUT_WORDS];
    let groups = (inputs.len() as u32).div_ceil(WORKGROUP);
    gpu.dispatch_and_read(&pipeline, &bind_group, groups, &output, &staging, &mut out)?;
    let f = f32::from_bits;
    Ok(out
        .chunks_exact(OUT_WORDS)
        .map(|o| ProbeValues {
            words: [o[0], o[1]],
            normals: [f(o[2]), f(o[3])],
            exp: f(o[4]),
            ln: f(o[5]),
            sincos: [f(o[6]), f(o[7])],
            sincos_turns: [f(o[8]), f(o[9])],
            fast_ln: f(o[10]),
            fast_sincos_turns: [f(o[11]), f(o[12])],
            fast_exp: f(o[13]),
        })
        .collect())
}
