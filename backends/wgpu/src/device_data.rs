//! The parts' device data ([`mppi::DeviceData`]) on the GPU: uploaded when a controller's
//! first solve needs it, and again only when a part holds data of another identity.

use mppi::{DeviceData, Problem, SolveError};

use crate::gpu::Gpu;

/// One storage buffer holding every part's device data, back to back.
#[derive(Debug)]
pub(crate) struct DeviceStore {
    /// Identity of each part's data on the device (costs in order, then the dynamics).
    uploaded: Vec<Option<u64>>,
    /// Where each part's data starts in the buffer, in words (0 for a part without).
    bases: Vec<u32>,
    buffer: wgpu::Buffer,
    uploads: u64,
}

/// Each part's device data: the cost terms in order, then the dynamics.
fn parts(problem: &Problem) -> impl Iterator<Item = Option<&DeviceData>> {
    let costs = problem.costs().iter().map(|c| c.gpu().and_then(|g| g.device_data()));
    costs.chain(std::iter::once(problem.dynamics().gpu().and_then(|g| g.device_data())))
}

fn buffer(gpu: &Gpu, words: usize) -> wgpu::Buffer {
    let usage = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST;
    gpu.buffer("mppi device data", 4 * words, usage)
}

impl DeviceStore {
    /// An empty store; the first [`DeviceStore::sync`] lays it out.
    pub(crate) fn new(gpu: &Gpu) -> Self {
        Self {
            uploaded: Vec::new(),
            bases: Vec::new(),
            buffer: buffer(gpu, 4),
            uploads: 0,
        }
    }

    /// The buffer to bind.
    pub(crate) fn buffer(&self) -> &wgpu::Buffer {
        &self.buffer
    }

    /// Each part's base, in the order of [`crate::kernel`]'s data header.
    pub(crate) fn bases(&self) -> &[u32] {
        &self.bases
    }

    /// How many times data was uploaded.
    pub(crate) fn uploads(&self) -> u64 {
        self.uploads
    }

    /// Uploads the parts' data unless the device already holds exactly it; returns true when
    /// the buffer was replaced (so the bind group must be made again).
    pub(crate) fn sync(&mut self, gpu: &Gpu, problem: &Problem) -> Result<bool, SolveError> {
        if parts(problem)
            .map(|d| d.map(DeviceData::id))
            .eq(self.uploaded.iter().copied())
        {
            return Ok(false);
        }
        let mut bases = Vec::with_capacity(problem.costs().len() + 1);
        let mut words = 0usize;
        for d in parts(problem) {
            bases.push(u32::try_from(words).map_err(|_| too_large(words))?);
            words += d.map_or(0, |d| d.words().len());
        }
        gpu.check_limits(&[("mppi device data", 4 * words as u64)], 1)
            .map_err(|e| crate::backend::solve_error(e.to_string()))?;
        let grew = 4 * words as u64 > self.buffer.size();
        if grew {
            self.buffer = buffer(gpu, words.next_power_of_two());
        }
        for (d, &base) in parts(problem).zip(&bases) {
            if let Some(d) = d.filter(|d| !d.words().is_empty()) {
                let offset = 4 * u64::from(base);
                gpu.queue()
                    .write_buffer(&self.buffer, offset, bytemuck::cast_slice(d.words()));
            }
        }
        if words > 0 {
            self.uploads += 1;
        }
        self.uploaded = parts(problem).map(|d| d.map(DeviceData::id)).collect();
        self.bases = bases;
        Ok(grew)
    }
}

fn too_large(words: usize) -> SolveError {
    crate::backend::solve_error(format!("parts' device data of more than {words} words"))
}
