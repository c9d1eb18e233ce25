//! Checkpoints in a run directory: `checkpoints/model_NNNNNN/` holding the
//! networks (`model.bpk`), the Adam state (`optim.bpk`), the envs' state
//! (`env.bin`: every evolving tensor, so a resumed run continues exactly)
//! and `state.json` (iteration, learning rate, observation sizes, policy
//! kind). Each is written into a
//! `.tmp` directory first and renamed into place, so a killed run never
//! leaves a half-written checkpoint where `--resume` would find it.

use std::path::{Path, PathBuf};

use burn::module::Module;
use burn::optim::AdamConfig;
use burn::tensor::{Device, Tensor, TensorData};
use serde::{Deserialize, Serialize};

use super::normalizer::NormalizerState;
use super::ppo::Ppo;
use super::ppo_config::Algorithm;
use super::sac::Sac;
use super::teacher_student::PolicyKind;
use super::value_norm::ValueNorm;

/// The scalars of a checkpoint.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CheckpointState {
    /// Iterations completed.
    pub iteration: usize,
    /// Learning rate after them.
    #[serde(with = "crate::json_file::exact_f64")]
    pub learning_rate: f64,
    /// Policy observation width.
    pub num_obs: usize,
    /// Critic observation width.
    pub num_critic_obs: usize,
    /// Action width.
    pub num_actions: usize,
    /// Policy and critic observation statistics, with empirical
    /// normalisation on.
    #[serde(default)]
    pub normalizers: Option<[NormalizerState; 2]>,
    /// Plain, teacher or student (checkpoints before teachers existed:
    /// plain).
    #[serde(default)]
    pub policy: PolicyKind,
    /// The learner that wrote it (checkpoints from before this field read
    /// as `ppo`, whether PPO or MAPPO wrote them).
    #[serde(default)]
    pub algorithm: Algorithm,
    /// The reference path's marker offsets (m) found by the reference
    /// search so far, with one running.
    #[serde(default)]
    pub reference_genome: Option<Vec<f32>>,
    /// Training env steps of the next reference search.
    #[serde(default)]
    pub reference_next_update: Option<usize>,
    /// The return statistics, with value normalisation on.
    #[serde(default)]
    pub value_norm: Option<ValueNorm>,
}

/// `run_dir/checkpoints`.
pub fn checkpoint_dir(run_dir: &Path) -> PathBuf {
    run_dir.join("checkpoints")
}

/// Write the learner after `state.iteration` iterations; returns its directory.
pub fn save(
    run_dir: &Path,
    ppo: &Ppo,
    state: &CheckpointState,
    env: &[Tensor<2>],
) -> Result<PathBuf, String> {
    save_with(run_dir, state, env, |tmp| {
        ppo.model
            .clone()
            .save_file(tmp.join("model.bpk"))
            .map_err(|e| ("model", format!("{e:?}")))?;
        ppo.optim
            .save(tmp.join("optim.bpk"))
            .map_err(|e| ("optimiser", format!("{e:?}")))
    })
}

/// Write a SAC learner (its networks in `model.bpk`, the target critics in
/// `target.bpk`, the actor's, critics' and α's Adam states in
/// `optim_actor.bpk`, `optim_critic.bpk`, `optim_alpha.bpk`) after
/// `state.iteration` iterations. The replay buffer is not written (a
/// resumed run refills it: see `SacTrainer::random_steps`).
pub fn save_sac(
    run_dir: &Path,
    sac: &Sac,
    state: &CheckpointState,
    env: &[Tensor<2>],
) -> Result<PathBuf, String> {
    save_with(run_dir, state, env, |tmp| {
        sac.nets
            .clone()
            .save_file(tmp.join("model.bpk"))
            .map_err(|e| ("model", format!("{e:?}")))?;
        sac.target
            .clone()
            .save_file(tmp.join("target.bpk"))
            .map_err(|e| ("target critics", format!("{e:?}")))?;
        for (o, name) in sac.optims.iter().zip(SAC_OPTIMS) {
            o.save(tmp.join(name))
                .map_err(|e| ("optimiser", format!("{e:?}")))?;
        }
        Ok(())
    })
}

/// File names of SAC's optimiser states, in `Sac::optims` order.
const SAC_OPTIMS: [&str; 3] = ["optim_actor.bpk", "optim_critic.bpk", "optim_alpha.bpk"];

/// Write a checkpoint whose learner files `write` puts into the given
/// temporary directory (an error names what failed).
fn save_with(
    run_dir: &Path,
    state: &CheckpointState,
    env: &[Tensor<2>],
    write: impl FnOnce(&Path) -> Result<(), (&'static str, String)>,
) -> Result<PathBuf, String> {
    let dir = checkpoint_dir(run_dir);
    let name = format!("model_{:06}", state.iteration);
    let tmp = dir.join(format!("{name}.tmp"));
    let fin = dir.join(&name);
    let err = |what: &str, e: &dyn std::fmt::Display| {
        format!("writing checkpoint {}: {what}: {e}", fin.display())
    };
    if tmp.exists() {
        std::fs::remove_dir_all(&tmp).map_err(|e| err("clearing the temp dir", &e))?;
    }
    let written = std::fs::create_dir_all(&tmp)
        .map_err(|e| err("creating the temp dir", &e))
        .and_then(|()| write(&tmp).map_err(|(what, e)| err(what, &e)))
        .and_then(|()| {
            std::fs::write(tmp.join("env.bin"), tensors_to_bytes(env))
                .map_err(|e| err("env.bin", &e))
        })
        .and_then(|()| {
            let json = serde_json::to_string_pretty(state).expect("state serialises");
            std::fs::write(tmp.join("state.json"), json).map_err(|e| err("state.json", &e))
        });
    if let Err(e) = written {
        // A full disk or a write error: drop the partial copy, keep the rest.
        let _ = std::fs::remove_dir_all(&tmp);
        let kept = newest(run_dir).map_or("no earlier checkpoint exists".to_string(), |p| {
            format!("the newest checkpoint {} is intact", p.display())
        });
        return Err(format!("{e}; {kept}"));
    }
    if fin.exists() {
        std::fs::remove_dir_all(&fin).map_err(|e| err("replacing the old one", &e))?;
    }
    std::fs::rename(&tmp, &fin).map_err(|e| err("renaming into place", &e))?;
    Ok(fin)
}

/// The checkpoint of iteration `n` of `run` (`model_<n>`), or the newest
/// with `None`; an absent one is named as `--checkpoint n`.
pub fn numbered_or_newest(run: &Path, n: Option<usize>) -> Result<PathBuf, String> {
    match n {
        None => newest(run),
        Some(n) => {
            let p = checkpoint_dir(run).join(format!("model_{n:06}"));
            if p.is_dir() {
                Ok(p)
            } else {
                Err(format!("--checkpoint {n}: {} does not exist", p.display()))
            }
        }
    }
}

/// The newest complete checkpoint of a run, or an error naming the run dir.
pub fn newest(run_dir: &Path) -> Result<PathBuf, String> {
    let dir = checkpoint_dir(run_dir);
    let entries =
        std::fs::read_dir(&dir).map_err(|e| format!("{}: no checkpoints: {e}", dir.display()))?;
    entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("model_") && !n.ends_with(".tmp"))
        })
        .max()
        .ok_or_else(|| format!("{}: no checkpoints in this run", dir.display()))
}

/// Read a checkpoint's state.
pub fn read_state(ckpt: &Path) -> Result<CheckpointState, String> {
    let p = ckpt.join("state.json");
    let text = std::fs::read_to_string(&p).map_err(|e| format!("{}: {e}", p.display()))?;
    serde_json::from_str(&text)
        .map_err(|e| format!("{}: corrupt checkpoint state: {e}", p.display()))
}

/// Load a checkpoint into `ppo` (built with the same sizes and policy
/// kind), checking both against the ones it was saved with.
pub fn load(ckpt: &Path, ppo: &mut Ppo, sizes: [usize; 3]) -> Result<CheckpointState, String> {
    let state = read_state(ckpt)?;
    check_learner(ckpt, &state, false)?;
    let kind = ppo.model.policy_kind();
    if state.policy != kind {
        return Err(format!(
            "{}: checkpoint holds a {} policy but the config asks for a {} one (`ppo.policy`)",
            ckpt.display(),
            state.policy.name(),
            kind.name()
        ));
    }
    check_sizes(ckpt, &state, sizes)?;
    let model_path = ckpt.join("model.bpk");
    ppo.model = ppo.model.clone().try_load_file(&model_path).map_err(|e| {
        format!(
            "{}: corrupt or mismatched model: {e:?}",
            model_path.display()
        )
    })?;
    let optim_path = ckpt.join("optim.bpk");
    ppo.optim = AdamConfig::new()
        .with_epsilon(1e-8)
        .init()
        .load(&optim_path)
        .map_err(|e| format!("{}: corrupt optimiser state: {e:?}", optim_path.display()))?;
    ppo.learning_rate = state.learning_rate;
    match (&mut ppo.value_norm, &state.value_norm) {
        (Some(vn), Some(saved)) => *vn = saved.clone(),
        (None, None) => {}
        (want, _) => {
            return Err(format!(
                "{}: the checkpoint was trained {} value normalisation, the config asks for it {}                  (`ppo.value_normalization`)",
                ckpt.display(),
                if want.is_some() { "without" } else { "with" },
                if want.is_some() { "on" } else { "off" },
            ))
        }
    }
    Ok(state)
}

/// Load a SAC checkpoint into `sac` (built with the same sizes), checking
/// that a SAC learner wrote it and the sizes match.
pub fn load_sac(ckpt: &Path, sac: &mut Sac, sizes: [usize; 3]) -> Result<CheckpointState, String> {
    let state = read_state(ckpt)?;
    check_learner(ckpt, &state, true)?;
    check_sizes(ckpt, &state, sizes)?;
    let bad = |p: &Path, e: &dyn std::fmt::Debug| {
        format!("{}: corrupt or mismatched: {e:?}", p.display())
    };
    let p = ckpt.join("model.bpk");
    sac.nets = sac
        .nets
        .clone()
        .try_load_file(&p)
        .map_err(|e| bad(&p, &e))?;
    let p = ckpt.join("target.bpk");
    sac.target = sac
        .target
        .clone()
        .try_load_file(&p)
        .map_err(|e| bad(&p, &e))?;
    for (o, name) in sac.optims.iter_mut().zip(SAC_OPTIMS) {
        let p = ckpt.join(name);
        *o = AdamConfig::new()
            .with_epsilon(1e-8)
            .init()
            .load(&p)
            .map_err(|e| bad(&p, &e))?;
    }
    Ok(state)
}

/// An error unless the checkpoint's learner is SAC exactly when `sac`.
fn check_learner(ckpt: &Path, state: &CheckpointState, sac: bool) -> Result<(), String> {
    let is_sac = state.algorithm == Algorithm::Sac;
    if is_sac == sac {
        return Ok(());
    }
    let name = |s: bool| if s { "sac" } else { "ppo or mappo" };
    Err(format!(
        "{}: checkpoint was written by {} but the config asks for {} (`ppo.algorithm`)",
        ckpt.display(),
        name(is_sac),
        name(sac)
    ))
}

/// An error unless the checkpoint's (obs, critic obs, actions) widths are
/// `sizes`.
fn check_sizes(ckpt: &Path, state: &CheckpointState, sizes: [usize; 3]) -> Result<(), String> {
    let saved = [state.num_obs, state.num_critic_obs, state.num_actions];
    if saved != sizes {
        return Err(format!(
            "{}: checkpoint has (obs, critic obs, actions) = {saved:?} but the config gives {sizes:?}",
            ckpt.display()
        ));
    }
    Ok(())
}

/// `[u32 count]`, then per tensor `[u64 rows, u64 cols, f32 × rows·cols]`,
/// little-endian.
fn tensors_to_bytes(ts: &[Tensor<2>]) -> Vec<u8> {
    let mut out = (ts.len() as u32).to_le_bytes().to_vec();
    for t in ts {
        let [r, c] = t.dims();
        out.extend((r as u64).to_le_bytes());
        out.extend((c as u64).to_le_bytes());
        let v: Vec<f32> = t
            .clone()
            .into_data()
            .convert::<f32>()
            .try_to_vec()
            .expect("f32 data");
        out.extend(v.iter().flat_map(|x| x.to_le_bytes()));
    }
    out
}

/// The envs' tensors of a checkpoint, on `device`.
pub fn load_env(ckpt: &Path, device: &Device) -> Result<Vec<Tensor<2>>, String> {
    let p = ckpt.join("env.bin");
    let b = std::fs::read(&p).map_err(|e| format!("{}: {e}", p.display()))?;
    let bad = || format!("{}: corrupt env state", p.display());
    let mut at = 0usize;
    let mut take = |k: usize| -> Result<&[u8], String> {
        let s = b.get(at..at + k).ok_or_else(bad)?;
        at += k;
        Ok(s)
    };
    let count = u32::from_le_bytes(take(4)?.try_into().expect("4 bytes"));
    let mut ts = Vec::with_capacity(count as usize);
    for _ in 0..count {
        let r = u64::from_le_bytes(take(8)?.try_into().expect("8 bytes")) as usize;
        let c = u64::from_le_bytes(take(8)?.try_into().expect("8 bytes")) as usize;
        let len = r
            .checked_mul(c)
            .and_then(|n| n.checked_mul(4))
            .ok_or_else(bad)?;
        let v: Vec<f32> = take(len)?
            .chunks_exact(4)
            .map(|w| f32::from_le_bytes(w.try_into().expect("4 bytes")))
            .collect();
        ts.push(Tensor::<2>::from_data(TensorData::new(v, [r, c]), device));
    }
    if at != b.len() {
        return Err(bad());
    }
    Ok(ts)
}
