//! Either stepper behind one tensor interface, so the task layer above it
//! is written once: the state, per-env parameters and outputs are Burn
//! tensors in the shared field-major layout ([`crate::gpu::layout`]) on the
//! simulation's device. On wgpu the WGSL kernel updates them in place (one
//! dispatch per policy step, nothing leaves the device); on the CPU the Rust
//! stepper reads and writes the `flex` tensors' host data. With
//! `sim.engine = "rapier"` (CPU only) rapier3d steps the envs instead and
//! the CPU stepper only computes the contact spheres' kinematics.

use burn::tensor::{Bool, Device, Tensor, TensorData};

use crate::gpu::Selected;
use crate::gpu::{GpuLayout, GpuState, GpuStepper};
use crate::model::Robot;
use crate::physics::{Actuators, BatchState, CpuStepper, EnvParams, PhysicsEngine, SimParams};
#[cfg(feature = "rapier")]
use crate::rapier::RapierEngine;
use crate::terrain::Heightfield;

enum Engine {
    Cpu {
        stepper: CpuStepper,
        batch: BatchState,
    },
    Wgpu(GpuStepper),
    /// rapier3d steps the envs; `stepper` gives the spheres' kinematics.
    #[cfg(feature = "rapier")]
    Rapier {
        rapier: Box<RapierEngine>,
        stepper: CpuStepper,
        batch: BatchState,
    },
}

/// The physics of `num_envs` envs of one robot on one device.
pub struct Simulator {
    engine: Engine,
    /// State `[state_width, N]`, env parameters `[env_param_rows, N]` and
    /// outputs (torques, contact forces, fault flags) `[out_width, N]`.
    pub tensors: GpuState,
    /// Buffer layout.
    pub layout: GpuLayout,
    /// Where the tensors live (`flex` for the CPU stepper).
    pub device: Device,
    /// Number of envs.
    pub num_envs: usize,
}

fn host(t: &Tensor<2>) -> Vec<f32> {
    t.clone()
        .into_data()
        .convert::<f32>()
        .try_to_vec()
        .expect("f32 tensor data")
}

/// The CPU stepper's inputs from the `flex` tensors: state and outputs into
/// `batch`, and the env parameters.
fn load_batch(layout: &GpuLayout, t: &GpuState, batch: &mut BatchState) -> EnvParams {
    layout.unpack(&host(&t.state), &host(&t.out), batch);
    layout.unpack_env_params(&host(&t.env_params), batch.num_envs)
}

/// `batch`'s outputs (and, with `state`, its state) into the `flex`
/// tensors.
fn store_batch(
    layout: &GpuLayout,
    batch: &BatchState,
    dev: &Device,
    t: &mut GpuState,
    state: bool,
) {
    if state {
        t.state = tensor2(layout.pack_state(batch), layout.state_width(), dev);
    }
    t.out = tensor2(layout.pack_out(batch), layout.out_width(), dev);
}

impl Simulator {
    /// All envs standing at the origin with nominal parameters, driven by
    /// `acts`; the caller resets them to where they start.
    pub fn new(
        robot: &Robot,
        acts: Actuators,
        terrain: &Heightfield,
        sim: &SimParams,
        num_envs: usize,
        device: &Selected,
    ) -> Result<Self, String> {
        let h = robot.defaults.stand.base_height;
        let batch = BatchState::new(&robot.model, num_envs, &robot.standing_state(h));
        let params = EnvParams::uniform(num_envs, 1.0);
        let layout = GpuLayout::new(&robot.model);
        let (engine, tensors, device) = match device {
            Selected::Wgpu(..) if sim.engine == PhysicsEngine::Rapier => {
                return Err(
                    "key `sim.engine = \"rapier\"` runs on the CPU: use `--device cpu`".into(),
                )
            }
            Selected::Cpu => {
                let dev = Device::flex();
                let t = GpuState {
                    state: tensor2(layout.pack_state(&batch), layout.state_width(), &dev),
                    env_params: tensor2(
                        layout.pack_env_params(&params),
                        layout.env_param_rows(),
                        &dev,
                    ),
                    out: tensor2(layout.pack_out(&batch), layout.out_width(), &dev),
                };
                let stepper = CpuStepper::new(
                    robot.model.clone(),
                    acts.clone(),
                    terrain.clone(),
                    sim.clone(),
                );
                let engine = match sim.engine {
                    PhysicsEngine::Pronk => Engine::Cpu { stepper, batch },
                    #[cfg(feature = "rapier")]
                    PhysicsEngine::Rapier => Engine::Rapier {
                        rapier: Box::new(RapierEngine::new(
                            &robot.model,
                            acts,
                            terrain,
                            sim,
                            &batch,
                            &params,
                        )),
                        stepper,
                        batch,
                    },
                    #[cfg(not(feature = "rapier"))]
                    PhysicsEngine::Rapier => {
                        return Err(
                            "key `sim.engine = \"rapier\"` needs the `rapier` feature".into()
                        )
                    }
                };
                (engine, t, dev)
            }
            Selected::Wgpu(dev, _) => {
                let stepper = GpuStepper::new(&robot.model, &acts, terrain, sim, num_envs, dev)?;
                let t = stepper.upload(&batch, &params);
                let dev = stepper.device.clone();
                (Engine::Wgpu(stepper), t, dev)
            }
        };
        Ok(Self {
            engine,
            tensors,
            layout,
            device,
            num_envs,
        })
    }

    /// Advance every env one policy step towards targets `[N, nj]` (joint
    /// angles in rad, or foot positions in m under Cartesian PD).
    pub fn step(&mut self, targets: Tensor<2>) {
        match &mut self.engine {
            Engine::Wgpu(stepper) => stepper.step(&mut self.tensors, &targets.transpose()),
            Engine::Cpu { stepper, batch } => {
                let params = load_batch(&self.layout, &self.tensors, batch);
                stepper.step(batch, &params, &host(&targets));
                store_batch(&self.layout, batch, &self.device, &mut self.tensors, true);
            }
            #[cfg(feature = "rapier")]
            Engine::Rapier {
                rapier,
                stepper,
                batch,
            } => {
                let params = load_batch(&self.layout, &self.tensors, batch);
                rapier.step(batch, &params, &host(&targets));
                let (tau, forces) = (batch.joint_torque.clone(), batch.contact_force.clone());
                stepper.kinematics(batch, &params);
                batch.joint_torque = tau;
                batch.contact_force = forces;
                store_batch(&self.layout, batch, &self.device, &mut self.tensors, true);
            }
        }
    }

    /// Recompute the contact spheres' positions and velocities of the envs
    /// in `mask` (`[N]`) from their state (after [`Self::set_envs`], which
    /// cleared their outputs); their torques and contact forces read zero
    /// until the next step, and the other envs' outputs are kept.
    pub fn refresh_kinematics(&mut self, mask: Tensor<1, Bool>) {
        let before = self.tensors.out.clone();
        match &mut self.engine {
            Engine::Wgpu(stepper) => stepper.kinematics(&mut self.tensors),
            #[cfg(feature = "rapier")]
            Engine::Rapier { stepper, batch, .. } => {
                let params = load_batch(&self.layout, &self.tensors, batch);
                stepper.kinematics(batch, &params);
                store_batch(&self.layout, batch, &self.device, &mut self.tensors, false);
            }
            Engine::Cpu { stepper, batch } => {
                let params = load_batch(&self.layout, &self.tensors, batch);
                stepper.kinematics(batch, &params);
                store_batch(&self.layout, batch, &self.device, &mut self.tensors, false);
            }
        }
        let (w, n) = (self.layout.out_width() as usize, self.num_envs);
        let rows = mask.reshape([1, n]).expand([w, n]);
        self.tensors.out = before.mask_where(rows, self.tensors.out.clone());
    }

    /// Replace the state `[state_width, N]` and env parameters
    /// `[env_param_rows, N]` of the envs in `mask` (`[N]`) and clear their
    /// outputs (fault flags included); the other envs are untouched.
    pub fn set_envs(&mut self, mask: Tensor<1, Bool>, state: Tensor<2>, env_params: Tensor<2>) {
        let t = &mut self.tensors;
        let n = self.num_envs;
        let rows = |w: u32| mask.clone().reshape([1, n]).expand([w as usize, n]);
        t.state = t
            .state
            .clone()
            .mask_where(rows(self.layout.state_width()), state);
        t.env_params = t
            .env_params
            .clone()
            .mask_where(rows(self.layout.env_param_rows()), env_params);
        t.out = t.out.clone().mask_fill(rows(self.layout.out_width()), 0.0);
        #[cfg(feature = "rapier")]
        if let Engine::Rapier { rapier, batch, .. } = &mut self.engine {
            let params = load_batch(&self.layout, &self.tensors, batch);
            let envs: Vec<usize> = mask
                .into_data()
                .convert::<bool>()
                .try_to_vec::<bool>()
                .expect("bool mask")
                .iter()
                .enumerate()
                .filter_map(|(e, &m)| m.then_some(e))
                .collect();
            rapier.set_envs(&envs, batch, &params);
        }
    }

    /// Envs flagged as faulted (held at their last good state), `[N]`.
    pub fn faulted(&self) -> Tensor<1, Bool> {
        let fault = self.layout.out_width() as usize - 1;
        self.tensors
            .out
            .clone()
            .narrow(0, fault, 1)
            .reshape([self.num_envs])
            .not_equal_elem(0.0)
    }

    /// Joint torques of the last substep, `[N, nj]`.
    pub fn torques(&self) -> Tensor<2> {
        self.tensors
            .out
            .clone()
            .narrow(0, 0, self.layout.nj as usize)
            .transpose()
    }

    /// World contact force on each sphere, `[N, 3 · nc]` (sphere-major).
    pub fn contact_forces(&self) -> Tensor<2> {
        self.out_spheres(0)
    }

    /// World position of each contact sphere's centre after the last step,
    /// `[N, 3 · nc]` (sphere-major; zero for envs reset since).
    pub fn sphere_positions(&self) -> Tensor<2> {
        self.out_spheres(1)
    }

    /// World velocity of each contact sphere's centre after the last step,
    /// `[N, 3 · nc]` (sphere-major; zero for envs reset since).
    pub fn sphere_velocities(&self) -> Tensor<2> {
        self.out_spheres(2)
    }

    /// The `k`-th block of `3 · nc` output rows after the torques, `[N, 3 · nc]`.
    fn out_spheres(&self, k: usize) -> Tensor<2> {
        let nj = self.layout.nj as usize;
        let nc3 = 3 * self.layout.nc as usize;
        self.tensors
            .out
            .clone()
            .narrow(0, nj + k * nc3, nc3)
            .transpose()
    }
}

fn tensor2(v: Vec<f32>, rows: u32, dev: &Device) -> Tensor<2> {
    let n = v.len() / rows as usize;
    Tensor::<2>::from_data(TensorData::new(v, [rows as usize, n]), dev)
}
