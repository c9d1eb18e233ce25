//! The Foxglove messages of a recording as plain data, and their two
//! encodings: Protobuf (Foxglove's published `.proto` schemas, read by
//! Foxglove and by Rerun's MCAP importer) and JSON (Foxglove's JSON
//! schemas, read by Foxglove and by any JSON tool).
//!
//! Frames: every position is in `world` (z up, metres); quaternions are
//! `[x, y, z, w]`; times are simulation nanoseconds.

use glam::{Quat, Vec3};
use serde_json::{json, Value};

use super::foxglove_schemas::{file_descriptor_set, json_schema};
use super::protobuf_wire::Message;

/// How a recording's Foxglove topics are encoded.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum Encoding {
    /// Protobuf with Foxglove's schemas: opens in Foxglove and in Rerun.
    #[default]
    Protobuf,
    /// JSON with Foxglove's JSON schemas: opens in Foxglove; readable with
    /// any JSON tool (Rerun shows these channels as raw messages only).
    Json,
}

/// One frame's pose: `world` → `child`.
pub struct Transform {
    /// The child frame's id, e.g. `env0/base`.
    pub child: String,
    /// The child's origin in `world` (m).
    pub translation: Vec3,
    /// The child's orientation in `world`.
    pub rotation: Quat,
}

/// An RGBA colour, each channel in [0, 1].
pub type Rgba = [f32; 4];

/// A scene entity in the world frame: spheres (centre, diameter), line
/// segments, and one triangle list (three points per triangle).
pub struct Entity {
    /// The entity's id (one entity per id per topic).
    pub id: String,
    /// Spheres: centre (m, world) and diameter (m).
    pub spheres: Vec<(Vec3, f32)>,
    /// The spheres' colour.
    pub sphere_color: Rgba,
    /// Line segments, each its two ends (m, world).
    pub segments: Vec<[Vec3; 2]>,
    /// The segments' colour.
    pub line_color: Rgba,
    /// The segments' thickness (m).
    pub line_thickness: f32,
    /// Triangles, three points each (m, world); none drawn if empty.
    pub triangles: Vec<Vec3>,
    /// The triangles' colour.
    pub triangle_color: Rgba,
}

/// A coloured point cloud in the world frame.
pub struct Points {
    /// Positions (m, world).
    pub positions: Vec<Vec3>,
    /// RGBA colours, one per position.
    pub colors: Vec<[u8; 4]>,
}

/// Bytes per point in a [`Points`] message: x, y, z as f32, then r, g, b,
/// a as u8.
const POINT_STRIDE: u32 = 16;

impl Encoding {
    /// The MCAP channel's message encoding.
    pub fn message_encoding(self) -> &'static str {
        match self {
            Encoding::Protobuf => "protobuf",
            Encoding::Json => "json",
        }
    }

    /// The MCAP schema record for the Foxglove schema `name`: its encoding
    /// and data.
    pub fn schema(self, name: &str) -> (&'static str, Vec<u8>) {
        match self {
            Encoding::Protobuf => ("protobuf", file_descriptor_set(name)),
            Encoding::Json => ("jsonschema", json_schema(name).to_string().into_bytes()),
        }
    }

    /// A `foxglove.FrameTransforms` at time `ns`, all from `world`.
    pub fn frame_transforms(self, ns: u64, transforms: &[Transform]) -> Vec<u8> {
        match self {
            Encoding::Json => {
                let t: Vec<Value> = transforms
                    .iter()
                    .map(|t| {
                        json!({
                            "timestamp": stamp_json(ns), "parent_frame_id": "world",
                            "child_frame_id": t.child, "translation": vec3_json(t.translation),
                            "rotation": quat_json(t.rotation),
                        })
                    })
                    .collect();
                json!({ "transforms": t }).to_string().into_bytes()
            }
            Encoding::Protobuf => {
                let mut m = Message::default();
                for t in transforms {
                    let mut f = Message::default();
                    f.message(1, stamp_pb(ns))
                        .string(2, "world")
                        .string(3, &t.child)
                        .message(4, vec3_pb(t.translation))
                        .message(5, quat_pb(t.rotation));
                    m.message(1, f);
                }
                m.0
            }
        }
    }

    /// A `foxglove.SceneUpdate` at time `ns` adding or replacing
    /// `entities`.
    pub fn scene_update(self, ns: u64, entities: &[Entity]) -> Vec<u8> {
        match self {
            Encoding::Json => {
                let e: Vec<Value> = entities.iter().map(|e| entity_json(ns, e)).collect();
                json!({"deletions": [], "entities": e})
                    .to_string()
                    .into_bytes()
            }
            Encoding::Protobuf => {
                let mut m = Message::default();
                for e in entities {
                    m.message(2, entity_pb(ns, e));
                }
                m.0
            }
        }
    }

    /// A `foxglove.PointCloud` at time `ns` in `world`.
    pub fn point_cloud(self, ns: u64, points: &Points) -> Vec<u8> {
        let data = packed_points(points);
        let fields = [
            ("x", 0, FLOAT32),
            ("y", 4, FLOAT32),
            ("z", 8, FLOAT32),
            ("red", 12, UINT8),
            ("green", 13, UINT8),
            ("blue", 14, UINT8),
            ("alpha", 15, UINT8),
        ];
        match self {
            Encoding::Json => json!({
                "timestamp": stamp_json(ns), "frame_id": "world",
                "pose": pose_json(), "point_stride": POINT_STRIDE,
                "fields": fields.iter().map(|(n, o, t)| json!({"name": n, "offset": o, "type": t})).collect::<Vec<_>>(),
                "data": base64(&data),
            })
            .to_string()
            .into_bytes(),
            Encoding::Protobuf => {
                let mut m = Message::default();
                m.message(1, stamp_pb(ns))
                    .string(2, "world")
                    .message(3, pose_pb())
                    .fixed32(4, POINT_STRIDE);
                for (name, offset, ty) in fields {
                    let mut f = Message::default();
                    f.string(1, name).fixed32(2, offset).int(3, ty);
                    m.message(5, f);
                }
                m.bytes(6, &data);
                m.0
            }
        }
    }
}

/// `PackedElementField.NumericType` values.
const UINT8: i64 = 1;
const FLOAT32: i64 = 7;

fn packed_points(p: &Points) -> Vec<u8> {
    let mut data = Vec::with_capacity(p.positions.len() * POINT_STRIDE as usize);
    for (x, c) in p.positions.iter().zip(&p.colors) {
        for v in x.to_array() {
            data.extend_from_slice(&v.to_le_bytes());
        }
        data.extend_from_slice(c);
    }
    data
}

/// Standard base64 with padding (Foxglove's JSON form of `bytes`).
fn base64(bytes: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for c in bytes.chunks(3) {
        let n = (c[0] as u32) << 16
            | (*c.get(1).unwrap_or(&0) as u32) << 8
            | *c.get(2).unwrap_or(&0) as u32;
        for i in 0..4 {
            if i <= c.len() {
                out.push(A[(n >> (18 - 6 * i) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

fn vec3_json(v: Vec3) -> Value {
    json!({"x": v.x, "y": v.y, "z": v.z})
}

fn quat_json(q: Quat) -> Value {
    json!({"x": q.x, "y": q.y, "z": q.z, "w": q.w})
}

fn color_json(c: Rgba) -> Value {
    json!({"r": c[0], "g": c[1], "b": c[2], "a": c[3]})
}

fn stamp_json(ns: u64) -> Value {
    json!({"sec": ns / 1_000_000_000, "nsec": ns % 1_000_000_000})
}

fn pose_json() -> Value {
    json!({"position": vec3_json(Vec3::ZERO), "orientation": quat_json(Quat::IDENTITY)})
}

fn entity_json(ns: u64, e: &Entity) -> Value {
    let spheres: Vec<Value> = e
        .spheres
        .iter()
        .map(|(c, d)| {
            json!({
                "pose": {"position": vec3_json(*c), "orientation": quat_json(Quat::IDENTITY)},
                "size": vec3_json(Vec3::splat(*d)), "color": color_json(e.sphere_color),
            })
        })
        .collect();
    let lines: Vec<Value> = e
        .segments
        .iter()
        .map(|[a, b]| {
            json!({
                "type": 0, "pose": pose_json(), "thickness": e.line_thickness, "scale_invariant": false,
                "points": [vec3_json(*a), vec3_json(*b)], "color": color_json(e.line_color),
                "colors": [], "indices": [],
            })
        })
        .collect();
    let triangles: Vec<Value> = if e.triangles.is_empty() {
        vec![]
    } else {
        vec![json!({
            "pose": pose_json(), "points": e.triangles.iter().map(|p| vec3_json(*p)).collect::<Vec<_>>(),
            "color": color_json(e.triangle_color), "colors": [], "indices": [],
        })]
    };
    json!({
        "timestamp": stamp_json(ns), "frame_id": "world", "id": e.id,
        "lifetime": {"sec": 0, "nsec": 0}, "frame_locked": false, "metadata": [],
        "arrows": [], "cubes": [], "spheres": spheres, "cylinders": [], "lines": lines,
        "triangles": triangles, "texts": [], "models": []
    })
}

/// `foxglove.Vector3` and `foxglove.Point3` share field numbers.
fn vec3_pb(v: Vec3) -> Message {
    let mut m = Message::default();
    m.double(1, v.x as f64)
        .double(2, v.y as f64)
        .double(3, v.z as f64);
    m
}

fn quat_pb(q: Quat) -> Message {
    let mut m = Message::default();
    m.double(1, q.x as f64)
        .double(2, q.y as f64)
        .double(3, q.z as f64)
        .double(4, q.w as f64);
    m
}

fn color_pb(c: Rgba) -> Message {
    let mut m = Message::default();
    for (i, v) in c.iter().enumerate() {
        m.double(i as u32 + 1, *v as f64);
    }
    m
}

fn stamp_pb(ns: u64) -> Message {
    let mut m = Message::default();
    m.int(1, (ns / 1_000_000_000) as i64)
        .int(2, (ns % 1_000_000_000) as i64);
    m
}

/// A pose at `position` with no rotation.
fn pose_at_pb(position: Vec3) -> Message {
    let mut m = Message::default();
    m.message(1, vec3_pb(position))
        .message(2, quat_pb(Quat::IDENTITY));
    m
}

fn pose_pb() -> Message {
    pose_at_pb(Vec3::ZERO)
}

fn entity_pb(ns: u64, e: &Entity) -> Message {
    let mut m = Message::default();
    m.message(1, stamp_pb(ns))
        .string(2, "world")
        .string(3, &e.id)
        .message(4, Message::default())
        .bool(5, false);
    for (c, d) in &e.spheres {
        let mut s = Message::default();
        s.message(1, pose_at_pb(*c))
            .message(2, vec3_pb(Vec3::splat(*d)))
            .message(3, color_pb(e.sphere_color));
        m.message(9, s);
    }
    for [a, b] in &e.segments {
        let mut l = Message::default();
        l.int(1, 0)
            .message(2, pose_pb())
            .double(3, e.line_thickness as f64)
            .bool(4, false)
            .message(5, vec3_pb(*a))
            .message(5, vec3_pb(*b))
            .message(6, color_pb(e.line_color));
        m.message(11, l);
    }
    if !e.triangles.is_empty() {
        let mut t = Message::default();
        t.message(1, pose_pb());
        for p in &e.triangles {
            t.message(2, vec3_pb(*p));
        }
        t.message(3, color_pb(e.triangle_color));
        m.message(12, t);
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_rfc_4648_vectors() {
        for (i, o) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(i.as_bytes()), o, "{i}");
        }
    }
}
