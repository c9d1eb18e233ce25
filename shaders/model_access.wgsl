// Bindings and accessors of the packed buffers; offsets and sizes are the
// constants generated from src/gpu/layout.rs and prepended to this source,
// and so are the robot's structure as constant tables (parents, branches,
// the spheres' bodies and slots, the slots' rows: GpuLayout::wgsl_tables),
// and `model_at(o)`, word o of the packed model: a read of a storage
// buffer bound after these (the generic kernel) or of WGSL constants
// composed for this robot (the specialised one, GpuLayout::wgsl_model).
// The loops over bodies, spheres, joints and slots are unrolled
// (`#unroll`), so each call of these accessors gets a literal index once
// the driver inlines it.
// The step reads `state` and `out` (the fault flags) and writes the next
// state and outputs into `state_next` and `out_next`, buffers of their own:
// no copy per step, and tensors taken from the state before the step keep
// their values. Those two are the only buffers it writes, and they are
// outside Burn's pools (GpuStepper::output_buffer), so every other buffer is
// bound read-only, the caller's pooled tensors too: wgpu tracks usage per
// buffer and refuses one bound read-only and read-write in a dispatch.

#include "spatial.wgsl"

@group(0) @binding(0) var<storage, read> params: array<f32>;
@group(0) @binding(1) var<storage, read> heights: array<f32>;
@group(0) @binding(2) var<storage, read> state: array<f32>;
@group(0) @binding(3) var<storage, read> targets: array<f32>;
@group(0) @binding(4) var<storage, read> env_params: array<f32>;
@group(0) @binding(5) var<storage, read> out: array<f32>;
@group(0) @binding(6) var<storage, read_write> state_next: array<f32>;
@group(0) @binding(7) var<storage, read_write> out_next: array<f32>;

fn mv3(o: u32) -> vec3<f32> { return vec3<f32>(model_at(o), model_at(o + 1u), model_at(o + 2u)); }
fn mm3(o: u32) -> mat3x3<f32> { return mat3x3<f32>(mv3(o), mv3(o + 3u), mv3(o + 6u)); }
fn bf(i: u32, field: u32) -> f32 { return model_at(i * B_STRIDE + field); }
fn body_parent(i: u32) -> u32 { return PARENT[i]; }
fn branch_start(i: u32) -> u32 { return BRANCH_START[i]; }
fn branch_end(i: u32) -> u32 { return BRANCH_END[i]; }
// Body i > 0 is b or one of b's ancestors.
fn on_path(b: u32, i: u32) -> bool { return ON_PATH[b * NB + i] != 0u; }
fn sphere_body(c: u32) -> u32 { return SPHERE_BODY[c]; }
fn joint_axis(i: u32) -> vec3<f32> { return mv3(i * B_STRIDE + B_AXIS); }
fn cf(c: u32, field: u32) -> f32 { return model_at(NB * B_STRIDE + c * C_STRIDE + field); }
fn contact_center(c: u32) -> vec3<f32> { return mv3(NB * B_STRIDE + c * C_STRIDE + C_CENTER); }
fn pv3(o: u32) -> vec3<f32> { return vec3<f32>(params[o], params[o + 1u], params[o + 2u]); }
// Contact-solve slots: the row in slot s (-1: padding), the slots of a
// sphere's normal and of a joint's limit.
fn slot_row(s: u32) -> i32 { return SLOT_ROW[s]; }
fn sphere_slot(c: u32) -> u32 { return SPHERE_SLOT[c]; }
fn limit_slot(j: u32) -> u32 { return LIMIT_SLOT[j]; }
fn leg_record(l: u32) -> u32 { return NB * B_STRIDE + NC * C_STRIDE + NS * S_STRIDE + l * L_STRIDE; }
fn leg_joint(l: u32, k: u32) -> u32 { return LEG_JOINTS[3u * l + k]; }
