//! `pronk export --run DIR [--checkpoint N] --onnx FILE`: a trained
//! actor as an ONNX model — PPO's (MLP, or rsl_rl's GRU or LSTM then MLP
//! with the states as explicit inputs and outputs), MAPPO's shared actor,
//! SAC's `tanh(μ)`, Margolis' teacher or student (latent module, then the
//! body) — its observation normaliser folded in; output = the
//! deterministic action that `play` and `eval` run; and beside it `FILE.json`, what a deployment needs: the
//! observation's slots and scales, the action scale and clip, default
//! joint positions, joint order by URDF name, PD gains, policy and physics
//! steps.

use std::path::{Path, PathBuf};

use crate::config::Config;
use crate::gpu::Selected;
use crate::learn::actor_critic::MappoLayers;
use crate::learn::checkpoint::CheckpointState;
use crate::learn::mlp::Activation;
use crate::learn::teacher_student::LatentInput;
use crate::learn::Sac;
use crate::learn::{checkpoint, ActorCritic, Algorithm, Normalizer, Ppo};
use crate::model::Robot;
use crate::physics::MotorModel;
use crate::record::onnx_model::{
    first_outputs, fold_normalizer, latent_policy_model, mappo_model, mlp_model, rnn_mlp_model,
    DenseLayer, LatentPolicy, LayerNormSpec, MappoActor, OnnxActivation, RnnCell, RnnLayer,
};
use crate::task::observations::{obs_slots, obs_width};
use crate::task::robot_overrides::{apply_control, apply_init};
use crate::task::VecEnv;
use burn::nn::{GateController, LayerNorm};

/// Arguments of `pronk export`.
#[derive(Clone, Debug, clap::Args)]
pub struct ExportArgs {
    /// The run directory.
    #[arg(long)]
    pub run: PathBuf,
    /// Which checkpoint (its iteration); default the newest.
    #[arg(long)]
    pub checkpoint: Option<usize>,
    /// Write the ONNX model here (must not exist); the deployment JSON goes
    /// beside it as `FILE.json`.
    #[arg(long)]
    pub onnx: PathBuf,
}

/// What was written.
#[derive(Clone, Debug, serde::Serialize)]
pub struct ExportReport {
    /// The ONNX file.
    pub onnx: PathBuf,
    /// The deployment JSON.
    pub json: PathBuf,
    /// The checkpoint exported.
    pub checkpoint: PathBuf,
    /// Observation and action widths.
    pub num_obs: usize,
    /// See `num_obs`.
    pub num_actions: usize,
}

fn host(t: burn::tensor::Tensor<2>) -> Vec<f32> {
    t.into_data().convert::<f32>().try_to_vec().expect("f32")
}

/// `pronk export`.
pub fn run(args: &ExportArgs) -> Result<ExportReport, String> {
    let json = PathBuf::from(format!("{}.json", args.onnx.display()));
    for p in [&args.onnx, &json] {
        crate::json_file::check_target(p)?;
    }
    let mut cfg = Config::load(&args.run.join("config.toml"))?;
    let ckpt = checkpoint::numbered_or_newest(&args.run, args.checkpoint)?;
    cfg.env.num_envs = 1;
    let env = VecEnv::new(&cfg.env, &Selected::Cpu)?;
    let sizes = [env.num_obs, env.num_critic_obs, env.num_actions];
    if cfg.ppo.algorithm == Algorithm::Sac {
        return export_sac(args, &cfg, &env, &ckpt, &json);
    }
    let mut ppo = Ppo::new(
        &cfg.ppo,
        env.layout,
        env.num_critic_obs,
        env.num_actions,
        &env.device,
    );
    let state = checkpoint::load(&ckpt, &mut ppo, sizes)?;
    let policy = ppo.inference();
    if let Some(l) = &policy.mappo {
        return export_mappo(args, &cfg, &env, &ckpt, &state, &policy, l, &json);
    }
    if let Some(l) = &policy.latent {
        return export_latent(args, &cfg, &env, &ckpt, &state, &policy, l, &json);
    }
    let mut layers: Vec<DenseLayer> = policy.actor.layers().iter().map(dense).collect();
    let cells = recurrent_cells(&policy);
    // The gates' input transforms `[in, H]`, where the normaliser folds in.
    let mut inputs: Vec<Vec<DenseLayer>> = cells
        .iter()
        .map(|(_, gates)| gates.iter().map(|c| dense(&c.input_transform)).collect())
        .collect();
    let normalized = state.normalizers.is_some();
    if let Some([o, _]) = &state.normalizers {
        let st = Normalizer::from_state(o, &env.device).state();
        let std_eps: Vec<f32> = st.var.iter().map(|v| v.sqrt() + 0.01).collect();
        match inputs.first_mut() {
            Some(first) => first
                .iter_mut()
                .for_each(|g| fold_normalizer(g, &st.mean, &std_eps)),
            None => fold_normalizer(&mut layers[0], &st.mean, &std_eps),
        }
    }
    let activation = onnx_activation(policy.actor.activation());
    let doc = format!("pronk policy from {}", ckpt.display());
    let bytes = if cells.is_empty() {
        mlp_model(&layers, activation, false, "obs", "actions", &doc)?
    } else {
        let rnns: Vec<RnnLayer> = cells
            .iter()
            .zip(&inputs)
            .map(|((cell, gates), x)| rnn_layer(*cell, gates, x))
            .collect();
        rnn_mlp_model(&rnns, &layers, activation, "obs", "actions", &doc)?
    };
    let state_sizes = policy
        .memory_a
        .as_ref()
        .map(|m| (cells.len(), m.output_width(), m.is_lstm()));
    let deploy = deployment(&cfg, &env, &ckpt, normalized, state_sizes)?;
    write_export(
        args,
        &bytes,
        &deploy,
        &json,
        &ckpt,
        env.num_obs,
        env.num_actions,
    )
}

/// Write the model and its deployment JSON; what was written.
fn write_export(
    args: &ExportArgs,
    bytes: &[u8],
    deploy: &serde_json::Value,
    json: &Path,
    ckpt: &Path,
    num_obs: usize,
    num_actions: usize,
) -> Result<ExportReport, String> {
    std::fs::write(&args.onnx, bytes).map_err(|e| format!("{}: {e}", args.onnx.display()))?;
    crate::json_file::write(json, deploy)?;
    Ok(ExportReport {
        onnx: args.onnx.clone(),
        json: json.to_path_buf(),
        checkpoint: ckpt.to_path_buf(),
        num_obs,
        num_actions,
    })
}

/// `pronk export` of a SAC run: the deployed `tanh(μ(s))` (SAC has no
/// observation normaliser). With Wang's `[reference]`, the actions are
/// residuals on the reference's joint targets, whose parameters and
/// searched marker offsets the JSON carries.
fn export_sac(
    args: &ExportArgs,
    cfg: &Config,
    env: &VecEnv,
    ckpt: &Path,
    json: &Path,
) -> Result<ExportReport, String> {
    let sizes = [env.num_obs, env.num_critic_obs, env.num_actions];
    let mut sac = Sac::new(&cfg.sac, env.num_obs, env.num_actions, &env.device);
    let state = checkpoint::load_sac(ckpt, &mut sac, sizes)?;
    let actor = sac.inference();
    let mut layers: Vec<DenseLayer> = actor.net().layers().iter().map(dense).collect();
    let last = layers.pop().expect("an MLP has a layer");
    layers.push(first_outputs(&last, env.num_actions));
    let activation = onnx_activation(actor.net().activation());
    let doc = format!("pronk SAC policy from {}", ckpt.display());
    let bytes = mlp_model(&layers, activation, true, "obs", "actions", &doc)?;
    let mut deploy = deployment(cfg, env, ckpt, false, None)?;
    deploy["model"]["output_is"] =
        "tanh of the Gaussian's mean (SAC's deterministic policy), in (-1, 1), before clipping"
            .into();
    if cfg.env.reference.enabled {
        deploy["reference"] = serde_json::json!({
            "actions_are": "residuals on the reference's joint targets q_ref(t) (Wang et al.'s CPG + RBFN foot path through leg inverse kinematics, src/task/reference_gait.rs)",
            "config": cfg.env.reference,
            "searched_marker_offsets_m": state.reference_genome,
        });
    }
    write_export(
        args,
        &bytes,
        &deploy,
        json,
        ckpt,
        env.num_obs,
        env.num_actions,
    )
}

/// `pronk export` of a Margolis teacher or student: the latent module on
/// its columns, then the body on `[x_t, z]`. A student's model reads only
/// `[x_[t−h:t−1] | x_t]` (no privileged `d_t`: it is what a robot runs); a
/// teacher's reads the whole observation, `d_t` included (the simulator's).
/// The normaliser folds into the first layers of both modules.
#[allow(clippy::too_many_arguments)]
fn export_latent(
    args: &ExportArgs,
    cfg: &Config,
    env: &VecEnv,
    ckpt: &Path,
    state: &CheckpointState,
    policy: &ActorCritic,
    l: &LatentInput,
    json: &Path,
) -> Result<ExportReport, String> {
    let (h, f, d) = (l.history, l.frame, l.privileged);
    let student = l.adaptation.is_some();
    let module = l.adaptation.as_ref().unwrap_or(&l.encoder);
    let latent_cols: Vec<usize> = if student {
        (0..h).collect()
    } else {
        (h + f..h + f + d).collect()
    };
    let frame_cols: Vec<usize> = (h..h + f).collect();
    let mut latent: Vec<DenseLayer> = module.layers().iter().map(dense).collect();
    let mut body: Vec<DenseLayer> = policy.actor.layers().iter().map(dense).collect();
    if let Some([o, _]) = &state.normalizers {
        let st = Normalizer::from_state(o, &env.device).state();
        let std_eps: Vec<f32> = st.var.iter().map(|v| v.sqrt() + 0.01).collect();
        let pick = |cols: &[usize], v: &[f32]| cols.iter().map(|c| v[*c]).collect::<Vec<f32>>();
        fold_normalizer(
            &mut latent[0],
            &pick(&latent_cols, &st.mean),
            &pick(&latent_cols, &std_eps),
        );
        // The body's latent inputs are not normalised: mean 0, scale 1.
        let z = body[0].inputs - f;
        let mean: Vec<f32> = pick(&frame_cols, &st.mean)
            .into_iter()
            .chain(vec![0.0; z])
            .collect();
        let scale: Vec<f32> = pick(&frame_cols, &std_eps)
            .into_iter()
            .chain(vec![1.0; z])
            .collect();
        fold_normalizer(&mut body[0], &mean, &scale);
    }
    let width = if student { h + f } else { h + f + d };
    let spec = LatentPolicy {
        width,
        frame: frame_cols.iter().map(|c| *c as i64).collect(),
        latent_columns: latent_cols.iter().map(|c| *c as i64).collect(),
        latent,
        latent_activation: onnx_activation(module.activation()),
        body,
        activation: onnx_activation(policy.actor.activation()),
    };
    let kind = if student { "student" } else { "teacher" };
    let doc = format!("pronk {kind} policy from {}", ckpt.display());
    let bytes = latent_policy_model(&spec, "obs", "actions", &doc)?;
    let mut deploy = deployment(cfg, env, ckpt, state.normalizers.is_some(), None)?;
    deploy["model"]["num_obs"] = width.into();
    deploy["model"]["policy"] = serde_json::json!({
        "kind": kind,
        "input": if student {
            "[x_(t-h) … x_(t-1) | x_t]: the previous frames, oldest first, then the current one"
        } else {
            "[x_(t-h) … x_(t-1) | x_t | d_t]: d_t the simulator's privileged parameters"
        },
        "history_columns": h,
        "frame_columns": f,
        "privileged_columns": if student { 0 } else { d },
        "latent": module.output_width(),
    });
    write_export(args, &bytes, &deploy, json, ckpt, width, env.num_actions)
}

/// Each recurrent layer of the actor's memory with its gates in ONNX's
/// order, as Burn gate controllers (empty for a feed-forward actor).
fn recurrent_cells(policy: &ActorCritic) -> Vec<(RnnCell, Vec<&GateController>)> {
    match &policy.memory_a {
        None => Vec::new(),
        Some(m) if m.is_lstm() => m
            .lstm_layers()
            .iter()
            .map(|l| {
                let f = l.forget_gate.as_ref().expect("an uncoupled forget gate");
                (
                    RnnCell::Lstm,
                    vec![&l.input_gate, &l.output_gate, f, &l.cell_gate],
                )
            })
            .collect(),
        Some(m) => m
            .gru_layers()
            .iter()
            .map(|g| {
                (
                    RnnCell::Gru,
                    vec![&g.update_gate, &g.reset_gate, &g.new_gate],
                )
            })
            .collect(),
    }
}

/// An MLP's activation in ONNX.
fn onnx_activation(a: Activation) -> OnnxActivation {
    match a {
        Activation::Elu => OnnxActivation::Elu,
        Activation::Tanh => OnnxActivation::Tanh,
    }
}

/// A Burn layer norm as a [`LayerNormSpec`] (pronk builds them with
/// Burn's default epsilon, 1e-5).
fn layer_norm(n: &LayerNorm) -> LayerNormSpec {
    let gamma = host(n.gamma.val().unsqueeze());
    let beta = n
        .beta
        .as_ref()
        .map_or(vec![0.0; gamma.len()], |b| host(b.val().unsqueeze()));
    LayerNormSpec {
        gamma,
        beta,
        epsilon: 1e-5,
    }
}

/// `pronk export` of a MAPPO run: the shared actor on every agent's row
/// ([`mappo_model`]), the normaliser as a per-column scale and shift.
#[allow(clippy::too_many_arguments)]
fn export_mappo(
    args: &ExportArgs,
    cfg: &Config,
    env: &VecEnv,
    ckpt: &Path,
    state: &CheckpointState,
    policy: &ActorCritic,
    l: &MappoLayers,
    json: &Path,
) -> Result<ExportReport, String> {
    let a = policy.agents;
    let width = env.num_obs;
    let d = width / a;
    let row_columns: Vec<Vec<i64>> = (0..a)
        .map(|i| {
            let blocks: Vec<usize> = if policy.all_agents_input {
                std::iter::once(i)
                    .chain((0..a).filter(|j| *j != i))
                    .collect()
            } else {
                vec![i]
            };
            blocks
                .iter()
                .flat_map(|b| (b * d..(b + 1) * d).map(|c| c as i64))
                .collect()
        })
        .collect();
    let (mut scale, mut shift) = (vec![1.0f32; width], vec![0.0f32; width]);
    if let Some([o, _]) = &state.normalizers {
        let st = Normalizer::from_state(o, &env.device).state();
        let k = st.mean.len();
        for c in 0..width {
            let std_eps = st.var[c % k].sqrt() + 0.01;
            scale[c] = 1.0 / std_eps;
            shift[c] = -st.mean[c % k] / std_eps;
        }
    }
    let rnns: Vec<RnnLayer> = recurrent_cells(policy)
        .iter()
        .map(|(cell, gates)| {
            let x: Vec<DenseLayer> = gates.iter().map(|c| dense(&c.input_transform)).collect();
            rnn_layer(*cell, gates, &x)
        })
        .collect();
    let activation = onnx_activation(policy.actor.activation());
    let actor = MappoActor {
        agents: a,
        row_columns,
        scale,
        shift,
        norm_in: layer_norm(&l.actor_in),
        body: policy.actor.layers().iter().map(dense).collect(),
        activation,
        rnns,
        norm_out: layer_norm(&l.actor_out),
        head: dense(&l.head),
    };
    let doc = format!("pronk MAPPO policy from {}", ckpt.display());
    let bytes = mappo_model(&actor, "obs", "actions", &doc)?;
    let sizes = policy
        .memory_a
        .as_ref()
        .map(|m| (actor.rnns.len(), m.output_width(), m.is_lstm()));
    let mut deploy = deployment(cfg, env, ckpt, state.normalizers.is_some(), sizes)?;
    deploy["model"]["agents"] = serde_json::json!({
        "count": a,
        "actor_input": if policy.all_agents_input { "all_agents" } else { "own" },
        "rows": "agent i of env b is row b * agents + i of every recurrent state, \
                 whose shape is [1, batch * agents, H]",
    });
    deploy["observation"]["normalizer"] = serde_json::json!(if state.normalizers.is_some() {
        "in the model: x * obs.scale + obs.shift before the agents' rows"
    } else {
        "none"
    });
    write_export(
        args,
        &bytes,
        &deploy,
        json,
        ckpt,
        env.num_obs,
        env.num_actions,
    )
}

/// A Burn linear layer as a [`DenseLayer`] (weights `[in, out]`).
fn dense(l: &burn::nn::Linear) -> DenseLayer {
    let [i, o] = l.weight.dims();
    DenseLayer {
        inputs: i,
        outputs: o,
        weight: host(l.weight.val()),
        bias: l
            .bias
            .as_ref()
            .map_or(vec![0.0; o], |b| host(b.val().unsqueeze())),
    }
}

/// A Burn recurrent layer in ONNX's layout, from its `gates` (in ONNX's
/// order) and their input transforms `x` (the normaliser folded into them
/// for the first layer): per gate the transposed `[H, in]` input and
/// `[H, H]` recurrent weights, then the input biases and the recurrent ones.
fn rnn_layer(cell: RnnCell, gates: &[&GateController], x: &[DenseLayer]) -> RnnLayer {
    let rec: Vec<DenseLayer> = gates.iter().map(|c| dense(&c.hidden_transform)).collect();
    let transpose = |d: &DenseLayer| -> Vec<f32> {
        (0..d.outputs)
            .flat_map(|j| (0..d.inputs).map(move |i| d.weight[i * d.outputs + j]))
            .collect()
    };
    RnnLayer {
        cell,
        inputs: x[0].inputs,
        hidden: x[0].outputs,
        w: x.iter().flat_map(transpose).collect(),
        r: rec.iter().flat_map(transpose).collect(),
        b: x.iter().chain(&rec).flat_map(|d| d.bias.clone()).collect(),
    }
}

/// The deployment JSON: everything between the robot's sensors and the
/// model, and between the model and the motors.
fn deployment(
    cfg: &Config,
    env: &VecEnv,
    ckpt: &Path,
    normalized: bool,
    state: Option<(usize, usize, bool)>,
) -> Result<serde_json::Value, String> {
    let e = &cfg.env;
    let mut robot = Robot::load(&e.robot).map_err(|x| x.to_string())?;
    apply_init(&e.init, &mut robot)?;
    let mut acts = robot.actuators();
    apply_control(&e.control, &robot, &mut acts)?;
    let stand = robot.standing_joint_angles();
    let nj = robot.model.num_joints();
    let joints: Vec<serde_json::Value> = (0..nj)
        .map(|j| {
            serde_json::json!({
                "name": robot.model.joints[j].name,
                "default_position": stand[j],
                "kp": acts.kp[j],
                "kd": acts.kd[j],
                "effort_limit": acts.effort_limit[j],
                "damping": acts.damping[j],
            })
        })
        .collect();
    let o = &e.observations;
    let frames = o.history_length.max(1);
    let preset_width = obs_width(o.preset, nj);
    let frame = (env.num_obs - env.layout.privileged) / frames;
    let mut slots: Vec<serde_json::Value> = obs_slots(o.preset, nj)
        .into_iter()
        .map(|(name, width)| serde_json::json!({"name": name, "width": width}))
        .collect();
    if frame > preset_width {
        slots.push(serde_json::json!({"name": "height_scan", "width": frame - preset_width}));
    }
    Ok(serde_json::json!({
        "model": {"input": "obs", "output": "actions", "num_obs": env.num_obs,
                  "num_actions": env.num_actions,
                  "output_is": "the action mean (deterministic policy), before clipping",
                  "recurrent_state": state.map(|(layers, h, lstm)| {
                      let names = |dir: &str| -> Vec<String> {
                          (0..layers)
                              .flat_map(|l| {
                                  let cell = lstm.then(|| format!("c{l}_{dir}"));
                                  std::iter::once(format!("h{l}_{dir}")).chain(cell)
                              })
                              .collect()
                      };
                      serde_json::json!({
                      "inputs": names("in"),
                      "outputs": names("out"),
                      "shape": [serde_json::json!(1), serde_json::json!("batch"), serde_json::json!(h)],
                      "at_episode_start": "zeros; then feed each step's outputs back as the next step's inputs",
                  })})},
        "checkpoint": ckpt.display().to_string(),
        "robot": e.robot,
        "observation": {
            "preset": o.preset,
            "frame": slots,
            "frame_width": frame,
            "history_frames": frames,
            "history_order": "oldest frame first, the current one last",
            "scales": o.scales,
            "normalizer": if normalized { "folded into the model's first layer" } else { "none" },
        },
        "action": {
            "space": e.control.action_space,
            "scale": e.control.action_scale,
            "clip": e.control.clip_actions,
            "target": "joint target = default_position + scale * clip(action) (joint actions)",
            "delay_policy_steps": e.control.action_delay_steps,
        },
        "joints": joints,
        "motor": match acts.motor {
            MotorModel::Ideal => serde_json::json!({
                "model": "ideal",
                "torque": "clip(kp (target - q) - kd qd, -effort_limit, effort_limit)",
            }),
            MotorModel::DcMotor { saturation_effort, velocity_limit } => serde_json::json!({
                "model": "dc_motor",
                "saturation_effort": saturation_effort,
                "velocity_limit": velocity_limit,
                "torque": "kp (target - q) - kd qd clipped to [sat (-1 - qd / v_max), sat (1 - qd / v_max)] \
                           (the upper bound >= 0, the lower <= 0), then to +-effort_limit",
            }),
        },
        "policy_dt": e.policy_dt(),
        "physics_dt": e.sim.dt,
        "decimation": e.sim.decimation,
    }))
}
