//! MCAP recordings read back with the mcap crate's reader, in both
//! encodings: every topic with its Foxglove (or pronk) schema name, one
//! message per step per topic (the terrain once), monotonic simulation
//! timestamps, the attachments, and the recorded joint trajectory and base
//! poses equal to the states written (exactly: f32 values survive JSON's
//! shortest round-trip form and Protobuf's doubles). The Protobuf channels
//! are decoded by Google's protobuf runtime (`tests/mcap_protobuf_check.py`)
//! from the descriptors in the file's own schema records; every JSON
//! message conforms to its channel's JSON Schema, each array's items and
//! each object's fields named (what Foxglove's schema parser needs).

mod common;

use std::collections::BTreeMap;
use std::path::Path;

use common::*;
use pronk::physics::BatchState;
use pronk::record::mcap_recording::{POINTS_PER_LINK, POINTS_PER_SPHERE};
use pronk::record::{Encoding, Recording, TOPICS};
use pronk::rng::Rng;
use pronk::terrain::Heightfield;
use serde_json::{json, Value};

fn scratch(name: &str) -> std::path::PathBuf {
    let p = std::env::temp_dir().join(format!("pronk_mcap_{}_{name}", std::process::id()));
    let _ = std::fs::remove_file(&p);
    p
}

/// Four steps of three random A1 envs, envs 0 and 2 recorded: the file's
/// bytes and the states written.
fn record(encoding: Encoding, tag: &str) -> (Vec<u8>, Vec<BatchState>) {
    let robot = shipped("a1");
    let m = &robot.model;
    let path = scratch(&format!("{tag}.mcap"));
    let mut rng = Rng::new(3);
    let n = 3;
    let mut batch = BatchState::new(m, n, &robot.standing_state(0.3));
    let attachments = [("config.toml", "application/toml", b"seed = 1".to_vec())];
    let terrain = Heightfield::flat();
    let task_entry = json!({"type": "object", "properties": {"env": {"type": "integer"}}});
    let mut rec = Recording::create(
        &path,
        m,
        &terrain,
        vec![0, 2],
        encoding,
        &task_entry,
        &attachments,
    )
    .unwrap();
    let mut written = Vec::new();
    for k in 0..4u64 {
        for e in 0..n {
            batch.set_env(e, &random_state(m, &mut rng));
        }
        written.push(batch.clone());
        let task = vec![json!({"env": 0}), json!({"env": 2})];
        rec.record(20_000_000 * (k + 1), &batch, task).unwrap();
    }
    rec.finish().unwrap();
    assert!(
        Recording::create(&path, m, &terrain, vec![0], encoding, &task_entry, &[]).is_err(),
        "an existing file is not overwritten"
    );
    let bytes = std::fs::read(&path).unwrap();
    let _ = std::fs::remove_file(&path);
    (bytes, written)
}

/// Per topic: the messages in order, and the channel's schema name,
/// schema encoding, schema data and message encoding. Checks time order.
type Channel = (Vec<Vec<u8>>, String, String, Vec<u8>, String);

fn read_back(bytes: &[u8]) -> BTreeMap<String, Channel> {
    let mut topics: BTreeMap<String, Channel> = BTreeMap::new();
    let mut last: BTreeMap<String, u64> = BTreeMap::new();
    for msg in mcap::MessageStream::new(bytes).unwrap() {
        let msg = msg.unwrap();
        let topic = msg.channel.topic.clone();
        let schema = msg.channel.schema.as_ref().unwrap();
        let prev = last.insert(topic.clone(), msg.log_time);
        assert!(
            prev.is_none_or(|p| p < msg.log_time),
            "{topic}: time goes forward"
        );
        topics
            .entry(topic)
            .or_insert_with(|| {
                (
                    vec![],
                    schema.name.clone(),
                    schema.encoding.clone(),
                    schema.data.to_vec(),
                    msg.channel.message_encoding.clone(),
                )
            })
            .0
            .push(msg.data.to_vec());
    }
    let counts: BTreeMap<&str, usize> = topics
        .iter()
        .map(|(t, c)| (t.as_str(), c.0.len()))
        .collect();
    let want: BTreeMap<&str, usize> = TOPICS
        .iter()
        .map(|(t, _)| (*t, if t.starts_with("/terrain") { 1 } else { 4 }))
        .collect();
    assert_eq!(counts, want);
    for (topic, name) in TOPICS {
        assert_eq!(topics[topic].1, name, "{topic}");
    }
    let summary = mcap::Summary::read(bytes).unwrap().unwrap();
    let names: Vec<&str> = summary
        .attachment_indexes
        .iter()
        .map(|a| a.name.as_str())
        .collect();
    assert_eq!(names, ["config.toml"]);
    topics
}

fn f32_of(v: &Value) -> f32 {
    v.as_f64().unwrap() as f32
}

/// The decoded messages (as JSON objects in Foxglove's field names) equal
/// what was written: per topic, message `i` is step `i`.
fn check_messages(decoded: &BTreeMap<String, Vec<Value>>, written: &[BatchState]) {
    let robot = shipped("a1");
    let m = &robot.model;
    let nj = m.num_joints();
    for (topic, msgs) in decoded {
        for (i, v) in msgs.iter().enumerate() {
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
                            .map(f32_of)
                            .collect();
                        assert_eq!(
                            q,
                            written[i].joint_pos[e * nj..(e + 1) * nj],
                            "step {i} env {e}"
                        );
                    }
                }
                "/tf" => {
                    let tf = v["transforms"].as_array().unwrap();
                    assert_eq!(tf.len(), 2 * m.num_bodies());
                    assert_eq!(tf[0]["child_frame_id"], "env0/base");
                    assert_eq!(tf[0]["parent_frame_id"], "world");
                    let k = m.num_bodies();
                    assert_eq!(tf[k]["child_frame_id"], "env2/base");
                    for (slot, e) in [(0, 0), (k, 2)] {
                        let t = &tf[slot]["translation"];
                        let p = [f32_of(&t["x"]), f32_of(&t["y"]), f32_of(&t["z"])];
                        assert_eq!(p, written[i].base_pos[3 * e..3 * e + 3], "step {i} env {e}");
                    }
                }
                "/robot" => {
                    let e = &v["entities"][0];
                    assert_eq!(e["id"], "env0");
                    assert_eq!(e["spheres"].as_array().unwrap().len(), m.contacts.len());
                    assert_eq!(e["lines"].as_array().unwrap().len(), m.num_bodies() - 1);
                }
                "/terrain" => {
                    let t = &v["entities"][0]["triangles"][0]["points"];
                    assert_eq!(t.as_array().unwrap().len(), 6, "flat ground: one cell");
                }
                "/robot_points" | "/terrain_points" => {
                    assert_eq!(v["point_stride"], 16);
                    let names: Vec<&str> = v["fields"]
                        .as_array()
                        .unwrap()
                        .iter()
                        .map(|f| f["name"].as_str().unwrap())
                        .collect();
                    assert_eq!(names, ["x", "y", "z", "red", "green", "blue", "alpha"]);
                    let data = base64_decode(v["data"].as_str().unwrap());
                    let per_robot = m.contacts.len() * POINTS_PER_SPHERE
                        + POINTS_PER_LINK * (m.num_bodies() - 1);
                    let n = if topic == "/robot_points" {
                        2 * per_robot
                    } else {
                        4
                    };
                    assert_eq!(data.len(), 16 * n, "{topic}");
                }
                _ => assert_eq!(v["envs"][1]["env"], 2),
            }
        }
    }
}

fn base64_decode(s: &str) -> Vec<u8> {
    let val = |c: u8| match c {
        b'A'..=b'Z' => c - b'A',
        b'a'..=b'z' => c - b'a' + 26,
        b'0'..=b'9' => c - b'0' + 52,
        b'+' => 62,
        _ => 63,
    };
    let mut out = Vec::new();
    for chunk in s.as_bytes().chunks(4) {
        let pad = chunk.iter().filter(|&&c| c == b'=').count();
        let n = chunk
            .iter()
            .take(4 - pad)
            .fold(0u32, |n, &c| n << 6 | val(c) as u32)
            << (6 * pad);
        out.extend_from_slice(&n.to_be_bytes()[1..4 - pad]);
    }
    out
}

/// Every JSON message of every `jsonschema` channel conforms to its
/// schema (Foxglove builds its message definitions from these).
fn check_json_schemas(topics: &BTreeMap<String, Channel>) {
    for (topic, (msgs, name, schema_encoding, data, _)) in topics {
        if schema_encoding != "jsonschema" {
            continue;
        }
        let schema: Value = serde_json::from_slice(data).unwrap();
        assert_eq!(schema["title"], name.as_str(), "{topic}");
        for m in msgs {
            conforms(&serde_json::from_slice(m).unwrap(), &schema, topic);
        }
    }
}

#[test]
fn a_json_recording_reads_back_as_written() {
    let (bytes, written) = record(Encoding::Json, "json");
    let topics = read_back(&bytes);
    check_json_schemas(&topics);
    let mut decoded = BTreeMap::new();
    for (topic, (msgs, _, schema_encoding, _, encoding)) in &topics {
        assert_eq!(schema_encoding, "jsonschema");
        assert_eq!(encoding, "json");
        let v: Vec<Value> = msgs
            .iter()
            .map(|m| serde_json::from_slice(m).unwrap())
            .collect();
        decoded.insert(topic.clone(), v);
    }
    check_messages(&decoded, &written);
}

/// The Protobuf recording decoded by `tests/mcap_protobuf_check.py`.
/// Skipped with a notice where Python's protobuf package is missing,
/// unless `PRONK_REQUIRE_PROTOBUF=1` (`.ci/run` sets it).
#[test]
fn a_protobuf_recording_decodes_in_googles_runtime_as_written() {
    let (bytes, written) = record(Encoding::Protobuf, "protobuf");
    let topics = read_back(&bytes);
    check_json_schemas(&topics);
    let hex = |b: &[u8]| b.iter().map(|x| format!("{x:02x}")).collect::<String>();
    let mut input = serde_json::Map::new();
    let mut decoded = BTreeMap::new();
    for (topic, (msgs, name, schema_encoding, data, encoding)) in &topics {
        if name.starts_with("foxglove.") {
            assert_eq!(
                (schema_encoding.as_str(), encoding.as_str()),
                ("protobuf", "protobuf"),
                "{topic}"
            );
            input.insert(
                topic.clone(),
                json!({"schema": name, "descriptor": hex(data), "messages": msgs.iter().map(|m| hex(m)).collect::<Vec<_>>()}),
            );
        } else {
            assert_eq!(
                (schema_encoding.as_str(), encoding.as_str()),
                ("jsonschema", "json"),
                "{topic}"
            );
            let v: Vec<Value> = msgs
                .iter()
                .map(|m| serde_json::from_slice(m).unwrap())
                .collect();
            decoded.insert(topic.clone(), v);
        }
    }
    let file = scratch("protobuf_input.json");
    std::fs::write(&file, Value::Object(input).to_string()).unwrap();
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/mcap_protobuf_check.py");
    let out = std::process::Command::new("python3")
        .arg(&script)
        .arg(&file)
        .output();
    let _ = std::fs::remove_file(&file);
    let required = std::env::var("PRONK_REQUIRE_PROTOBUF").is_ok_and(|v| v == "1");
    let out = match out {
        Ok(o) if o.status.code() == Some(3) && !required => {
            println!(
                "SKIPPED the protobuf decode (pip install protobuf to run it): {}",
                String::from_utf8_lossy(&o.stdout)
            );
            return;
        }
        Err(e) if !required => {
            println!("SKIPPED the protobuf decode: no python3 ({e})");
            return;
        }
        Ok(o) if o.status.success() => o.stdout,
        Ok(o) => panic!(
            "protobuf decode failed: {}{}",
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr)
        ),
        Err(e) => panic!("python3: {e}"),
    };
    let from_python: BTreeMap<String, Vec<Value>> = serde_json::from_slice(&out).unwrap();
    assert_eq!(from_python.len(), 5, "the five Foxglove topics");
    decoded.extend(from_python);
    check_messages(&decoded, &written);
}
