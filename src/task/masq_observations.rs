//! MASQ's observations (Liu et al., Section IV-B): each leg is an agent
//! that sees 35 numbers, and the centralised critic sees the 73-number
//! global observation.
//!
//! Agent `l` (legs FL, FR, RL, RR; joints `3l..3l+3`): its motor positions
//! (3), motor speeds (3), previous actions `a_{t−1}` (3) and actions `a_t`
//! (3), its gait director `T_l(t)` (1), projected gravity (3), the command
//! (15), body speeds (3) and its agent identifier (1). Global: all 12
//! positions, speeds, previous actions and actions, the 4 directors,
//! gravity, command and body speeds. The paper's identifier is "a one-hot
//! encoding in R¹"; a one-hot vector of one entry cannot tell four agents
//! apart, so the `masq` preset uses the leg index scaled to
//! `l / 3 ∈ {0, ⅓, ⅔, 1}`, and `masq_one_hot` a 4-way one-hot vector
//! (38 numbers per agent): [`AgentId`].

use burn::tensor::{Device, Tensor};

use super::observation_config::AgentId;
use super::ObsNoise;
use super::ObsScales;

/// Width of one agent's observation with the scalar identifier.
pub const AGENT_OBS: usize = 35;

/// Width of one agent's observation with identifier `id`.
pub fn agent_obs_width(id: AgentId) -> usize {
    AGENT_OBS - 1 + id_width(id)
}

fn id_width(id: AgentId) -> usize {
    match id {
        AgentId::Scalar => 1,
        AgentId::OneHot => LEGS,
    }
}
/// Width of the global observation.
pub const GLOBAL_OBS: usize = 73;
/// Width of the command vector.
pub const COMMAND: usize = 15;

/// Legs (agents) and joints per leg.
const LEGS: usize = 4;
const PER_LEG: usize = 3;

/// What both observations are built from, each `[N, ·]`.
#[derive(Clone, Debug)]
pub struct MasqInputs {
    /// Joint positions relative to the standing pose `[N, 12]`.
    pub joint_pos: Tensor<2>,
    /// Joint velocities `[N, 12]`.
    pub joint_vel: Tensor<2>,
    /// Actions of the step before the last `[N, 12]`.
    pub prev_actions: Tensor<2>,
    /// Last actions `[N, 12]`.
    pub actions: Tensor<2>,
    /// Gait directors per leg `[N, 4]`.
    pub director: Tensor<2>,
    /// Gravity in the base frame `[N, 3]`.
    pub gravity: Tensor<2>,
    /// Command `[N, 15]`.
    pub command: Tensor<2>,
    /// Base linear velocity, base frame `[N, 3]`.
    pub body_vel: Tensor<2>,
}

/// The critic's global observation `[N, 73]`.
pub fn masq_global_obs(i: &MasqInputs) -> Tensor<2> {
    Tensor::cat(
        vec![
            i.joint_pos.clone(),
            i.joint_vel.clone(),
            i.prev_actions.clone(),
            i.actions.clone(),
            i.director.clone(),
            i.gravity.clone(),
            i.command.clone(),
            i.body_vel.clone(),
        ],
        1,
    )
}

/// Agent identifier of leg `l`, `l / 3`.
pub fn agent_id(l: usize) -> f32 {
    l as f32 / (LEGS - 1) as f32
}

/// Leg `l`'s identifier columns `[N, 1]` (scalar) or `[N, 4]` (one-hot).
fn id_columns(id: AgentId, l: usize, n: usize, device: &Device) -> Tensor<2> {
    match id {
        AgentId::Scalar => Tensor::<2>::full([n, 1], agent_id(l), device),
        AgentId::OneHot => {
            let row: Vec<f32> = (0..LEGS).map(|k| if k == l { 1.0 } else { 0.0 }).collect();
            Tensor::<1>::from_floats(row.as_slice(), device)
                .reshape([1, LEGS])
                .repeat_dim(0, n)
        }
    }
}

/// The four agents' observations side by side, `[N, 4·w]` with `w` =
/// [`agent_obs_width`] (35 with the scalar identifier; columns
/// `w l .. w l + w` are leg `l`'s), so `reshape([4·N, w])` gives one row
/// per agent for the shared actor (row `4 e + l`), whose `[4·N, 3]` actions
/// reshape back into the robot's `[N, 12]`.
pub fn masq_agent_obs(i: &MasqInputs, id: AgentId) -> Tensor<2> {
    let n = i.joint_pos.dims()[0];
    let device: Device = i.joint_pos.device();
    let legs = (0..LEGS)
        .map(|l| {
            let leg = |t: &Tensor<2>| t.clone().narrow(1, PER_LEG * l, PER_LEG);
            Tensor::cat(
                vec![
                    leg(&i.joint_pos),
                    leg(&i.joint_vel),
                    leg(&i.prev_actions),
                    leg(&i.actions),
                    i.director.clone().narrow(1, l, 1),
                    i.gravity.clone(),
                    i.command.clone(),
                    i.body_vel.clone(),
                    id_columns(id, l, n, &device),
                ],
                1,
            )
        })
        .collect();
    Tensor::cat(legs, 1)
}

/// Half-widths of the uniform noise on the agents' observations (`agents`
/// with identifier `Some(id)`, `[4·w]`) or the global one (`None`, `[73]`):
/// the joint, gravity and body-speed slots get legged_gym's noise;
/// actions, directors, commands and identifiers none.
pub fn masq_noise(agents: Option<AgentId>, noise: &ObsNoise, k: &ObsScales) -> Vec<f32> {
    let l = if noise.enabled { noise.level } else { 0.0 };
    let legs = if agents.is_some() { 1 } else { LEGS };
    let block = |v: &mut Vec<f32>| {
        v.extend(std::iter::repeat_n(
            noise.dof_pos * l * k.dof_pos,
            PER_LEG * legs,
        ));
        v.extend(std::iter::repeat_n(
            noise.dof_vel * l * k.dof_vel,
            PER_LEG * legs,
        ));
        v.extend(std::iter::repeat_n(0.0, 2 * PER_LEG * legs + legs));
        v.extend([noise.gravity * l; 3]);
        v.extend([0.0; COMMAND]);
        v.extend([noise.lin_vel * l * k.lin_vel; 3]);
    };
    let mut v = Vec::new();
    if let Some(id) = agents {
        for _ in 0..LEGS {
            block(&mut v);
            v.extend(std::iter::repeat_n(0.0, id_width(id)));
        }
    } else {
        block(&mut v);
    }
    v
}
