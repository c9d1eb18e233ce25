//! MCAP recordings of a few envs (`pronk play --record`, `pronk eval
//! --record`) for Foxglove and Rerun: messages under Foxglove's published
//! schema names, stamped with simulation time, the Foxglove topics in
//! Protobuf (the default: Foxglove and Rerun) or JSON
//! ([`Encoding`]), pronk's own topics in JSON.
//!
//! | topic | schema | what |
//! |---|---|---|
//! | `/tf` | `foxglove.FrameTransforms` | world → `env<e>/<body>` for every body, every step |
//! | `/robot` | `foxglove.SceneUpdate` | each recorded robot drawn in the world frame, every step: its contact spheres and a line per link (the URDFs have no visual meshes) |
//! | `/terrain` | `foxglove.SceneUpdate` | the heightfield as triangles (at most 200 × 200 samples), once |
//! | `/joint_states` | `pronk.JointStates` (JSON) | per env: joint names, positions (rad), velocities (rad/s), torques (N·m) |
//! | `/task` | `pronk.TaskStep` (JSON) | per env: command, action, reward terms of the step |
//! | `/robot_points` | `foxglove.PointCloud` | the robots again as points, every step: sphere centres (orange) and points along each link (blue), for viewers without `SceneUpdate` (Rerun) |
//! | `/terrain_points` | `foxglove.PointCloud` | the heightfield's samples as grey points, once |
//!
//! Attachments: the run's resolved `config.toml` and the robot's URDF.

use std::borrow::Cow;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

use glam::{Quat, Vec3};
use serde_json::{json, Value};

use super::foxglove_encoding::{Encoding, Entity, Points, Transform};
use crate::model::RobotModel;
use crate::physics::kinematics::Kinematics;
use crate::physics::BatchState;
use crate::terrain::Heightfield;

/// The recording's topics with their schema names, in channel order.
pub const TOPICS: [(&str, &str); 7] = [
    ("/tf", "foxglove.FrameTransforms"),
    ("/robot", "foxglove.SceneUpdate"),
    ("/terrain", "foxglove.SceneUpdate"),
    ("/joint_states", "pronk.JointStates"),
    ("/task", "pronk.TaskStep"),
    ("/robot_points", "foxglove.PointCloud"),
    ("/terrain_points", "foxglove.PointCloud"),
];

/// Channel indices into [`TOPICS`].
const TF: usize = 0;
const ROBOT: usize = 1;
const TERRAIN: usize = 2;
const JOINTS: usize = 3;
const TASK: usize = 4;
const ROBOT_POINTS: usize = 5;
const TERRAIN_POINTS: usize = 6;

/// Largest number of heightfield samples per side drawn in `/terrain`.
const TERRAIN_SAMPLES: usize = 200;

/// Points per link segment in `/robot_points`, ends included.
pub const POINTS_PER_LINK: usize = 20;

/// Points per contact sphere in `/robot_points`: its centre and three
/// great circles (in the world's xy, yz and zx planes) of 16 points.
pub const POINTS_PER_SPHERE: usize = 1 + 3 * 16;

const SPHERE_COLOR: [f32; 4] = [0.9, 0.5, 0.1, 1.0];
const LINK_COLOR: [f32; 4] = [0.2, 0.4, 0.9, 1.0];
const TERRAIN_COLOR: [f32; 4] = [0.6, 0.6, 0.6, 1.0];

/// An MCAP file being written.
pub struct Recording {
    writer: mcap::Writer<BufWriter<File>>,
    channels: Vec<u16>,
    encoding: Encoding,
    envs: Vec<usize>,
    model: RobotModel,
    kin: Kinematics,
    sequence: u32,
}

fn err(path: &Path) -> impl Fn(mcap::McapError) -> String + '_ {
    move |e| format!("{}: {e}", path.display())
}

/// The JSON Schema of `/joint_states`: per recorded env its index, the
/// joints' names and their positions (rad), velocities (rad/s) and torques
/// (N·m), in the model's joint order.
fn joint_states_schema() -> Value {
    let numbers = json!({"type": "array", "items": {"type": "number"}});
    let env = json!({"type": "object", "properties": {
        "env": {"type": "integer", "minimum": 0},
        "names": {"type": "array", "items": {"type": "string"}},
        "position": numbers, "velocity": numbers, "effort": numbers,
    }});
    envs_schema("pronk.JointStates", env)
}

/// A pronk topic's schema: `{"envs": [entry, ...]}`, one entry per
/// recorded env.
fn envs_schema(title: &str, entry: Value) -> Value {
    json!({"title": title, "type": "object",
        "properties": {"envs": {"type": "array", "items": entry}}})
}

/// The schema record and channel encoding of topic `name`: pronk's own
/// topics are JSON in either encoding, `/task`'s entries as
/// `task_entry` says.
fn schema_of(
    encoding: Encoding,
    name: &str,
    task_entry: &Value,
) -> (&'static str, Vec<u8>, &'static str) {
    let pronk = |v: Value| ("jsonschema", v.to_string().into_bytes(), "json");
    match name {
        "pronk.JointStates" => pronk(joint_states_schema()),
        "pronk.TaskStep" => pronk(envs_schema(name, task_entry.clone())),
        _ => {
            let (e, data) = encoding.schema(name);
            (e, data, encoding.message_encoding())
        }
    }
}

fn rgba8(c: [f32; 4]) -> [u8; 4] {
    c.map(|v| (v * 255.0).round() as u8)
}

impl Recording {
    /// Start a recording of envs `envs` of `model` on `terrain` at `path`
    /// (which must not exist), its Foxglove topics in `encoding`, `/task`'s
    /// per-env entries described by the JSON Schema `task_entry` (an
    /// object schema: Foxglove reads the fields it names), with
    /// `attachments` (name, media type, bytes); writes the terrain at
    /// time 0.
    pub fn create(
        path: &Path,
        model: &RobotModel,
        terrain: &Heightfield,
        envs: Vec<usize>,
        encoding: Encoding,
        task_entry: &Value,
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
            let (schema_encoding, data, message_encoding) = schema_of(encoding, name, task_entry);
            let s = writer
                .add_schema(name, schema_encoding, &data)
                .map_err(err(path))?;
            channels.push(
                writer
                    .add_channel(s, topic, message_encoding, &BTreeMap::new())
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
            encoding,
            envs,
            model: model.clone(),
            kin: Kinematics::new(model),
            sequence: 0,
        };
        let (triangles, samples) = terrain_mesh(terrain);
        let scene = encoding.scene_update(0, &[terrain_entity(triangles)]);
        r.write(TERRAIN, 0, &scene).map_err(err(path))?;
        let points = Points {
            colors: vec![rgba8(TERRAIN_COLOR); samples.len()],
            positions: samples,
        };
        let cloud = encoding.point_cloud(0, &points);
        r.write(TERRAIN_POINTS, 0, &cloud).map_err(err(path))?;
        Ok(r)
    }

    fn write(&mut self, channel: usize, ns: u64, data: &[u8]) -> Result<(), mcap::McapError> {
        self.sequence += 1;
        self.writer.write_to_known_channel(
            &mcap::records::MessageHeader {
                channel_id: self.channels[channel],
                sequence: self.sequence,
                log_time: ns,
                publish_time: ns,
            },
            data,
        )
    }

    /// One step at simulation time `ns` (nanoseconds): the recorded envs'
    /// bodies, robots and joints from `batch`, and `task[i]` (any JSON, for
    /// the i-th recorded env) on `/task`.
    pub fn record(&mut self, ns: u64, batch: &BatchState, task: Vec<Value>) -> Result<(), String> {
        let (mut transforms, mut entities, mut joints) = (Vec::new(), Vec::new(), Vec::new());
        let mut points = Points {
            positions: Vec::new(),
            colors: Vec::new(),
        };
        let nj = batch.num_joints;
        for &e in &self.envs.clone() {
            let s = batch.env(e);
            self.kin.update(&self.model, &s);
            let m = &self.model;
            for (b, body) in m.bodies.iter().enumerate() {
                let p = &self.kin.pose_world[b];
                transforms.push(Transform {
                    child: format!("env{e}/{}", body.name),
                    translation: p.trans.into(),
                    rotation: Quat::from_mat3a(&p.rot),
                });
            }
            let spheres: Vec<(Vec3, f32)> = m
                .contacts
                .iter()
                .map(|c| (self.kin.point_world(c.body, c.center), 2.0 * c.radius))
                .collect();
            let segments: Vec<[Vec3; 2]> = (1..m.num_bodies())
                .map(|b| {
                    let a: Vec3 = self.kin.pose_world[m.bodies[b].parent].trans.into();
                    [a, self.kin.pose_world[b].trans.into()]
                })
                .collect();
            for (c, d) in &spheres {
                points.positions.extend(sphere_points(*c, 0.5 * d));
                let n = points.positions.len() - points.colors.len();
                points
                    .colors
                    .extend(std::iter::repeat_n(rgba8(SPHERE_COLOR), n));
            }
            for [a, b] in &segments {
                for k in 0..POINTS_PER_LINK {
                    let t = k as f32 / (POINTS_PER_LINK - 1) as f32;
                    points.positions.push(a.lerp(*b, t));
                    points.colors.push(rgba8(LINK_COLOR));
                }
            }
            entities.push(Entity {
                id: format!("env{e}"),
                spheres,
                sphere_color: SPHERE_COLOR,
                segments,
                line_color: LINK_COLOR,
                line_thickness: 0.02,
                triangles: vec![],
                triangle_color: TERRAIN_COLOR,
            });
            joints.push(json!({
                "env": e,
                "names": m.joints.iter().map(|j| j.name.clone()).collect::<Vec<_>>(),
                "position": &batch.joint_pos[e * nj..(e + 1) * nj],
                "velocity": &batch.joint_vel[e * nj..(e + 1) * nj],
                "effort": &batch.joint_torque[e * nj..(e + 1) * nj],
            }));
        }
        let enc = self.encoding;
        let io = |e: mcap::McapError| e.to_string();
        self.write(TF, ns, &enc.frame_transforms(ns, &transforms))
            .map_err(io)?;
        self.write(ROBOT, ns, &enc.scene_update(ns, &entities))
            .map_err(io)?;
        self.write(ROBOT_POINTS, ns, &enc.point_cloud(ns, &points))
            .map_err(io)?;
        let joints = json!({ "envs": joints }).to_string();
        self.write(JOINTS, ns, joints.as_bytes()).map_err(io)?;
        let task = json!({ "envs": task }).to_string();
        self.write(TASK, ns, task.as_bytes()).map_err(io)
    }

    /// Write the summary and close the file.
    pub fn finish(mut self) -> Result<(), String> {
        self.writer.finish().map(|_| ()).map_err(|e| e.to_string())
    }
}

/// The heightfield in the world frame, at most [`TERRAIN_SAMPLES`]
/// samples per side: a triangle list (three points each) and the samples.
fn terrain_mesh(t: &Heightfield) -> (Vec<Vec3>, Vec<Vec3>) {
    let step = |n: usize| n.div_ceil(TERRAIN_SAMPLES).max(1);
    let (sx, sy) = (step(t.nx), step(t.ny));
    let xs: Vec<usize> = (0..t.nx).step_by(sx).chain([t.nx - 1]).collect();
    let ys: Vec<usize> = (0..t.ny).step_by(sy).chain([t.ny - 1]).collect();
    let at = |ix: usize, iy: usize| {
        Vec3::new(
            t.origin[0] + ix as f32 * t.spacing,
            t.origin[1] + iy as f32 * t.spacing,
            t.heights[iy * t.nx + ix],
        )
    };
    let mut triangles = Vec::new();
    for w in ys.windows(2).filter(|w| w[0] != w[1]) {
        for v in xs.windows(2).filter(|v| v[0] != v[1]) {
            let (a, b, c, d) = (
                at(v[0], w[0]),
                at(v[1], w[0]),
                at(v[1], w[1]),
                at(v[0], w[1]),
            );
            triangles.extend([a, b, c, a, c, d]);
        }
    }
    let dedup = |v: &[usize]| {
        let mut v = v.to_vec();
        v.dedup();
        v
    };
    let (xs, ys) = (dedup(&xs), dedup(&ys));
    let samples = ys
        .iter()
        .flat_map(|&iy| xs.iter().map(move |&ix| (ix, iy)))
        .map(|(ix, iy)| at(ix, iy))
        .collect();
    (triangles, samples)
}

/// A sphere as [`POINTS_PER_SPHERE`] points: the centre, then three great
/// circles.
fn sphere_points(center: Vec3, radius: f32) -> impl Iterator<Item = Vec3> {
    let circle = move |k: usize| {
        let a = k as f32 * std::f32::consts::TAU / 16.0;
        radius * Vec3::new(a.cos(), a.sin(), 0.0)
    };
    let arcs = (0..16).flat_map(move |k| {
        let p = circle(k);
        [p, Vec3::new(0.0, p.x, p.y), Vec3::new(p.y, 0.0, p.x)]
    });
    std::iter::once(center).chain(arcs.map(move |p| center + p))
}

fn terrain_entity(triangles: Vec<Vec3>) -> Entity {
    Entity {
        id: "terrain".into(),
        spheres: vec![],
        sphere_color: SPHERE_COLOR,
        segments: vec![],
        line_color: LINK_COLOR,
        line_thickness: 0.0,
        triangles,
        triangle_color: TERRAIN_COLOR,
    }
}
