//! The WGSL batched stepper (`shaders/stepper.wgsl`): one dispatch per policy
//! step, one invocation per env looping over the substeps, launched on Burn's
//! own compute client over Burn tensors' buffers. No CPU round trip inside
//! a step, and no copy: each dispatch reads the state and writes the next
//! one into a buffer of its own; [`GpuStepper::upload`] and
//! [`GpuStepper::download`] are the only transfers. On lavapipe, whose compiler ends an invocation's loops after
//! 65,535 trips in all, a policy step is split into as few dispatches as
//! keep each under that budget ([`GpuLayout::loop_trips_per_substep`]).

use std::hash::{DefaultHasher, Hash, Hasher};
use std::sync::{Arc, Mutex};

use burn::backend::wgpu::{
    into_contiguous, CubeDim, CubeTensor, KernelSource, SourceKernel, SourceTemplate,
};
use burn::backend::Wgpu;
use burn::cubecl::prelude::{ExecutionMode, KernelId};
use burn::cubecl::server::KernelArguments;
use burn::cubecl::CubeCount;
use burn::tensor::{Device, Shape, Tensor, TensorData};

use super::layout::{GpuLayout, KernelVariant};
use super::shader_source::compose;
use crate::model::RobotModel;
use crate::physics::{Actuators, BatchState, EnvParams, SimParams};
use crate::terrain::Heightfield;

/// Invocations (envs) per workgroup unless [`GpuStepper::with_kernel`]
/// asks for another size.
pub const DEFAULT_WORKGROUP: u32 = 64;

/// Largest workgroup: WebGPU's default `maxComputeWorkgroupSizeX` and
/// `maxComputeInvocationsPerWorkgroup`.
pub const MAX_WORKGROUP: u32 = 256;

/// Workgroups one dispatch may have along x (WebGPU's default limit).
const MAX_GROUPS: usize = 65_535;

/// The composed stepper shader for one robot layout and workgroup size.
struct StepperKernel {
    source: Arc<str>,
    hash: u64,
    workgroup: u32,
}

impl KernelSource for StepperKernel {
    fn source(&self) -> SourceTemplate {
        SourceTemplate::new(self.source.to_string())
    }
    /// Unchecked: wgpu compiles the shader without naga's loop bounding (a
    /// counter and a branch in every loop, against infinite loops; cubecl
    /// turns off its bounds checks in either mode). Every loop of the
    /// kernel is bounded by a layout constant or by a validated parameter
    /// (`sim.decimation` ≤ 100, `sim.contact.iterations` ≤ 1000), and every
    /// index stays inside the buffers [`GpuStepper`] allocates.
    fn id(&self) -> KernelId {
        KernelId::new::<Self>()
            .info(self.hash)
            .cube_dim(CubeDim::new_1d(self.workgroup).0)
            .mode(ExecutionMode::Unchecked)
    }
    fn lang(&self) -> &'static str {
        "wgsl"
    }
}

/// Per-env buffers on the device, field-major `[fields, num_envs]`.
pub struct GpuState {
    /// Positions and velocities, `[state_width, num_envs]`.
    pub state: Tensor<2>,
    /// Friction, restitution, motor strength, mass scale, payload, gravity
    /// offset and per-body mass scales (`layout::env_param`),
    /// `[env_param_rows, num_envs]`.
    pub env_params: Tensor<2>,
    /// Torques, contact forces, fault flags, `[out_width, num_envs]`.
    pub out: Tensor<2>,
}

/// The WGSL stepper for one robot, terrain and env count.
pub struct GpuStepper {
    /// Buffer sizes.
    pub layout: GpuLayout,
    /// The device the tensors live on.
    pub device: Device,
    /// Number of envs.
    pub num_envs: usize,
    /// Invocations (envs) per workgroup.
    pub workgroup: u32,
    /// How the kernel reads the model.
    pub variant: KernelVariant,
    source: Arc<str>,
    hash: u64,
    /// The packed model for [`KernelVariant::Generic`].
    model: Option<Tensor<1>>,
    /// The parameters of each dispatch of a policy step (their substep
    /// counts add up to the decimation).
    dispatches: Vec<Tensor<1>>,
    /// The parameters with zero substeps, for [`GpuStepper::kinematics`].
    kinematics_params: Tensor<1>,
    heights: Tensor<1>,
    /// The buffers the kernel writes, see [`Self::output_buffer`].
    outputs: Mutex<OutputBuffers>,
}

/// The buffers the kernel writes (next states and outputs) with their
/// shapes, and how many were ever allocated.
#[derive(Default)]
struct OutputBuffers {
    kept: Vec<(Shape, CubeTensor)>,
    allocated: usize,
}

fn cube<const D: usize>(t: Tensor<D>) -> CubeTensor {
    let c = t
        .without_autodiff()
        .try_into_primitive::<Wgpu>()
        .expect("pronk tensors live on a wgpu device");
    into_contiguous(c)
}

fn upload1(v: Vec<f32>, device: &Device) -> Tensor<1> {
    let n = v.len();
    Tensor::<1>::from_data(TensorData::new(v, [n]), device)
}

/// Substeps of each dispatch of a policy step: all of them at once, or on
/// lavapipe as many per dispatch as its loop budget allows (an error where
/// one substep alone exceeds it).
fn substep_chunks(
    layout: &GpuLayout,
    sim: &SimParams,
    lavapipe: bool,
) -> Result<Vec<usize>, String> {
    const BUDGET: u64 = 65_535;
    // Loading, checking and writing back the env, outside the substeps.
    const OUTSIDE: u64 = 256;
    let d = sim.decimation;
    if !lavapipe || d == 0 {
        return Ok(vec![d]);
    }
    let per = layout.loop_trips_per_substep(sim.contact.iterations as u32);
    if per + OUTSIDE > BUDGET {
        return Err(format!(
            "lavapipe stops a shader's loops after {BUDGET} trips; one substep with \
             `sim.contact.iterations = {}` may need {per}: lower it",
            sim.contact.iterations
        ));
    }
    let k = (((BUDGET - OUTSIDE) / per) as usize).clamp(1, d);
    let mut chunks = vec![k; d / k];
    if d % k > 0 {
        chunks.push(d % k);
    }
    Ok(chunks)
}

/// Copy a device tensor to the host.
fn read(t: &Tensor<2>) -> Result<Vec<f32>, String> {
    let data = t
        .clone()
        .try_into_data()
        .map_err(|e| format!("reading the device state: {e:?}"))?;
    data.try_to_vec::<f32>()
        .map_err(|e| format!("reading the device state: {e:?}"))
}

/// Largest env count one dispatch covers with `workgroup` envs per group.
pub fn max_envs(workgroup: u32) -> usize {
    MAX_GROUPS * workgroup as usize
}

/// Refuse `num_envs` envs whose widest per-env buffer (state, outputs or
/// env parameters) would pass the storage-binding limit of the adapter
/// behind `device` (lavapipe's is 128 MiB), naming the largest count that
/// fits, before anything is allocated.
pub fn check_envs_fit(model: &RobotModel, num_envs: usize, device: &Device) -> Result<(), String> {
    let l = GpuLayout::new(model);
    let per_env = 4 * l.state_width().max(l.out_width()).max(l.env_param_rows()) as u64;
    let limits = super::device::probe().max_binding;
    let lavapipe = super::device::is_lavapipe(&device.clone().without_autodiff());
    let limit = if lavapipe { limits.1 } else { limits.0 };
    match limit {
        Some(limit) if per_env * num_envs as u64 > limit => Err(format!(
            "{num_envs} envs would need {:.1} MB in the WGSL stepper's widest buffer ({per_env} B per \
             env), over this adapter's storage-binding limit of {:.1} MB; at most {} envs fit",
            (per_env * num_envs as u64) as f64 / 1e6,
            limit as f64 / 1e6,
            limit / per_env
        )),
        _ => Ok(()),
    }
}

impl GpuStepper {
    /// Compose the shader and upload the model, parameters and terrain, with
    /// [`DEFAULT_WORKGROUP`] envs per workgroup and the default kernel.
    pub fn new(
        model: &RobotModel,
        acts: &Actuators,
        terrain: &Heightfield,
        sim: &SimParams,
        num_envs: usize,
        device: &Device,
    ) -> Result<Self, String> {
        let kernel = (DEFAULT_WORKGROUP, KernelVariant::default());
        Self::with_kernel(model, acts, terrain, sim, num_envs, device, kernel)
    }

    /// [`Self::new`] with the kernel `(workgroup, variant)`: `workgroup`
    /// envs (invocations) per workgroup, 1 to [`MAX_WORKGROUP`], which
    /// changes only how the envs are grouped on the device, never an env's
    /// result; `variant` only where the model's words come from (results
    /// agree to f32 rounding: the driver may fold constants).
    pub fn with_kernel(
        model: &RobotModel,
        acts: &Actuators,
        terrain: &Heightfield,
        sim: &SimParams,
        num_envs: usize,
        device: &Device,
        (workgroup, variant): (u32, KernelVariant),
    ) -> Result<Self, String> {
        if model.num_joints() == 0 {
            return Err("the WGSL stepper needs a robot with at least one joint".into());
        }
        if !(1..=MAX_WORKGROUP).contains(&workgroup) {
            return Err(format!(
                "workgroup size {workgroup}: the WGSL stepper takes 1 to {MAX_WORKGROUP}"
            ));
        }
        let max_envs = max_envs(workgroup);
        if num_envs == 0 || num_envs > max_envs {
            return Err(format!(
                "the WGSL stepper takes 1 to {max_envs} envs at workgroup size {workgroup}, got {num_envs}"
            ));
        }
        check_envs_fit(model, num_envs, device)?;
        let layout = GpuLayout::new(model);
        let chunks = substep_chunks(
            &layout,
            sim,
            super::device::is_lavapipe(&device.clone().without_autodiff()),
        )?;
        let packed = layout.pack_model(model, acts);
        let source = compose(
            "stepper.wgsl",
            &layout.wgsl_prelude(workgroup, variant, &packed),
        )?;
        let mut h = DefaultHasher::new();
        source.hash(&mut h);
        let device = device.clone().without_autodiff();
        let with_substeps = |decimation: usize| {
            let sim = SimParams {
                decimation,
                ..sim.clone()
            };
            layout.pack_params(&sim, acts, terrain, num_envs, model.fixed_base)
        };
        Ok(Self {
            layout,
            num_envs,
            workgroup,
            variant,
            hash: h.finish(),
            source: source.into(),
            model: (variant == KernelVariant::Generic).then(|| upload1(packed, &device)),
            dispatches: chunks
                .iter()
                .map(|&k| upload1(with_substeps(k), &device))
                .collect(),
            kinematics_params: upload1(with_substeps(0), &device),
            heights: upload1(terrain.heights.clone(), &device),
            outputs: Mutex::default(),
            device,
        })
    }

    /// Copy a CPU batch and its env parameters to the device.
    pub fn upload(&self, batch: &BatchState, params: &EnvParams) -> GpuState {
        let n = self.num_envs;
        assert_eq!(batch.num_envs, n, "batch size must match the stepper");
        let sw = self.layout.state_width() as usize;
        let state = Tensor::<2>::from_data(
            TensorData::new(self.layout.pack_state(batch), [sw, n]),
            &self.device,
        );
        let ep = self.layout.pack_env_params(params);
        let env_params = Tensor::<2>::from_data(
            TensorData::new(ep, [self.layout.env_param_rows() as usize, n]),
            &self.device,
        );
        let ow = self.layout.out_width() as usize;
        let out = self.layout.pack_out(batch);
        let out = Tensor::<2>::from_data(TensorData::new(out, [ow, n]), &self.device);
        GpuState {
            state,
            env_params,
            out,
        }
    }

    /// Joint targets `[num_envs, num_joints]` (env-major, as the CPU stepper
    /// takes them) as a device tensor `[num_joints, num_envs]`.
    pub fn targets(&self, targets: &[f32]) -> Tensor<2> {
        let n = self.num_envs;
        let nj = self.layout.nj as usize;
        let mut t = vec![0.0f32; n * nj];
        for e in 0..n {
            for j in 0..nj {
                t[j * n + e] = targets[e * nj + j];
            }
        }
        Tensor::<2>::from_data(TensorData::new(t, [nj, n]), &self.device)
    }

    /// Advance every env by one policy step towards `targets`
    /// (`[num_joints, num_envs]`, on the device): one kernel dispatch (on
    /// lavapipe, [`Self::dispatches_per_step`]).
    pub fn step(&self, st: &mut GpuState, targets: &Tensor<2>) {
        for params in &self.dispatches {
            self.launch(st, targets, params);
        }
    }

    /// Kernel dispatches per policy step: 1 on a GPU.
    pub fn dispatches_per_step(&self) -> usize {
        self.dispatches.len()
    }

    /// Recompute the sphere positions and velocities from the state (the
    /// same kernel with zero substeps; torques and forces read zero).
    pub fn kinematics(&self, st: &mut GpuState) {
        let zeros = Tensor::<2>::zeros([self.layout.nj as usize, self.num_envs], &self.device);
        self.launch(st, &zeros, &self.kinematics_params);
    }

    /// One dispatch over `st`: the kernel reads the state and outputs and
    /// writes the next ones into new buffers (ping-pong, no copy), which
    /// become `st`'s; tensors the caller took before (clones, views) keep
    /// their values.
    fn launch(&self, st: &mut GpuState, targets: &Tensor<2>, params: &Tensor<1>) {
        let state = cube(st.state.clone());
        let out = cube(st.out.clone());
        let state_next = self.output_buffer(&state, &st.state);
        let out_next = self.output_buffer(&state, &st.out);
        let params = cube(params.clone());
        let heights = cube(self.heights.clone());
        let targets = cube(targets.clone());
        let env_params = cube(st.env_params.clone());
        let kernel = StepperKernel {
            source: self.source.clone(),
            hash: self.hash,
            workgroup: self.workgroup,
        };
        let groups = (self.num_envs as u32).div_ceil(self.workgroup);
        let mut args = KernelArguments::new()
            .with_buffer(params.handle.clone().binding())
            .with_buffer(heights.handle.clone().binding())
            .with_buffer(state.handle.clone().binding())
            .with_buffer(targets.handle.clone().binding())
            .with_buffer(env_params.handle.clone().binding())
            .with_buffer(out.handle.clone().binding())
            .with_buffer(state_next.handle.clone().binding())
            .with_buffer(out_next.handle.clone().binding());
        let model = self.model.as_ref().map(|m| cube(m.clone()));
        if let Some(model) = &model {
            args = args.with_buffer(model.handle.clone().binding());
        }
        state.client.launch(
            Box::new(SourceKernel::new(kernel, CubeDim::new_1d(self.workgroup))),
            CubeCount::Static(groups, 1, 1),
            args,
        );
        st.state = Tensor::from_primitive::<Wgpu>(state_next);
        st.out = Tensor::from_primitive::<Wgpu>(out_next);
    }

    /// How many device buffers the stepper has allocated for the kernel to
    /// write: four once two steps have run (the state and outputs of a step
    /// and of the one before, which the next step reuses), more only where
    /// the caller held tensors of older steps.
    pub fn output_allocations(&self) -> usize {
        self.outputs
            .lock()
            .expect("the stepper's output list")
            .allocated
    }

    /// A buffer shaped like `like` for the kernel to write: each in a device
    /// allocation of its own outside Burn's pools (cubecl's dedicated
    /// allocation, through `on`'s client), so that the kernel binds every
    /// other buffer read-only (wgpu tracks usage per buffer and refuses one
    /// bound read-only and read-write in a dispatch; a pooled tensor may
    /// share its buffer with others). One that nothing outside this list
    /// holds any more (the state before last, unless the caller kept it) is
    /// reused, and the list drops the other free ones: no allocation per
    /// step.
    fn output_buffer(&self, on: &CubeTensor, like: &Tensor<2>) -> CubeTensor {
        let shape = like.shape();
        let mut own = self.outputs.lock().expect("the stepper's output list");
        let free = |(s, t): &(Shape, CubeTensor)| *s == shape && t.can_mut();
        let buffer = match own.kept.iter().position(free) {
            Some(i) => own.kept.swap_remove(i).1,
            None => {
                own.allocated += 1;
                on.client.memory_dedicated_allocation(
                    (shape.clone(), self.device.clone()),
                    |(shape, device)| cube(Tensor::<2>::empty(shape, &device)),
                )
            }
        };
        own.kept.retain(|e| !free(e));
        own.kept.push((shape, buffer.clone()));
        buffer
    }

    /// Copy the device state back into a CPU batch (positions, velocities,
    /// torques, contact forces, fault flags).
    pub fn download(&self, st: &GpuState, batch: &mut BatchState) -> Result<(), String> {
        let state = read(&st.state)?;
        let out = read(&st.out)?;
        self.layout.unpack(&state, &out, batch);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Robot;

    fn a1_layout() -> GpuLayout {
        GpuLayout::new(&Robot::load("a1").unwrap().model)
    }

    fn sim(decimation: usize, iterations: usize) -> SimParams {
        let mut s = SimParams {
            decimation,
            ..SimParams::default()
        };
        s.contact.iterations = iterations;
        s
    }

    /// The stepper kernel compiles without the runtime's loop bounding.
    #[test]
    fn the_stepper_kernel_runs_unchecked() {
        let kernel = StepperKernel {
            source: "".into(),
            hash: 0,
            workgroup: DEFAULT_WORKGROUP,
        };
        assert_eq!(kernel.id().mode, ExecutionMode::Unchecked);
    }

    #[test]
    fn a_gpu_step_is_one_dispatch() {
        assert_eq!(
            substep_chunks(&a1_layout(), &sim(10, 12), false),
            Ok(vec![10])
        );
    }

    /// With its body, sphere and joint loops unrolled, a substep of 12
    /// sweeps is 13 loop trips, so lavapipe too runs a policy step in one
    /// dispatch unless the sweeps and substeps are many; the dispatches add
    /// up to the decimation.
    #[test]
    fn lavapipe_steps_are_split_under_the_loop_budget() {
        let l = a1_layout();
        assert_eq!(l.loop_trips_per_substep(12), 13);
        assert_eq!(substep_chunks(&l, &sim(10, 12), true), Ok(vec![10]));
        assert_eq!(substep_chunks(&l, &sim(100, 1000), true), Ok(vec![65, 35]));
        assert_eq!(substep_chunks(&l, &sim(4, 30_000), true), Ok(vec![2, 2]));
        let e = substep_chunks(&l, &sim(4, 70_000), true).unwrap_err();
        assert!(e.contains("sim.contact.iterations = 70000"), "{e}");
    }
}
