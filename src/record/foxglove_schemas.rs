//! Foxglove's published Protobuf schemas (foxglove/schemas, `proto/`), as
//! the `google.protobuf.FileDescriptorSet` an MCAP schema record carries
//! for `protobuf` channels: one file per message, named and numbered as
//! Foxglove publishes them, so that Foxglove and Rerun (whose MCAP importer
//! turns Foxglove Protobuf messages into its own archetypes) recognise
//! them. Only the messages pronk's recordings use, with every field.

use super::protobuf_wire::Message;

/// A field's type (`FieldDescriptorProto.Type`).
#[derive(Clone, Copy)]
enum Kind {
    Double = 1,
    Int64 = 3,
    Int32 = 5,
    Fixed32 = 7,
    Bool = 8,
    Str = 9,
    Msg = 11,
    Bytes = 12,
    Enum = 14,
}

/// One field: name, number, type, repeated, and for messages and enums
/// the type's full name.
struct Field(&'static str, u32, Kind, bool, &'static str);

/// One message in its own file: package, name, the files it imports, its
/// fields and its nested enums (name, values).
struct Spec {
    package: &'static str,
    name: &'static str,
    imports: &'static [&'static str],
    fields: &'static [Field],
    enums: &'static [(&'static str, &'static [(&'static str, i32)])],
}

use Kind::*;

const fn f(name: &'static str, n: u32, k: Kind) -> Field {
    Field(name, n, k, false, "")
}
const fn m(name: &'static str, n: u32, ty: &'static str) -> Field {
    Field(name, n, Msg, false, ty)
}
const fn rep(name: &'static str, n: u32, ty: &'static str) -> Field {
    Field(name, n, Msg, true, ty)
}
const fn e(name: &'static str, n: u32, ty: &'static str) -> Field {
    Field(name, n, Enum, false, ty)
}

const fn spec(
    name: &'static str,
    imports: &'static [&'static str],
    fields: &'static [Field],
) -> Spec {
    Spec {
        package: "foxglove",
        name,
        imports,
        fields,
        enums: &[],
    }
}

const TIMESTAMP: &str = "google.protobuf.Timestamp";
const DURATION: &str = "google.protobuf.Duration";
const POSE: &str = "foxglove.Pose";
const COLOR: &str = "foxglove.Color";
const VECTOR3: &str = "foxglove.Vector3";

/// `foxglove.Vector3`'s and `foxglove.Point3`'s fields.
const XYZ: &[Field] = &[f("x", 1, Double), f("y", 2, Double), f("z", 3, Double)];

/// `foxglove.CubePrimitive`'s and `foxglove.SpherePrimitive`'s fields.
const POSE_SIZE_COLOR: &[Field] = &[
    m("pose", 1, POSE),
    m("size", 2, VECTOR3),
    m("color", 3, COLOR),
];

/// The messages, in no particular order (files are found by name).
const SPECS: &[Spec] = &[
    Spec {
        package: "google.protobuf",
        name: "Timestamp",
        imports: &[],
        fields: &[f("seconds", 1, Int64), f("nanos", 2, Int32)],
        enums: &[],
    },
    Spec {
        package: "google.protobuf",
        name: "Duration",
        imports: &[],
        fields: &[f("seconds", 1, Int64), f("nanos", 2, Int32)],
        enums: &[],
    },
    spec("Vector3", &[], XYZ),
    spec("Point3", &[], XYZ),
    spec(
        "Quaternion",
        &[],
        &[
            f("x", 1, Double),
            f("y", 2, Double),
            f("z", 3, Double),
            f("w", 4, Double),
        ],
    ),
    spec(
        "Color",
        &[],
        &[
            f("r", 1, Double),
            f("g", 2, Double),
            f("b", 3, Double),
            f("a", 4, Double),
        ],
    ),
    spec(
        "Pose",
        &["Quaternion", "Vector3"],
        &[
            m("position", 1, VECTOR3),
            m("orientation", 2, "foxglove.Quaternion"),
        ],
    ),
    spec("KeyValuePair", &[], &[f("key", 1, Str), f("value", 2, Str)]),
    spec(
        "FrameTransform",
        &["Quaternion", "Vector3", "google/protobuf/timestamp"],
        &[
            m("timestamp", 1, TIMESTAMP),
            f("parent_frame_id", 2, Str),
            f("child_frame_id", 3, Str),
            m("translation", 4, VECTOR3),
            m("rotation", 5, "foxglove.Quaternion"),
        ],
    ),
    spec(
        "FrameTransforms",
        &["FrameTransform"],
        &[rep("transforms", 1, "foxglove.FrameTransform")],
    ),
    Spec {
        enums: &[("Type", &[("MATCHING_ID", 0), ("ALL", 1)])],
        ..spec(
            "SceneEntityDeletion",
            &["google/protobuf/timestamp"],
            &[
                m("timestamp", 1, TIMESTAMP),
                e("type", 2, "foxglove.SceneEntityDeletion.Type"),
                f("id", 3, Str),
            ],
        )
    },
    spec(
        "ArrowPrimitive",
        &["Color", "Pose"],
        &[
            m("pose", 1, POSE),
            f("shaft_length", 2, Double),
            f("shaft_diameter", 3, Double),
            f("head_length", 4, Double),
            f("head_diameter", 5, Double),
            m("color", 6, COLOR),
        ],
    ),
    spec(
        "CubePrimitive",
        &["Color", "Pose", "Vector3"],
        POSE_SIZE_COLOR,
    ),
    spec(
        "SpherePrimitive",
        &["Color", "Pose", "Vector3"],
        POSE_SIZE_COLOR,
    ),
    spec(
        "CylinderPrimitive",
        &["Color", "Pose", "Vector3"],
        &[
            m("pose", 1, POSE),
            m("size", 2, VECTOR3),
            f("bottom_scale", 3, Double),
            f("top_scale", 4, Double),
            m("color", 5, COLOR),
        ],
    ),
    Spec {
        enums: &[(
            "Type",
            &[("LINE_STRIP", 0), ("LINE_LOOP", 1), ("LINE_LIST", 2)],
        )],
        ..spec(
            "LinePrimitive",
            &["Color", "Point3", "Pose"],
            &[
                e("type", 1, "foxglove.LinePrimitive.Type"),
                m("pose", 2, POSE),
                f("thickness", 3, Double),
                f("scale_invariant", 4, Bool),
                rep("points", 5, "foxglove.Point3"),
                m("color", 6, COLOR),
                rep("colors", 7, COLOR),
                Field("indices", 8, Fixed32, true, ""),
            ],
        )
    },
    spec(
        "TriangleListPrimitive",
        &["Color", "Point3", "Pose"],
        &[
            m("pose", 1, POSE),
            rep("points", 2, "foxglove.Point3"),
            m("color", 3, COLOR),
            rep("colors", 4, COLOR),
            Field("indices", 5, Fixed32, true, ""),
        ],
    ),
    spec(
        "TextPrimitive",
        &["Color", "Pose"],
        &[
            m("pose", 1, POSE),
            f("billboard", 2, Bool),
            f("font_size", 3, Double),
            f("scale_invariant", 4, Bool),
            m("color", 5, COLOR),
            f("text", 6, Str),
        ],
    ),
    spec(
        "ModelPrimitive",
        &["Color", "Pose", "Vector3"],
        &[
            m("pose", 1, POSE),
            m("scale", 2, VECTOR3),
            m("color", 3, COLOR),
            f("override_color", 4, Bool),
            f("url", 5, Str),
            f("media_type", 6, Str),
            f("data", 7, Bytes),
        ],
    ),
    spec(
        "SceneEntity",
        &[
            "ArrowPrimitive",
            "CubePrimitive",
            "CylinderPrimitive",
            "KeyValuePair",
            "LinePrimitive",
            "ModelPrimitive",
            "SpherePrimitive",
            "TextPrimitive",
            "TriangleListPrimitive",
            "google/protobuf/duration",
            "google/protobuf/timestamp",
        ],
        &[
            m("timestamp", 1, TIMESTAMP),
            f("frame_id", 2, Str),
            f("id", 3, Str),
            m("lifetime", 4, DURATION),
            f("frame_locked", 5, Bool),
            rep("metadata", 6, "foxglove.KeyValuePair"),
            rep("arrows", 7, "foxglove.ArrowPrimitive"),
            rep("cubes", 8, "foxglove.CubePrimitive"),
            rep("spheres", 9, "foxglove.SpherePrimitive"),
            rep("cylinders", 10, "foxglove.CylinderPrimitive"),
            rep("lines", 11, "foxglove.LinePrimitive"),
            rep("triangles", 12, "foxglove.TriangleListPrimitive"),
            rep("texts", 13, "foxglove.TextPrimitive"),
            rep("models", 14, "foxglove.ModelPrimitive"),
        ],
    ),
    spec(
        "SceneUpdate",
        &["SceneEntity", "SceneEntityDeletion"],
        &[
            rep("deletions", 1, "foxglove.SceneEntityDeletion"),
            rep("entities", 2, "foxglove.SceneEntity"),
        ],
    ),
    Spec {
        enums: &[(
            "NumericType",
            &[
                ("UNKNOWN", 0),
                ("UINT8", 1),
                ("INT8", 2),
                ("UINT16", 3),
                ("INT16", 4),
                ("UINT32", 5),
                ("INT32", 6),
                ("FLOAT32", 7),
                ("FLOAT64", 8),
            ],
        )],
        ..spec(
            "PackedElementField",
            &[],
            &[
                f("name", 1, Str),
                Field("offset", 2, Fixed32, false, ""),
                e("type", 3, "foxglove.PackedElementField.NumericType"),
            ],
        )
    },
    spec(
        "PointCloud",
        &["PackedElementField", "Pose", "google/protobuf/timestamp"],
        &[
            m("timestamp", 1, TIMESTAMP),
            f("frame_id", 2, Str),
            m("pose", 3, POSE),
            Field("point_stride", 4, Fixed32, false, ""),
            rep("fields", 5, "foxglove.PackedElementField"),
            f("data", 6, Bytes),
        ],
    ),
];

impl Spec {
    /// The file's name: `foxglove/<Name>.proto`, or protobuf's own for the
    /// well-known types.
    fn file(&self) -> String {
        if self.package == "foxglove" {
            format!("foxglove/{}.proto", self.name)
        } else {
            format!("google/protobuf/{}.proto", self.name.to_lowercase())
        }
    }

    /// This message's `FileDescriptorProto` (proto3).
    fn file_descriptor(&self) -> Message {
        let mut msg = Message::default();
        msg.string(1, self.name);
        for fd in self.fields {
            let Field(name, number, kind, repeated, ty) = fd;
            let mut field = Message::default();
            field
                .string(1, name)
                .int(3, *number as i64)
                .int(4, if *repeated { 3 } else { 1 })
                .int(5, *kind as i64);
            if !ty.is_empty() {
                field.string(6, &format!(".{ty}"));
            }
            field.string(10, &json_name(name));
            msg.message(2, field);
        }
        for (name, values) in self.enums {
            let mut en = Message::default();
            en.string(1, name);
            for (v, n) in *values {
                let mut value = Message::default();
                value.string(1, v).int(2, *n as i64);
                en.message(2, value);
            }
            msg.message(4, en);
        }
        let mut file = Message::default();
        file.string(1, &self.file()).string(2, self.package);
        for i in self.imports {
            file.string(3, &import_file(i));
        }
        file.message(4, msg).string(12, "proto3");
        file
    }
}

/// An import as a file name: a sibling message's file or a
/// `google/protobuf/...` path.
fn import_file(import: &str) -> String {
    if import.contains('/') {
        format!("{import}.proto")
    } else {
        format!("foxglove/{import}.proto")
    }
}

/// protobuf's JSON name of a field: `lower_snake` to `lowerCamel`.
fn json_name(name: &str) -> String {
    let mut out = String::new();
    let mut upper = false;
    for c in name.chars() {
        if c == '_' {
            upper = true;
        } else if upper {
            out.push(c.to_ascii_uppercase());
            upper = false;
        } else {
            out.push(c);
        }
    }
    out
}

fn spec_of_file(file: &str) -> &'static Spec {
    SPECS
        .iter()
        .find(|s| s.file() == file)
        .unwrap_or_else(|| panic!("no schema file {file}"))
}

/// The serialised `FileDescriptorSet` for the message `full_name` (e.g.
/// `foxglove.SceneUpdate`): its file and every file it imports,
/// dependencies first. Panics for a message not in this table (the names
/// are pronk's own constants).
pub fn file_descriptor_set(full_name: &str) -> Vec<u8> {
    let root = SPECS
        .iter()
        .find(|s| format!("{}.{}", s.package, s.name) == full_name)
        .unwrap_or_else(|| panic!("no Foxglove schema {full_name}"));
    let mut order: Vec<String> = Vec::new();
    visit(&root.file(), &mut order);
    let mut set = Message::default();
    for file in &order {
        set.message(1, spec_of_file(file).file_descriptor());
    }
    set.0
}

/// Depth-first: a file's imports before the file, each once.
fn visit(file: &str, order: &mut Vec<String>) {
    if order.iter().any(|f| f == file) {
        return;
    }
    for i in spec_of_file(file).imports {
        visit(&import_file(i), order);
    }
    order.push(file.to_string());
}

/// The JSON Schema of the message `full_name` in Foxglove's JSON encoding
/// (the form Foxglove's JSON schemas give it): doubles and integers as
/// numbers, `bytes` as base64 strings, times and durations as `{sec,
/// nsec}`, enums as their integer values, every nested message and array
/// item spelled out (Foxglove's parser needs them). Panics for a message
/// not in this table.
pub fn json_schema(full_name: &str) -> serde_json::Value {
    let mut schema = message_json_schema(full_name);
    schema["title"] = full_name.into();
    schema
}

fn message_json_schema(full_name: &str) -> serde_json::Value {
    use serde_json::{json, Map, Value};
    if full_name == TIMESTAMP || full_name == DURATION {
        let part = json!({"type": "integer", "minimum": 0});
        return json!({"type": "object", "properties": {"sec": part, "nsec": part}});
    }
    let spec = SPECS
        .iter()
        .find(|s| format!("{}.{}", s.package, s.name) == full_name)
        .unwrap_or_else(|| panic!("no Foxglove schema {full_name}"));
    let mut props = Map::new();
    for Field(name, _, kind, repeated, ty) in spec.fields {
        let one = match kind {
            Double => json!({"type": "number"}),
            Int64 | Int32 | Enum => json!({"type": "integer"}),
            Fixed32 => json!({"type": "integer", "minimum": 0}),
            Bool => json!({"type": "boolean"}),
            Str => json!({"type": "string"}),
            Bytes => json!({"type": "string", "contentEncoding": "base64"}),
            Msg => message_json_schema(ty),
        };
        let field: Value = if *repeated {
            json!({"type": "array", "items": one})
        } else {
            one
        };
        props.insert(name.to_string(), field);
    }
    json!({"type": "object", "properties": props})
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every type a field names, and every import, is in the table, and
    /// every file a schema's set holds is one it reaches through imports.
    #[test]
    fn every_reference_resolves() {
        for s in SPECS {
            for i in s.imports {
                spec_of_file(&import_file(i));
            }
            for Field(name, _, kind, _, ty) in s.fields {
                if matches!(kind, Msg) {
                    let (pkg, n) = ty.rsplit_once('.').unwrap();
                    let target = SPECS
                        .iter()
                        .find(|t| t.package == pkg && t.name == n)
                        .unwrap_or_else(|| panic!("{}.{name}: no {ty}", s.name));
                    let file = target.file();
                    assert!(
                        file == s.file() || s.imports.iter().any(|i| import_file(i) == file),
                        "{}.{name}: {file} is not imported",
                        s.name
                    );
                }
            }
        }
        assert_eq!(json_name("parent_frame_id"), "parentFrameId");
        let set = file_descriptor_set("foxglove.SceneUpdate");
        assert!(set.len() > 1000);
    }
}
