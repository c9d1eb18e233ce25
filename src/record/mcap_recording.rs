//! MCAP recordings of a few envs (`pronk play --record`, `pronk eval
//! --record`) for Foxglove: JSON messages under Foxglove's published schema
//! names, stamped with simulation time.
//!
//! | topic | schema | what |
//! |---|---|---|
//! | `/tf` | `foxglove.FrameTransforms` | world → `env<e>/<body>` for every body, every step |
//! | `/robot` | `foxglove.SceneUpdate` | each recorded robot drawn in the world frame, every step: its contact spheres and a line per link (the URDFs have no visual meshes) |
//! | `/terrain` | `foxglove.SceneUpdate` | the heightfield as triangles (at most 200 × 200 samples), once |
//! | `/joint_states` | `pronk.JointStates` | per env: joint names, positions (rad), velocities (rad/s), torques (N·m) |
//! | `/task` | `pronk.TaskStep` | per env: command, action, reward terms of the step |
//!
//! Attachments: the run's resolved `config.toml` and the robot's URDF.

use std::borrow::Cow;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

use glam::{Quat, Vec3};
use serde_json::{json, Value};

use crate::model::RobotModel;
use crate::physics::kinematics::Kinematics;
use crate::physics::BatchState;
use crate::terrain::Heightfield;

/// The recording's topics with their schema names, in channel order.
pub const TOPICS: [(&str, &str); 5] = [
    ("/tf", "foxglove.FrameTransforms"),
    ("/robot", "foxglove.SceneUpdate"),
    ("/terrain", "foxglove.SceneUpdate"),
    ("/joint_states", "pronk.JointStates"),
    ("/task", "pronk.TaskStep"),
];

/// Largest number of heightfield samples per side drawn in `/terrain`.
const TERRAIN_SAMPLES: usize = 200;

/// An MCAP file being written.
pub struct Recording {
    writer: mcap::Writer<BufWriter<File>>,
    channels: Vec<u16>,
    envs: Vec<usize>,
    model: RobotModel,
    kin: Kinematics,
    sequence: u32,
}

fn err(path: &Path) -> impl Fn(mcap::McapError) -> String + '_ {
    move |e| format!("{}: {e}", path.display())
}

fn vec3(v: Vec3) -> Value {
    json!({"x": v.x, "y": v.y, "z": v.z})
}

fn quat(q: Quat) -> Value {
    json!({"x": q.x, "y": q.y, "z": q.z, "w": q.w})
}

fn stamp(ns: u64) -> Value {
    json!({"sec": ns / 1_000_000_000, "nsec": ns % 1_000_000_000})
}

/// A scene entity in the world frame with `spheres`, `lines` and
/// `triangles` primitives (Foxglove's `SceneEntity`).
fn entity(
    id: &str,
    ns: u64,
    spheres: Vec<Value>,
    lines: Vec<Value>,
    triangles: Vec<Value>,
) -> Value {
    json!({
        "timestamp": stamp(ns), "frame_id": "world", "id": id,
        "lifetime": {"sec": 0, "nsec": 0}, "frame_locked": false, "metadata": [],
        "arrows": [], "cubes": [], "spheres": spheres, "cylinders": [], "lines": lines,
        "triangles": triangles, "texts": [], "models": []
    })
}

fn identity_pose() -> Value {
    json!({"position": vec3(Vec3::ZERO), "orientation": quat(Quat::IDENTITY)})
}

/// A JSON schema for a schema name: the field names pronk writes.
fn schema(name: &str) -> String {
    let props = match name {
        "foxglove.FrameTransforms" => json!({"transforms": {"type": "array"}}),
        "foxglove.SceneUpdate" => {
            json!({"deletions": {"type": "array"}, "entities": {"type": "array"}})
        }
        "pronk.JointStates" => json!({"envs": {"type": "array"}}),
        _ => json!({"envs": {"type": "array"}}),
    };
    json!({"title": name, "type": "object", "properties": props}).to_string()
}

impl Recording {
    /// Start a recording of envs `envs` of `model` on `terrain` at `path`
    /// (which must not exist), with `attachments` (name, media type,
    /// bytes); writes the terrain at time 0.
    pub fn create(
        path: &Path,
        model: &RobotModel,
        terrain: &Heightfield,
        envs: Vec<usize>,
        attachments: &[(&str, &str, Vec<u8>)],
    ) -> Result<Self, String> {
        if path == Path::new(crate::json_file::STDOUT) {
            return Err("an MCAP recording is written to a file, not to stdout".into());
        }
        crate::json_file::check_target(path)?;
        let file =
            File::create(path).map_err(|e| format!("{}: cannot create: {e}", path.display()))?;
        let mut writer = mcap::Writer::new(BufWriter::new(file)).map_err(err(path))?;
        let mut channels = Vec::new();
        for (topic, name) in TOPICS {
            let s = writer
                .add_schema(name, "jsonschema", schema(name).as_bytes())
                .map_err(err(path))?;
            channels.push(
                writer
                    .add_channel(s, topic, "json", &BTreeMap::new())
                    .map_err(err(path))?,
            );
        }
        for (name, media_type, data) in attachments {
            writer
                .attach(&mcap::Attachment {
                    log_time: 0,
                    create_time: 0,
                    name: name.to_string(),
                    media_type: media_type.to_string(),
                    data: Cow::Borrowed(data),
                })
                .map_err(err(path))?;
        }
        let mut r = Self {
            writer,
            channels,
            envs,
            model: model.clone(),
            kin: Kinematics::new(model),
            sequence: 0,
        };
        let scene = json!({"deletions": [], "entities": [terrain_entity(terrain)]});
        r.write(2, 0, &scene).map_err(err(path))?;
        Ok(r)
    }

    fn write(&mut self, channel: usize, ns: u64, v: &Value) -> Result<(), mcap::McapError> {
        self.sequence += 1;
        self.writer.write_to_known_channel(
            &mcap::records::MessageHeader {
                channel_id: self.channels[channel],
                sequence: self.sequence,
                log_time: ns,
                publish_time: ns,
            },
            v.to_string().as_bytes(),
        )
    }

    /// One step at simulation time `ns` (nanoseconds): the recorded envs'
    /// bodies, robots and joints from `batch`, and `task[i]` (any JSON, for
    /// the i-th recorded env) on `/task`.
    pub fn record(&mut self, ns: u64, batch: &BatchState, task: Vec<Value>) -> Result<(), String> {
        let (mut transforms, mut entities, mut joints) = (Vec::new(), Vec::new(), Vec::new());
        let nj = batch.num_joints;
        for &e in &self.envs.clone() {
            let s = batch.env(e);
            self.kin.update(&self.model, &s);
            let m = &self.model;
            for (b, body) in m.bodies.iter().enumerate() {
                let p = &self.kin.pose_world[b];
                transforms.push(json!({
                    "timestamp": stamp(ns), "parent_frame_id": "world",
                    "child_frame_id": format!("env{e}/{}", body.name),
                    "translation": vec3(p.trans.into()),
                    "rotation": quat(Quat::from_mat3a(&p.rot)),
                }));
            }
            let spheres = m
                .contacts
                .iter()
                .map(|c| {
                    let d = 2.0 * c.radius;
                    json!({
                        "pose": {"position": vec3(self.kin.point_world(c.body, c.center)), "orientation": quat(Quat::IDENTITY)},
                        "size": vec3(Vec3::splat(d)),
                        "color": {"r": 0.9, "g": 0.5, "b": 0.1, "a": 1.0},
                    })
                })
                .collect();
            let links = (1..m.num_bodies())
                .map(|b| {
                    let a: Vec3 = self.kin.pose_world[m.bodies[b].parent].trans.into();
                    let c: Vec3 = self.kin.pose_world[b].trans.into();
                    json!({
                        "type": 0, "pose": identity_pose(), "thickness": 0.02, "scale_invariant": false,
                        "points": [vec3(a), vec3(c)], "color": {"r": 0.2, "g": 0.4, "b": 0.9, "a": 1.0},
                        "colors": [], "indices": [],
                    })
                })
                .collect();
            entities.push(entity(&format!("env{e}"), ns, spheres, links, vec![]));
            joints.push(json!({
                "env": e,
                "names": m.joints.iter().map(|j| j.name.clone()).collect::<Vec<_>>(),
                "position": &batch.joint_pos[e * nj..(e + 1) * nj],
                "velocity": &batch.joint_vel[e * nj..(e + 1) * nj],
                "effort": &batch.joint_torque[e * nj..(e + 1) * nj],
            }));
        }
        let io = |e: mcap::McapError| e.to_string();
        self.write(0, ns, &json!({ "transforms": transforms }))
            .map_err(io)?;
        self.write(1, ns, &json!({"deletions": [], "entities": entities}))
            .map_err(io)?;
        self.write(3, ns, &json!({ "envs": joints })).map_err(io)?;
        self.write(4, ns, &json!({ "envs": task })).map_err(io)
    }

    /// Write the summary and close the file.
    pub fn finish(mut self) -> Result<(), String> {
        self.writer.finish().map(|_| ()).map_err(|e| e.to_string())
    }
}

/// The heightfield as one triangle list in the world frame, at most
/// [`TERRAIN_SAMPLES`] samples per side.
fn terrain_entity(t: &Heightfield) -> Value {
    let step = |n: usize| n.div_ceil(TERRAIN_SAMPLES).max(1);
    let (sx, sy) = (step(t.nx), step(t.ny));
    let xs: Vec<usize> = (0..t.nx).step_by(sx).chain([t.nx - 1]).collect();
    let ys: Vec<usize> = (0..t.ny).step_by(sy).chain([t.ny - 1]).collect();
    let at = |ix: usize, iy: usize| {
        vec3(Vec3::new(
            t.origin[0] + ix as f32 * t.spacing,
            t.origin[1] + iy as f32 * t.spacing,
            t.heights[iy * t.nx + ix],
        ))
    };
    let mut points = Vec::new();
    for w in ys.windows(2).filter(|w| w[0] != w[1]) {
        for v in xs.windows(2).filter(|v| v[0] != v[1]) {
            let (a, b, c, d) = (
                at(v[0], w[0]),
                at(v[1], w[0]),
                at(v[1], w[1]),
                at(v[0], w[1]),
            );
            points.extend([a.clone(), b, c.clone(), a, c, d]);
        }
    }
    let tri = json!({
        "pose": identity_pose(), "points": points,
        "color": {"r": 0.6, "g": 0.6, "b": 0.6, "a": 1.0}, "colors": [], "indices": [],
    });
    entity("terrain", 0, vec![], vec![], vec![tri])
}
