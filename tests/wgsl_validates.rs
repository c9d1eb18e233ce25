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
        !a1.contains("binding(8)"),
        "the specialised kernel binds no model"
    );
    assert!(prelude("a1", KernelVariant::Generic).contains("binding(8)"));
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
    for (variant, count) in [(KernelVariant::Specialised, 8), (KernelVariant::Generic, 9)] {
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
        // Only the next state and outputs are written; every other buffer
        // (parameters, heightfield, model, state, targets, env parameters,
        // fault flags) is bound read-only.
        for (_, g) in m.global_variables.iter() {
            let naga::AddressSpace::Storage { access } = g.space else {
                continue;
            };
            let name = g.name.as_deref().unwrap_or_default();
            let written = ["state_next", "out_next"].contains(&name);
            let want = if written {
                naga::StorageAccess::LOAD | naga::StorageAccess::STORE
            } else {
                naga::StorageAccess::LOAD
            };
            assert_eq!(access, want, "{variant:?}: {name}");
        }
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
        // At least the contact solve's: per slot its whitened bias at the
        // base (6 f32), impulse, leg velocity, W_rr and 1 / W_rr, and each
        // leg block's lower triangle.
        let rows = layout.max_rows() as u64;
        let (slots, g) = (layout.slots() as u64, layout.max_group_len as u64);
        let floor = 4 * (10 * slots + slots / g * g * (g + 1) / 2);
        assert!(bytes >= floor, "{name}: {bytes} B < {floor} B");
        println!("{name}: {bytes} B private per invocation ({rows} rows)");
    }
}

/// The values of the `u32` or `i32` array constant `name` of `m`.
fn table(m: &naga::Module, name: &str) -> Vec<i64> {
    let (_, c) = m
        .constants
        .iter()
        .find(|(_, c)| c.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("no constant {name}"));
    let naga::Expression::Compose { ref components, .. } = m.global_expressions[c.init] else {
        panic!("{name} is not an array");
    };
    components
        .iter()
        .map(|&h| match m.global_expressions[h] {
            naga::Expression::Literal(naga::Literal::U32(v)) => v as i64,
            naga::Expression::Literal(naga::Literal::I32(v)) => v as i64,
            ref other => panic!("{name}: {other:?}"),
        })
        .collect()
}

/// The structure tables the unrolled loops index are the model's: each
/// body's parent and branch, each sphere's body, each joint's limit slot,
/// and the bodies on each body's path to the base.
#[test]
fn structure_tables_are_the_models() {
    for name in SHIPPED {
        let robot = shipped(name);
        let m = &robot.model;
        let module = validate(&prelude(name, KernelVariant::Specialised)).unwrap();
        let parents = table(&module, "PARENT");
        let want: Vec<i64> = m
            .bodies
            .iter()
            .enumerate()
            .map(|(i, b)| if i == 0 { 0 } else { b.parent as i64 })
            .collect();
        assert_eq!(parents, want, "{name}");
        let branches = m.branches();
        assert_eq!(
            table(&module, "BRANCH_START"),
            branches.iter().map(|r| r.start as i64).collect::<Vec<_>>()
        );
        assert_eq!(
            table(&module, "BRANCH_END"),
            branches.iter().map(|r| r.end as i64).collect::<Vec<_>>()
        );
        let bodies: Vec<i64> = m.contacts.iter().map(|c| c.body as i64).collect();
        assert_eq!(table(&module, "SPHERE_BODY"), bodies, "{name}");
        let nb = m.num_bodies();
        let on_path = table(&module, "ON_PATH");
        for b in 0..nb {
            let mut path = vec![0; nb];
            let mut i = b;
            while i != 0 {
                path[i] = 1;
                i = m.bodies[i].parent;
            }
            assert_eq!(on_path[b * nb..(b + 1) * nb], path[..], "{name}: body {b}");
        }
        // The backward pass's sums: walking bodies nb - 1 down to 1, a
        // body with children finds its own sum in its slot, and a first
        // child finds its parent's slot free (no open sum in it).
        let (slots, opens) = (table(&module, "ACC_SLOT"), table(&module, "ACC_OPEN"));
        let mut owner: Vec<Option<usize>> = vec![None; nb];
        let has_children = |b: usize| (1..nb).any(|i| m.bodies[i].parent == b);
        for i in (1..nb).rev() {
            assert_eq!(slots[i] >= 0, has_children(i), "{name}: body {i}");
            if slots[i] >= 0 {
                assert_eq!(owner[slots[i] as usize], Some(i), "{name}: body {i}'s sum");
                owner[slots[i] as usize] = None;
            }
            let p = m.bodies[i].parent;
            let k = slots[p] as usize;
            let first = (i + 1..nb).all(|c| m.bodies[c].parent != p);
            assert_eq!(opens[i] == 1, first, "{name}: body {i}");
            if first {
                assert_eq!(owner[k], None, "{name}: body {p}'s slot is taken");
                owner[k] = Some(p);
            }
            assert_eq!(owner[k], Some(p), "{name}: body {i}'s parent");
        }
        // A quadruped's: the base's and one leg's at a time.
        assert_eq!(slots.iter().max(), Some(&1), "{name}");
        // Every limit and sphere slot holds its row.
        let rows = table(&module, "SLOT_ROW");
        let nc = m.contacts.len() as i64;
        for (j, &s) in table(&module, "LIMIT_SLOT").iter().enumerate() {
            assert_eq!(rows[s as usize], 3 * nc + j as i64, "{name}: joint {j}");
        }
        for (c, &s) in table(&module, "SPHERE_SLOT").iter().enumerate() {
            assert_eq!(
                rows[s as usize..s as usize + 3],
                [3 * c as i64, 3 * c as i64 + 1, 3 * c as i64 + 2]
            );
        }
    }
}

/// Loops in a block, nested ones included.
fn loops(block: &naga::Block) -> usize {
    block
        .iter()
        .map(|s| match s {
            naga::Statement::Loop {
                body, continuing, ..
            } => 1 + loops(body) + loops(continuing),
            naga::Statement::Block(b) => loops(b),
            naga::Statement::If { accept, reject, .. } => loops(accept) + loops(reject),
            naga::Statement::Switch { cases, .. } => cases.iter().map(|c| loops(&c.body)).sum(),
            _ => 0,
        })
        .sum()
}

/// Composition unrolls every loop over bodies, spheres, joints and slots:
/// the stepper kernel keeps the substep loop, the Gauss–Seidel sweeps and
/// the two that carry a faulted env's fields over, whatever the robot, so
/// that every workspace index is static and lavapipe's loop budget
/// (`GpuLayout::loop_trips_per_substep`) counts one trip per substep and
/// sweep.
#[test]
fn the_stepper_kernel_loops_only_over_substeps_and_sweeps() {
    for name in SHIPPED {
        let src = compose("stepper.wgsl", &prelude(name, KernelVariant::Specialised)).unwrap();
        let m = validate(&src).unwrap();
        let mut per_function: Vec<(String, usize)> = m
            .functions
            .iter()
            .map(|(_, f)| (f.name.clone().unwrap_or_default(), loops(&f.body)))
            .filter(|(_, n)| *n > 0)
            .collect();
        per_function.push(("main".into(), loops(&m.entry_points[0].function.body)));
        per_function.sort();
        let want =
            [("carry_env", 2), ("gauss_seidel", 1), ("main", 1)].map(|(f, n)| (f.to_string(), n));
        assert_eq!(per_function, want, "{name}");
    }
}

/// No shader tests a value against itself (`x == x`, `x != x`): a driver
/// may fold that to a constant, so NaN tests go by the bits (`is_nan`,
/// `finite`).
#[test]
fn no_shader_compares_a_value_with_itself() {
    let operand = |c: char| c.is_ascii_alphanumeric() || "_.[]".contains(c);
    for (file, text) in SHADERS {
        for (n, line) in text.lines().enumerate() {
            let code = line.split("//").next().unwrap_or("");
            for op in [" == ", " != "] {
                for (at, _) in code.match_indices(op) {
                    let left: String = code[..at]
                        .chars()
                        .rev()
                        .take_while(|&c| operand(c))
                        .collect();
                    let left: String = left.chars().rev().collect();
                    let right: String = code[at + op.len()..]
                        .chars()
                        .take_while(|&c| operand(c))
                        .collect();
                    assert!(
                        left.is_empty() || left != right,
                        "{file}:{}: `{left}{op}{right}` compares a value with itself",
                        n + 1
                    );
                }
            }
        }
    }
}
