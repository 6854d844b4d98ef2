//! One GPU device and queue, shared by every backend and probe that uses it, with compiled
//! pipelines cached by their WGSL source.

use std::collections::HashMap;
use std::sync::{Arc, Mutex, mpsc};

use crate::error::GpuError;

/// A compiled compute pipeline and the layout of its single bind group.
#[derive(Debug)]
pub(crate) struct Pipeline {
    pub(crate) pipeline: wgpu::ComputePipeline,
    pub(crate) layout: wgpu::BindGroupLayout,
}

/// The kind of one binding of a kernel's bind group, in binding order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub(crate) enum Binding {
    Uniform,
    Read,
    ReadWrite,
}

#[derive(Debug)]
struct Inner {
    device: wgpu::Device,
    queue: wgpu::Queue,
    info: wgpu::AdapterInfo,
    pipelines: Mutex<HashMap<String, Arc<Pipeline>>>,
}

/// A GPU (or software rasteriser) device opened through wgpu. Cheap to clone: clones share the
/// device and the pipeline cache, so many controllers can use one device.
///
/// ```no_run
/// let gpu = mppi_wgpu::Gpu::new().expect("a wgpu adapter");
/// println!("running on {}", gpu.description());
/// ```
#[derive(Debug, Clone)]
pub struct Gpu {
    inner: Arc<Inner>,
}

/// The wgpu backends tried, in order of preference: the platform's native API first (Metal on
/// Apple systems, DX12 on Windows; both compile only there), then Vulkan, then OpenGL ES.
const TRIED: &[(wgpu::Backends, &str)] = &[
    #[cfg(target_vendor = "apple")]
    (wgpu::Backends::METAL, "Metal"),
    #[cfg(windows)]
    (wgpu::Backends::DX12, "DX12"),
    (wgpu::Backends::VULKAN, "Vulkan"),
    (wgpu::Backends::GL, "OpenGL ES"),
];

impl Gpu {
    /// The device for a test: [`Gpu::new`], except that a missing adapter is `Ok(None)` when
    /// the environment says to skip GPU tests (`MPPI_SKIP_GPU=1`) and an error otherwise, so a
    /// green run means the GPU tests ran.
    ///
    /// ```no_run
    /// let Some(gpu) = mppi_wgpu::Gpu::for_tests().expect("no GPU adapter (MPPI_SKIP_GPU=1 skips)") else {
    ///     return; // skipped, and said so on stderr
    /// };
    /// # let _ = gpu;
    /// ```
    pub fn for_tests() -> Result<Option<Self>, GpuError> {
        match Self::new() {
            Ok(gpu) => {
                eprintln!("wgpu adapter: {}", gpu.description());
                Ok(Some(gpu))
            }
            Err(e) if std::env::var("MPPI_SKIP_GPU").is_ok_and(|v| v == "1") => {
                eprintln!("skipping a GPU test (MPPI_SKIP_GPU=1): {e}");
                Ok(None)
            }
            Err(e) => Err(e),
        }
    }

    /// Opens the first adapter found on the platform's native API (Metal, DX12), then Vulkan,
    /// then OpenGL ES, preferring a discrete GPU.
    /// Fails with [`GpuError::NoAdapter`], naming what was tried, when there is none.
    pub fn new() -> Result<Self, GpuError> {
        let mut tried = Vec::new();
        for &(backends, name) in TRIED {
            let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
                backends,
                ..wgpu::InstanceDescriptor::new_without_display_handle()
            });
            let options = wgpu::RequestAdapterOptions {
                power_preference: wgpu::PowerPreference::HighPerformance,
                ..Default::default()
            };
            match pollster::block_on(instance.request_adapter(&options)) {
                Ok(adapter) => return Self::open(&adapter),
                Err(e) => tried.push(format!("{name}: {e}")),
            }
        }
        Err(GpuError::NoAdapter {
            tried: tried.join("; "),
        })
    }

    fn open(adapter: &wgpu::Adapter) -> Result<Self, GpuError> {
        let info = adapter.get_info();
        let limits = adapter.limits();
        let descriptor = wgpu::DeviceDescriptor {
            label: Some("mppi"),
            required_limits: wgpu::Limits {
                max_storage_buffer_binding_size: limits.max_storage_buffer_binding_size,
                max_buffer_size: limits.max_buffer_size,
                ..wgpu::Limits::downlevel_defaults()
            },
            ..Default::default()
        };
        let (device, queue) =
            pollster::block_on(adapter.request_device(&descriptor)).map_err(|e| GpuError::Device {
                adapter: info.name.clone(),
                message: e.to_string(),
            })?;
        Ok(Self {
            inner: Arc::new(Inner {
                device,
                queue,
                info,
                pipelines: Mutex::new(HashMap::new()),
            }),
        })
    }

    /// The adapter: name, device type and wgpu backend, e.g. `llvmpipe (LLVM 15.0.6, 256 bits)
    /// (Cpu, Vulkan)`.
    pub fn description(&self) -> String {
        let i = &self.inner.info;
        format!("{} ({:?}, {:?})", i.name, i.device_type, i.backend)
    }

    /// The adapter's details.
    pub fn info(&self) -> &wgpu::AdapterInfo {
        &self.inner.info
    }

    pub(crate) fn device(&self) -> &wgpu::Device {
        &self.inner.device
    }

    pub(crate) fn queue(&self) -> &wgpu::Queue {
        &self.inner.queue
    }

    /// The pipeline of `source` (entry point `main`), compiled once per source and device.
    /// The source is validated with naga first, so a bad kernel is an error, not a panic.
    pub(crate) fn pipeline(&self, source: &str, bindings: &[Binding]) -> Result<Arc<Pipeline>, GpuError> {
        let mut cache = self.inner.pipelines.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(p) = cache.get(source) {
            return Ok(p.clone());
        }
        crate::kernel::validate(source).map_err(GpuError::Shader)?;
        let device = self.device();
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("mppi kernel"),
            source: wgpu::ShaderSource::Wgsl(source.into()),
        });
        let entries: Vec<wgpu::BindGroupLayoutEntry> = bindings
            .iter()
            .enumerate()
            .map(|(i, b)| wgpu::BindGroupLayoutEntry {
                binding: i as u32,
                visibility: wgpu::ShaderStages::COMPUTE,
                ty: wgpu::BindingType::Buffer {
                    ty: match b {
                        Binding::Uniform => wgpu::BufferBindingType::Uniform,
                        Binding::Read => wgpu::BufferBindingType::Storage { read_only: true },
                        Binding::ReadWrite => wgpu::BufferBindingType::Storage { read_only: false },
                    },
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            })
            .collect();
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("mppi bindings"),
            entries: &entries,
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("mppi layout"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some("mppi pipeline"),
            layout: Some(&pipeline_layout),
            module: &module,
            entry_point: Some("main"),
            compilation_options: Default::default(),
            cache: None,
        });
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Shader(e.to_string()));
        }
        let p = Arc::new(Pipeline { pipeline, layout });
        cache.insert(source.to_owned(), p.clone());
        Ok(p)
    }

    /// A buffer of `bytes` bytes (at least 16) with `usage`.
    /// Fails with [`mppi::ConfigError::TooLarge`], naming the first that does not fit, unless
    /// each storage buffer in `buffers` (label, bytes) fits the device's buffer and binding
    /// limits and `groups` workgroups fit one dispatch: checked before any buffer is created.
    pub(crate) fn check_limits(&self, buffers: &[(&str, u64)], groups: u64) -> Result<(), mppi::ConfigError> {
        let limits = self.device().limits();
        let binding = limits.max_buffer_size.min(limits.max_storage_buffer_binding_size);
        for &(label, bytes) in buffers {
            if bytes > binding {
                return Err(mppi::ConfigError::TooLarge {
                    what: format!("wgpu buffer {label:?} (device max_buffer_size / binding size)"),
                    bytes,
                    limit: binding,
                });
            }
        }
        let most = u64::from(limits.max_compute_workgroups_per_dimension);
        if groups > most {
            return Err(mppi::ConfigError::TooLarge {
                what: format!("wgpu dispatch of {groups} workgroups (device max_compute_workgroups_per_dimension)"),
                bytes: groups,
                limit: most,
            });
        }
        Ok(())
    }

    pub(crate) fn buffer(&self, label: &str, bytes: usize, usage: wgpu::BufferUsages) -> wgpu::Buffer {
        self.device().create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: bytes.max(16).next_multiple_of(4) as u64,
            usage,
            mapped_at_creation: false,
        })
    }

    /// A bind group binding `buffers` in order to `pipeline`'s layout.
    pub(crate) fn bind(&self, pipeline: &Pipeline, buffers: &[&wgpu::Buffer]) -> wgpu::BindGroup {
        let entries: Vec<wgpu::BindGroupEntry> = buffers
            .iter()
            .enumerate()
            .map(|(i, b)| wgpu::BindGroupEntry {
                binding: i as u32,
                resource: b.as_entire_binding(),
            })
            .collect();
        self.device().create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("mppi bind group"),
            layout: &pipeline.layout,
            entries: &entries,
        })
    }

    /// Runs `groups` workgroups of `pipeline`, copies the first `out.len() * 4` bytes of
    /// `result` into `staging` and reads them back into `out`.
    pub(crate) fn dispatch_and_read<T: bytemuck::Pod>(
        &self,
        pipeline: &Pipeline,
        bind_group: &wgpu::BindGroup,
        groups: u32,
        result: &wgpu::Buffer,
        staging: &wgpu::Buffer,
        out: &mut [T],
    ) -> Result<(), GpuError> {
        let bytes = std::mem::size_of_val(out) as u64;
        let mut encoder = self
            .device()
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("mppi") });
        {
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("mppi rollouts"),
                timestamp_writes: None,
            });
            pass.set_pipeline(&pipeline.pipeline);
            pass.set_bind_group(0, bind_group, &[]);
            pass.dispatch_workgroups(groups, 1, 1);
        }
        encoder.copy_buffer_to_buffer(result, 0, staging, 0, bytes);
        self.queue().submit([encoder.finish()]);
        let slice = staging.slice(..bytes);
        let (sender, receiver) = mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = sender.send(r);
        });
        self.device()
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| GpuError::Readback(e.to_string()))?;
        receiver
            .recv()
            .map_err(|e| GpuError::Readback(e.to_string()))?
            .map_err(|e| GpuError::Readback(e.to_string()))?;
        {
            let view = slice
                .get_mapped_range()
                .map_err(|e| GpuError::Readback(e.to_string()))?;
            out.copy_from_slice(bytemuck::cast_slice(&view));
        }
        staging.unmap();
        Ok(())
    }
}
