//! Assembles one problem's rollout kernel from the WGSL forms of its parts.

use std::collections::BTreeMap;
use std::fmt::Write;

use mppi::gpu::RecordLayout;
use mppi::{ConfigError, NoiseGenerator, Problem, SolveError, WgslCode, WgslData};

use crate::job::Job;
use crate::solve::SolveLayout;

/// Workgroup size of the rollout kernel (one invocation per rollout).
pub const WORKGROUP: u32 = 64;

/// The WGSL rollout kernel of one problem and horizon.
///
/// ```
/// use mppi::Problem;
/// use mppi_wgpu::Kernel;
/// let problem = Problem::new(mppi_dynamics::Unicycle)
///     .with_cost(mppi_costs::TerminalGoal { goal: [1.0, 0.0], weight: 1.0 });
/// let kernel = Kernel::assemble(&problem, 40).unwrap();
/// mppi_wgpu::kernel::validate(kernel.source()).unwrap();
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Kernel {
    source: String,
    records: Vec<RecordLayout>,
}

impl Kernel {
    /// The kernel for `horizon` steps of `problem` with the standard noise generator; fails,
    /// naming the part, when the dynamics or a cost term has no GPU form or an unusable
    /// prefix or record.
    pub fn assemble(problem: &Problem, horizon: usize) -> Result<Self, ConfigError> {
        Self::assemble_for(problem, horizon, NoiseGenerator::Standard)
    }

    /// [`Kernel::assemble`] drawing the noise with `generator` (the solves' keys must carry
    /// it).
    pub fn assemble_for(problem: &Problem, horizon: usize, generator: NoiseGenerator) -> Result<Self, ConfigError> {
        let dynamics = problem.dynamics();
        let (nx, nu) = (dynamics.state_dim(), dynamics.control_dim());
        let mut parts = Parts::default();
        let model = parts.add(
            &format!("dynamics {:?}", dynamics.name()),
            dynamics.gpu().map(|g| g.code()),
        )?;
        let terms = problem
            .costs()
            .iter()
            .map(|c| parts.add(&format!("cost {:?}", c.name()), c.gpu().map(|g| g.code())))
            .collect::<Result<Vec<_>, _>>()?;

        let mut s = String::new();
        let _ = writeln!(
            s,
            "const NX: u32 = {nx}u;\nconst NU: u32 = {nu}u;\nconst PAIRS: u32 = {}u;\n\
             const HORIZON: u32 = {horizon}u;\nconst WORKGROUP: u32 = {WORKGROUP}u;\n\
             alias State = array<f32, {nx}>;\nalias Control = array<f32, {nu}>;\n\
             // Parts' data as 32-bit words (see write_data for its header).\n\
             @group(0) @binding(2) var<storage, read> data: array<u32>;\n\
             // Parts' device data (mppi::DeviceData), kept on the device between solves.\n\
             @group(0) @binding(4) var<storage, read> device_data: array<f32>;\n\
             // Where the part being called finds its device data; set before each call.\n\
             var<private> mppi_device_base: u32;\n\
             fn mppi_f32(at: u32) -> f32 {{\n    return bitcast<f32>(data[at]);\n}}",
            nu.div_ceil(2)
        );
        s.push_str(&Job::wgsl());
        s.push_str(&SolveLayout::new(nx, nu, horizon).wgsl());
        let generator = mppi::gpu::noise_generator(generator);
        for source in [
            mppi::gpu::MATH,
            mppi::gpu::NOISE,
            generator.as_str(),
            include_str!("rollout.wgsl"),
        ] {
            s.push_str(source);
            s.push('\n');
        }
        for record in parts.records.values() {
            s.push_str(&record.wgsl());
        }
        for source in &parts.sources {
            s.push_str(source);
            s.push('\n');
        }
        s.push_str(&glue(&model, &terms));
        Ok(Self {
            source: s,
            records: parts.records.into_values().collect(),
        })
    }

    /// Checks every record's WGSL layout against its Rust one ([`check_record`]): once per
    /// kernel a backend compiles, not on every assembly (a handle's change assembles anew).
    pub fn check_layouts(&self) -> Result<(), ConfigError> {
        self.records
            .iter()
            .try_for_each(|r| check_record(r).map_err(unsupported))
    }

    /// The assembled WGSL source (also the pipeline cache key).
    pub fn source(&self) -> &str {
        &self.source
    }
}

/// The parts' sources in inclusion order (dependencies first), one per prefix, and their
/// records, one per name.
#[derive(Default)]
struct Parts {
    by_prefix: BTreeMap<String, String>,
    sources: Vec<String>,
    records: BTreeMap<&'static str, RecordLayout>,
}

impl Parts {
    /// Adds `code` of the part described by `what` (and what it requires), returning its prefix.
    fn add(&mut self, what: &str, code: Option<WgslCode>) -> Result<String, ConfigError> {
        let code = code.ok_or_else(|| {
            unsupported(format!(
                "{what} has no GPU form (implement `mppi::gpu::GpuForm` and return it from `gpu`), \
                 or use a CPU backend"
            ))
        })?;
        if !code.is_identifier() {
            return Err(unsupported(format!(
                "{what}: WGSL prefix {:?} is not an identifier outside `mppi*`",
                code.prefix
            )));
        }
        for required in code.requires {
            self.add(
                &format!("{what}, which requires {:?},", required.prefix),
                Some(required),
            )?;
        }
        for record in code.records {
            self.add_record(what, record)?;
        }
        match self.by_prefix.get(code.prefix.as_ref()) {
            Some(source) if *source != code.source => Err(unsupported(format!(
                "{what}: WGSL prefix {:?} is used by two different sources",
                code.prefix
            ))),
            Some(_) => Ok(code.prefix.into_owned()),
            None => {
                self.by_prefix.insert(code.prefix.to_string(), code.source.to_string());
                self.sources.push(code.source.into_owned());
                Ok(code.prefix.into_owned())
            }
        }
    }

    fn add_record(&mut self, what: &str, record: RecordLayout) -> Result<(), ConfigError> {
        match self.records.insert(record.name, record) {
            Some(other) if other != record => Err(unsupported(format!(
                "{what}: two different records are named {:?}",
                record.name
            ))),
            _ => Ok(()),
        }
    }
}

fn unsupported(message: String) -> ConfigError {
    ConfigError::Backend {
        backend: "wgpu".into(),
        message,
    }
}

/// The generated glue the static `main` of rollout.wgsl calls: each call into a part with its
/// data base and device-data base from the data header (see [`write_data`]).
fn glue(model: &str, terms: &[String]) -> String {
    let n = terms.len();
    // Each term's line, after pointing `mppi_device_base` at the term's device data.
    let each = |line: &dyn Fn(usize, &str) -> String| -> String {
        let call =
            |(i, p): (usize, &String)| format!("    mppi_device_base = data[{}u];\n    {}\n", n + 1 + i, line(i, p));
        terms.iter().enumerate().map(call).collect()
    };
    format!(
        "var<private> mppi_acc: array<f32, {slots}>;\n\
         fn mppi_costs_initial() {{\n{initial}}}\n\
         fn mppi_costs_running(t: u32, x: State, u: Control) {{\n{running}}}\n\
         fn mppi_costs_total(x: State) -> f32 {{\n    var total = 0.0f;\n{total}    return total;\n}}\n\
         fn mppi_model_step(x: State, u: Control) -> State {{\n{step}}}\n",
        slots = n.max(1),
        initial = each(&|i, p| format!("mppi_acc[{i}] = {p}_initial(data[{i}u]);")),
        running = each(&|i, p| format!("mppi_acc[{i}] = {p}_running(data[{i}u], t, x, u, mppi_acc[{i}]);")),
        total = each(&|i, p| format!("total += {p}_finish(data[{i}u], {p}_terminal(data[{i}u], x, mppi_acc[{i}]));")),
        step = format_args!(
            "    mppi_device_base = data[{}u];\n    return {model}_step(data[{n}u], x, u, job.dt);\n",
            2 * n + 1
        ),
    )
}

/// Writes the parts' data of one solve. The header holds the base of each cost term and of
/// the dynamics, then the base of each one's device data (`device_bases`, in the same order);
/// then come each part's own records (costs in order, then the dynamics).
pub(crate) fn write_data(problem: &Problem, device_bases: &[u32], data: &mut WgslData) -> Result<(), SolveError> {
    let terms = problem.costs();
    let parts = terms.len() + 1;
    data.clear();
    // Placeholders for the parts' bases, set below as each part starts.
    (0..parts).for_each(|_| data.push(0u32));
    data.extend(device_bases);
    let base = |data: &WgslData| {
        u32::try_from(data.len()).map_err(|_| crate::backend::solve_error("parts' data of 2^32 words or more".into()))
    };
    for (i, term) in terms.iter().enumerate() {
        data.set(i, base(data)?);
        if let Some(gpu) = term.gpu() {
            gpu.write_data(data);
        }
    }
    data.set(terms.len(), base(data)?);
    if let Some(gpu) = problem.dynamics().gpu() {
        gpu.write_data(data);
    }
    Ok(())
}

/// Checks that WGSL lays `record` out exactly as the Rust struct it was declared as: naga's
/// layouter against the `offset_of!` offsets and `size_of` size the record carries.
///
/// ```
/// mppi::wgsl_record! {
///     struct Disc { centre: [f32; 2], radius: f32 }
/// }
/// use mppi::gpu::WgslRecord;
/// mppi_wgpu::kernel::check_record(&Disc::LAYOUT).unwrap();
/// ```
pub fn check_record(record: &RecordLayout) -> Result<(), String> {
    let source = record.wgsl_struct();
    let module = naga::front::wgsl::parse_str(&source).map_err(|e| e.emit_to_string(&source))?;
    let mut layouter = naga::proc::Layouter::default();
    layouter.update(module.to_ctx()).map_err(|e| e.to_string())?;
    let name = record.name;
    let (handle, ty) = module
        .types
        .iter()
        .find(|(_, t)| t.name.as_deref() == Some(name))
        .ok_or_else(|| format!("record {name:?} is not a WGSL struct"))?;
    let naga::TypeInner::Struct { members, .. } = &ty.inner else {
        return Err(format!("record {name:?} is not a WGSL struct"));
    };
    for (wgsl, rust) in members.iter().zip(record.members) {
        if wgsl.offset as usize != rust.offset {
            return Err(format!(
                "record {name:?}: member {:?} is at byte {} in WGSL but {} in Rust",
                rust.name, wgsl.offset, rust.offset
            ));
        }
    }
    let size = layouter[handle].size as usize;
    if members.len() != record.members.len() || size != record.size {
        return Err(format!(
            "record {name:?} has {size} bytes in WGSL but {} in Rust",
            record.size
        ));
    }
    Ok(())
}

/// Parses and validates WGSL with naga, returning its diagnostics on failure.
pub fn validate(source: &str) -> Result<(), String> {
    let module = naga::front::wgsl::parse_str(source).map_err(|e| e.emit_to_string(source))?;
    naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::empty())
        .validate(&module)
        .map(|_| ())
        .map_err(|e| e.emit_to_string(source))
}
