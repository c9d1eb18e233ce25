//! MASQ's per-leg agent observations (35 dims) against the critic's global
//! observation (73 dims) on crafted states: every agent slot must hold the
//! same number as the matching global slot (exact: both are copies), the
//! agent identifiers are `l / 3`, and each agent sees its own gait
//! director; with the one-hot identifier (`masq_one_hot`) the same slots
//! and a 4-way one-hot, and the noise vectors have the observations'
//! widths.

use burn::tensor::{Device, Tensor, TensorData};
use pronk::task::masq_observations::{
    agent_id, agent_obs_width, masq_agent_obs, masq_global_obs, masq_noise, MasqInputs, AGENT_OBS,
    GLOBAL_OBS,
};
use pronk::task::{AgentId, ObsNoise, ObsScales};

fn host(t: Tensor<2>) -> Vec<f32> {
    t.into_data().convert::<f32>().try_to_vec().unwrap()
}

/// `[n, k]` filled with `base + 0.01 · (row · k + col)`, distinct everywhere.
fn crafted(n: usize, k: usize, base: f32, d: &Device) -> Tensor<2> {
    let v = (0..n * k).map(|i| base + 0.01 * i as f32).collect();
    Tensor::from_data(TensorData::new(v, [n, k]), d)
}

fn inputs(n: usize, d: &Device) -> MasqInputs {
    MasqInputs {
        joint_pos: crafted(n, 12, 1.0, d),
        joint_vel: crafted(n, 12, 2.0, d),
        prev_actions: crafted(n, 12, 3.0, d),
        actions: crafted(n, 12, 4.0, d),
        director: crafted(n, 4, 5.0, d),
        gravity: crafted(n, 3, 6.0, d),
        command: crafted(n, 15, 7.0, d),
        body_vel: crafted(n, 3, 8.0, d),
    }
}

#[test]
fn agent_slots_match_the_global_observation() {
    let d = Device::flex();
    let n = 3;
    let inputs = inputs(n, &d);
    let g = masq_global_obs(&inputs);
    let a = masq_agent_obs(&inputs, AgentId::Scalar);
    assert_eq!(g.dims(), [n, GLOBAL_OBS]);
    assert_eq!(a.dims(), [n, 4 * AGENT_OBS]);
    // One row per agent, as the shared actor sees them (row 4 e + l).
    let (g, a) = (host(g), host(a.reshape([4 * n, AGENT_OBS])));
    for l in 0..4 {
        for e in 0..n {
            let row = &a[(4 * e + l) * AGENT_OBS..(4 * e + l + 1) * AGENT_OBS];
            let glob = &g[e * GLOBAL_OBS..(e + 1) * GLOBAL_OBS];
            // Per-leg joint blocks: positions, speeds, previous and current
            // actions at global offsets 0, 12, 24, 36.
            for (b, start) in [0usize, 12, 24, 36].iter().enumerate() {
                for j in 0..3 {
                    assert_eq!(
                        row[3 * b + j],
                        glob[start + 3 * l + j],
                        "leg {l} env {e} block {b}"
                    );
                }
            }
            assert_eq!(row[12], glob[48 + l], "own gait director");
            assert_eq!(&row[13..34], &glob[52..73], "gravity, command, body speed");
            assert_eq!(row[34], agent_id(l), "agent id");
        }
    }
    assert_eq!([agent_id(0), agent_id(3)], [0.0, 1.0]);
}

#[test]
fn one_hot_agent_ids_follow_the_same_slots() {
    let d = Device::flex();
    let n = 2;
    let inputs = inputs(n, &d);
    let w = agent_obs_width(AgentId::OneHot);
    assert_eq!(w, 38);
    let scalar = host(masq_agent_obs(&inputs, AgentId::Scalar).reshape([4 * n, AGENT_OBS]));
    let one_hot = masq_agent_obs(&inputs, AgentId::OneHot);
    assert_eq!(one_hot.dims(), [n, 4 * w]);
    let one_hot = host(one_hot.reshape([4 * n, w]));
    for r in 0..4 * n {
        let (s, o) = (
            &scalar[r * AGENT_OBS..][..AGENT_OBS],
            &one_hot[r * w..][..w],
        );
        assert_eq!(&s[..34], &o[..34], "row {r}: the same slots before the id");
        let want: Vec<f32> = (0..4).map(|k| if k == r % 4 { 1.0 } else { 0.0 }).collect();
        assert_eq!(&o[34..], &want[..], "row {r}: leg {}'s one-hot", r % 4);
    }
    let (noise, k) = (ObsNoise::default(), ObsScales::default());
    assert_eq!(masq_noise(Some(AgentId::OneHot), &noise, &k).len(), 4 * w);
    assert_eq!(
        masq_noise(Some(AgentId::Scalar), &noise, &k).len(),
        4 * AGENT_OBS
    );
    assert_eq!(masq_noise(None, &noise, &k).len(), GLOBAL_OBS);
}
