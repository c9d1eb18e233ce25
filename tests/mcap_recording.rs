//! MCAP recordings read back with the mcap crate's reader: every topic with
//! its Foxglove (or pronk) schema name, one message per step per topic (the
//! terrain once), monotonic simulation timestamps, the attachments, and
//! the recorded joint trajectory and base poses equal to the states
//! written (exactly: f32 values survive JSON's shortest round-trip form).

mod common;

use std::collections::BTreeMap;

use common::*;
use pronk::physics::BatchState;
use pronk::record::{Recording, TOPICS};
use pronk::rng::Rng;
use pronk::terrain::Heightfield;

fn scratch(name: &str) -> std::path::PathBuf {
    let p = std::env::temp_dir().join(format!("pronk_mcap_{}_{name}", std::process::id()));
    let _ = std::fs::remove_file(&p);
    p
}

#[test]
fn a_recording_reads_back_as_written() {
    let robot = shipped("a1");
    let m = &robot.model;
    let path = scratch("rec.mcap");
    let mut rng = Rng::new(3);
    let n = 3;
    let mut batch = BatchState::new(m, n, &robot.standing_state(0.3));
    let attachments = [("config.toml", "application/toml", b"seed = 1".to_vec())];
    let terrain = Heightfield::flat();
    let mut rec = Recording::create(&path, m, &terrain, vec![0, 2], &attachments).unwrap();
    let mut written = Vec::new();
    for k in 0..4u64 {
        for e in 0..n {
            batch.set_env(e, &random_state(m, &mut rng));
        }
        written.push(batch.clone());
        let task = vec![serde_json::json!({"env": 0}), serde_json::json!({"env": 2})];
        rec.record(20_000_000 * (k + 1), &batch, task).unwrap();
    }
    rec.finish().unwrap();
    assert!(
        Recording::create(&path, m, &terrain, vec![0], &[]).is_err(),
        "an existing file is not overwritten"
    );

    let bytes = std::fs::read(&path).unwrap();
    let mut count: BTreeMap<String, usize> = BTreeMap::new();
    let mut last: BTreeMap<String, u64> = BTreeMap::new();
    let nj = m.num_joints();
    for msg in mcap::MessageStream::new(&bytes).unwrap() {
        let msg = msg.unwrap();
        let topic = msg.channel.topic.clone();
        let schema = msg.channel.schema.as_ref().unwrap();
        let expected = TOPICS.iter().find(|(t, _)| *t == topic).unwrap().1;
        assert_eq!(schema.name, expected, "{topic}");
        assert_eq!(schema.encoding, "jsonschema");
        assert_eq!(msg.channel.message_encoding, "json");
        let prev = last.insert(topic.clone(), msg.log_time);
        assert!(
            prev.is_none_or(|p| p < msg.log_time),
            "{topic}: time goes forward"
        );
        let i = *count
            .entry(topic.clone())
            .and_modify(|c| *c += 1)
            .or_insert(1)
            - 1;
        let v: serde_json::Value = serde_json::from_slice(&msg.data).unwrap();
        match topic.as_str() {
            "/joint_states" => {
                let envs = v["envs"].as_array().unwrap();
                assert_eq!(envs.len(), 2);
                for (slot, e) in [(0, 0), (1, 2)] {
                    assert_eq!(envs[slot]["env"], e);
                    let q: Vec<f32> = envs[slot]["position"]
                        .as_array()
                        .unwrap()
                        .iter()
                        .map(|x| x.as_f64().unwrap() as f32)
                        .collect();
                    assert_eq!(
                        q,
                        written[i].joint_pos[e * nj..(e + 1) * nj],
                        "step {i} env {e}"
                    );
                }
            }
            "/tf" => {
                let tf = &v["transforms"][0];
                assert_eq!(tf["child_frame_id"], "env0/base");
                let x = tf["translation"]["x"].as_f64().unwrap() as f32;
                assert_eq!(x, written[i].base_pos[0], "step {i}");
                assert_eq!(
                    v["transforms"].as_array().unwrap().len(),
                    2 * m.num_bodies()
                );
            }
            "/robot" => {
                let e = &v["entities"][0];
                assert_eq!(e["spheres"].as_array().unwrap().len(), m.contacts.len());
                assert_eq!(e["lines"].as_array().unwrap().len(), m.num_bodies() - 1);
            }
            "/terrain" => {
                let t = &v["entities"][0]["triangles"][0]["points"];
                assert_eq!(t.as_array().unwrap().len(), 6, "flat ground: one cell");
            }
            _ => assert_eq!(v["envs"][1]["env"], 2),
        }
    }
    let want: BTreeMap<String, usize> = TOPICS
        .iter()
        .map(|(t, _)| (t.to_string(), if *t == "/terrain" { 1 } else { 4 }))
        .collect();
    assert_eq!(count, want);
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let names: Vec<&str> = summary
        .attachment_indexes
        .iter()
        .map(|a| a.name.as_str())
        .collect();
    assert_eq!(names, ["config.toml"]);
    let _ = std::fs::remove_file(&path);
}
