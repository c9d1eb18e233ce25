//! Every WGSL file (the video shader too), composed with its includes and the layout constants of
//! each shipped robot, parses and validates with naga (no GPU needed), and
//! the constants the shaders index with are exactly the Rust layout's.

mod common;

use common::*;
use pronk::gpu::layout::{body, param, KernelVariant};
use pronk::gpu::shader_source::{compose, private_bytes, SHADERS};
use pronk::gpu::stepper::DEFAULT_WORKGROUP;
use pronk::gpu::GpuLayout;
use wgpu::naga;

fn validate(src: &str) -> Result<naga::Module, String> {
    let module = naga::front::wgsl::parse_str(src).map_err(|e| e.emit_to_string(src))?;
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::all(),
    )
    .validate(&module)
    .map_err(|e| format!("{e:?}"))?;
    Ok(module)
}

/// The layout constants and the model words of `name` for `variant`.
fn prelude(name: &str, variant: KernelVariant) -> String {
    let robot = shipped(name);
    let layout = GpuLayout::new(&robot.model);
    let packed = layout.pack_model(&robot.model, &robot.actuators());
    layout.wgsl_prelude(DEFAULT_WORKGROUP, variant, &packed)
}

#[test]
fn every_shader_validates_for_every_robot() {
    for name in SHIPPED {
        for variant in [KernelVariant::Specialised, KernelVariant::Generic] {
            let consts = prelude(name, variant);
            for (file, _) in SHADERS {
                let src = compose(file, &consts).unwrap();
                if let Err(e) = validate(&src) {
                    panic!("{file} for {name} ({variant:?}) does not validate:\n{e}");
                }
            }
        }
    }
}

/// The specialised kernel's constants are the packed model's words, bit
/// for bit (infinite joint limits included).
#[test]
fn specialised_model_constants_are_the_packed_words() {
    let words = [1.0f32, -0.0, f32::INFINITY, f32::NEG_INFINITY, 1.0e-30, 0.1];
    let src = GpuLayout::wgsl_model(KernelVariant::Specialised, &words);
    let hex: Vec<u32> = src
        .split("0x")
        .skip(1)
        .map(|w| u32::from_str_radix(&w[..8], 16).unwrap())
        .collect();
    assert_eq!(hex, words.map(f32::to_bits));
    assert!(
        src.contains(&format!("array<u32, {}>", words.len())),
        "{src}"
    );
    let a1 = prelude("a1", KernelVariant::Specialised);
    assert!(
        !a1.contains("binding(6)"),
        "the specialised kernel binds no model"
    );
    assert!(prelude("a1", KernelVariant::Generic).contains("binding(6)"));
}

#[test]
fn the_video_shader_validates() {
    let src = pronk::record::scene_render::SHADER;
    if let Err(e) = validate(src) {
        panic!("scene_render.wgsl does not validate:\n{e}");
    }
}

#[test]
fn stepper_has_one_entry_point_with_the_declared_bindings() {
    for (variant, count) in [(KernelVariant::Specialised, 6), (KernelVariant::Generic, 7)] {
        let src = compose("stepper.wgsl", &prelude("a1", variant)).unwrap();
        let m = validate(&src).unwrap();
        assert_eq!(m.entry_points.len(), 1);
        assert_eq!(m.entry_points[0].name, "main");
        assert_eq!(m.entry_points[0].workgroup_size, [DEFAULT_WORKGROUP, 1, 1]);
        let mut bindings: Vec<u32> = m
            .global_variables
            .iter()
            .filter_map(|(_, g)| g.binding.as_ref().map(|b| b.binding))
            .collect();
        bindings.sort_unstable();
        assert_eq!(bindings, (0..count).collect::<Vec<u32>>(), "{variant:?}");
    }
}

#[test]
fn wgsl_constants_mirror_the_rust_layout() {
    let layout = GpuLayout::new(&shipped("a1").model);
    let consts = layout.wgsl_constants(DEFAULT_WORKGROUP);
    let m = validate(&consts).unwrap();
    let value = |name: &str| -> u32 {
        let (_, c) = m
            .constants
            .iter()
            .find(|(_, c)| c.name.as_deref() == Some(name))
            .unwrap_or_else(|| panic!("{name}"));
        match m.global_expressions[c.init] {
            naga::Expression::Literal(naga::Literal::U32(v)) => v,
            ref other => panic!("{name}: {other:?}"),
        }
    };
    assert_eq!(value("B_STRIDE"), body::STRIDE);
    assert_eq!(value("B_ICOM"), body::ICOM);
    assert_eq!(value("P_NUM_ENVS"), param::NUM_ENVS);
    assert_eq!(value("NB"), 13);
    assert_eq!(value("NJ"), 12);
    assert_eq!(value("S_QD"), 13 + 12);
    assert_eq!(value("O_SPHERE_POS"), 12 + 3 * 9);
    assert_eq!(value("O_SPHERE_VEL"), 12 + 6 * 9);
    assert_eq!(value("O_FAULT"), 12 + 9 * 9);
    assert_eq!(
        value("O_FAULT") + 1,
        layout.out_width(),
        "the fault flag is last"
    );
    // Every field of a body record fits in the stride, with no overlap.
    assert!(body::UPPER < body::STRIDE && body::ICOM + 9 <= body::ARMATURE);
}

#[test]
fn private_workspace_is_read_off_the_shader() {
    // 10 f32 and a vec3<f32> (12 bytes by WGSL's layout); workgroup memory
    // is not private.
    let src = "var<private> a: array<f32, 10>;\nvar<private> b: vec3<f32>;\n\
               var<workgroup> c: array<f32, 100>;\n\
               @compute @workgroup_size(1) fn main() { a[0] = b.x; c[0] = 1.0; }";
    assert_eq!(private_bytes(src).unwrap(), 52);
    for name in SHIPPED {
        let layout = GpuLayout::new(&shipped(name).model);
        let src = compose("stepper.wgsl", &prelude(name, KernelVariant::Generic)).unwrap();
        let bytes = private_bytes(&src).unwrap();
        // At least the Delassus matrix (MAXR² f32) and the per-body
        // articulated inertias (27 f32 each, twice: model and ABA).
        let rows = layout.max_rows() as u64;
        let nb = layout.nb as u64;
        let floor = 4 * (rows * rows + 2 * 27 * nb);
        assert!(bytes >= floor, "{name}: {bytes} B < {floor} B");
        println!("{name}: {bytes} B private per invocation ({rows} rows)");
    }
}
