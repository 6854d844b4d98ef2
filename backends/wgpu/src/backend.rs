//! The wgpu backend: every rollout of a solve integrated and costed in one compute dispatch.

use std::sync::Arc;

use mppi::{Backend, ConfigError, NoiseGenerator, Problem, RolloutJob, SolveError, WgslData};

use crate::device_data::DeviceStore;
use crate::error::GpuError;
use crate::gpu::{Binding, Gpu, Pipeline};
use crate::job::Job;
use crate::kernel::{self, Kernel, WORKGROUP};
use crate::solve::SolveLayout;

/// The bindings of the rollout kernel, in order: job, solve, data, costs, device data.
const BINDINGS: [Binding; 5] = [
    Binding::Uniform,
    Binding::Read,
    Binding::Read,
    Binding::ReadWrite,
    Binding::Read,
];

/// Buffers and pipeline for one problem, samples and horizon, made once in `prepare`.
#[derive(Debug)]
struct Prepared {
    kernel: Kernel,
    pipeline: Arc<Pipeline>,
    layout: SolveLayout,
    samples: usize,
    horizon: usize,
    uniform: wgpu::Buffer,
    solve: wgpu::Buffer,
    data: wgpu::Buffer,
    costs: wgpu::Buffer,
    staging: wgpu::Buffer,
    device: DeviceStore,
    bind_group: wgpu::BindGroup,
}

impl Prepared {
    fn bind(&mut self, gpu: &Gpu) {
        let buffers = [
            &self.uniform,
            &self.solve,
            &self.data,
            &self.costs,
            self.device.buffer(),
        ];
        self.bind_group = gpu.bind(&self.pipeline, &buffers);
    }
}

/// A [`Backend`] that runs the whole rollout-and-cost evaluation on a GPU through wgpu.
///
/// The kernel is assembled from the parts' WGSL forms ([`mppi::gpu`]), compiled once per
/// source and device, and fed each solve with the nominal, the noise key and the parts' data;
/// only the K rollout costs come back. A part's large data ([`mppi::DeviceData`], e.g. a
/// costmap's cells) stays on the device and is uploaded again only when the part holds new
/// data ([`WgpuBackend::device_data_uploads`] counts the uploads). The controller then regenerates the controls of the
/// weighted rollouts from the same counter-based noise, so the update matches the CPU's.
///
/// ```no_run
/// use mppi::{Controller, MppiConfig, Problem};
/// let problem = Problem::new(mppi_dynamics::Unicycle)
///     .with_cost(mppi_costs::TerminalGoal { goal: [5.0, 0.0], weight: 1.0 });
/// let backend = mppi_wgpu::WgpuBackend::open().expect("a wgpu adapter");
/// let controller = Controller::new(MppiConfig::paper(), problem, backend).expect("every part has WGSL");
/// # let _ = controller;
/// ```
#[derive(Debug)]
pub struct WgpuBackend {
    gpu: Gpu,
    /// The generator the kernel is assembled for: the last sampled job's.
    generator: NoiseGenerator,
    prepared: Option<Prepared>,
    data: WgslData,
    solve: Vec<f32>,
}

impl WgpuBackend {
    /// A backend on `gpu` (shared: many backends can use one device and its pipeline cache).
    pub fn new(gpu: &Gpu) -> Self {
        Self {
            gpu: gpu.clone(),
            generator: NoiseGenerator::Standard,
            prepared: None,
            data: WgslData::default(),
            solve: Vec::new(),
        }
    }

    /// A backend on a newly opened device (see [`Gpu::new`]).
    pub fn open() -> Result<Self, GpuError> {
        Ok(Self::new(&Gpu::new()?))
    }

    /// The device.
    pub fn gpu(&self) -> &Gpu {
        &self.gpu
    }

    /// How many times the parts' device data has been uploaded since the controller was built.
    pub fn device_data_uploads(&self) -> u64 {
        self.prepared.as_ref().map_or(0, |p| p.device.uploads())
    }

    fn data_buffer(gpu: &Gpu, words: usize) -> wgpu::Buffer {
        let usage = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST;
        gpu.buffer("mppi data", words * 4, usage)
    }
}

pub(crate) fn solve_error(message: String) -> SolveError {
    SolveError::Backend {
        backend: "wgpu".into(),
        message,
    }
}

impl Backend for WgpuBackend {
    fn name(&self) -> &str {
        "wgpu"
    }

    fn prepare(&mut self, problem: &Problem, samples: usize, horizon: usize) -> Result<(), ConfigError> {
        let (nx, nu) = (problem.dynamics().state_dim(), problem.dynamics().control_dim());
        let layout = SolveLayout::new(nx, nu, horizon);
        let solve_floats = layout.len();
        let floats = |n: usize| 4 * n as u64;
        self.gpu.check_limits(
            &[("mppi solve", floats(solve_floats)), ("mppi costs", floats(samples))],
            (samples as u64).div_ceil(u64::from(WORKGROUP)),
        )?;
        let kernel = Kernel::assemble_for(problem, horizon, self.generator)?;
        kernel.check_layouts()?;
        let pipeline = self.gpu.pipeline(kernel.source(), &BINDINGS)?;
        let gpu = &self.gpu;
        let copy = wgpu::BufferUsages::COPY_DST;
        let uniform = gpu.buffer("mppi job", size_of::<Job>(), wgpu::BufferUsages::UNIFORM | copy);
        let solve = gpu.buffer("mppi solve", solve_floats * 4, wgpu::BufferUsages::STORAGE | copy);
        let data = Self::data_buffer(gpu, 1024);
        let costs = gpu.buffer(
            "mppi costs",
            samples * 4,
            wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        );
        let staging = gpu.buffer("mppi staging", samples * 4, wgpu::BufferUsages::MAP_READ | copy);
        let device = DeviceStore::new(gpu);
        let bind_group = gpu.bind(&pipeline, &[&uniform, &solve, &data, &costs, device.buffer()]);
        self.solve.reserve(solve_floats);
        self.prepared = Some(Prepared {
            kernel,
            pipeline,
            layout,
            samples,
            horizon,
            uniform,
            solve,
            data,
            costs,
            staging,
            device,
            bind_group,
        });
        Ok(())
    }

    /// Assembles the kernel again and, when a part's WGSL changed, prepares anew.
    fn parts_changed(&mut self, problem: &Problem) -> Result<(), ConfigError> {
        let Some(prepared) = &self.prepared else {
            return Ok(());
        };
        if Kernel::assemble_for(problem, prepared.horizon, self.generator)? == prepared.kernel {
            return Ok(());
        }
        let (samples, horizon) = (prepared.samples, prepared.horizon);
        self.prepare(problem, samples, horizon)
    }

    fn evaluate(&mut self, job: &RolloutJob<'_>, costs: &mut [f32]) -> Result<(), SolveError> {
        if let Some(s) = job.sampling
            && s.key.generator() != self.generator
        {
            // The generator is part of the kernel: a controller's first solve with another one
            // assembles it anew.
            self.generator = s.key.generator();
            if let Some(p) = &self.prepared {
                let (samples, horizon) = (p.samples, p.horizon);
                self.prepare(job.problem, samples, horizon)
                    .map_err(|e| solve_error(e.to_string()))?;
            }
        }
        let Self {
            gpu,
            prepared,
            data,
            solve,
            ..
        } = self;
        let prepared = prepared
            .as_mut()
            .ok_or_else(|| solve_error("evaluate before prepare".into()))?;
        let nu = job.control_min.len();
        let consistent = job.horizon == prepared.horizon
            && costs.len() == prepared.samples
            && job
                .sampling
                .is_none_or(|s| s.layout.rollout_stride() as usize == job.horizon * nu.div_ceil(2));
        if !consistent {
            return Err(solve_error(format!(
                "job of {} rollouts x {} steps does not match the prepared {} x {}",
                costs.len(),
                job.horizon,
                prepared.samples,
                prepared.horizon
            )));
        }
        if prepared.device.sync(gpu, job.problem)? {
            prepared.bind(gpu);
        }
        kernel::write_data(job.problem, prepared.device.bases(), data)?;
        prepared.layout.pack(job, solve)?;
        let uniform = Job::of(job, costs.len());
        if 4 * data.len() as u64 > prepared.data.size() {
            gpu.check_limits(&[("mppi data", 4 * data.len() as u64)], 1)
                .map_err(|e| solve_error(e.to_string()))?;
            prepared.data = Self::data_buffer(gpu, data.len().next_power_of_two());
            prepared.bind(gpu);
        }
        let queue = gpu.queue();
        queue.write_buffer(&prepared.uniform, 0, bytemuck::bytes_of(&uniform));
        queue.write_buffer(&prepared.solve, 0, bytemuck::cast_slice(solve));
        queue.write_buffer(&prepared.data, 0, bytemuck::cast_slice(data.words()));
        let groups = (costs.len() as u32).div_ceil(WORKGROUP);
        gpu.dispatch_and_read(
            &prepared.pipeline,
            &prepared.bind_group,
            groups,
            &prepared.costs,
            &prepared.staging,
            costs,
        )?;
        Ok(())
    }
}
