// Bindings and accessors of the packed buffers; offsets and sizes are the
// constants generated from src/gpu/layout.rs and prepended to this source,
// and so is `model_at(o)`, word o of the packed model: a read of a storage
// buffer bound after these (the generic kernel) or of WGSL constants
// composed for this robot (the specialised one, GpuLayout::wgsl_model).
// Every binding is read_write although the kernel only reads the
// parameters, heightfield, targets and env parameters: Burn's tensors are
// slices of pooled buffers, and wgpu tracks usage per buffer, so a read-only
// binding sharing a buffer with the state would conflict (cubecl-wgpu 0.11.3
// makes every binding of its own kernels read_write for this reason,
// backend/wgsl.rs). Read-only bindings need buffers of their own.

#include "spatial.wgsl"

@group(0) @binding(0) var<storage, read_write> params: array<f32>;
@group(0) @binding(1) var<storage, read_write> heights: array<f32>;
@group(0) @binding(2) var<storage, read_write> state: array<f32>;
@group(0) @binding(3) var<storage, read_write> targets: array<f32>;
@group(0) @binding(4) var<storage, read_write> env_params: array<f32>;
@group(0) @binding(5) var<storage, read_write> out: array<f32>;

fn mv3(o: u32) -> vec3<f32> { return vec3<f32>(model_at(o), model_at(o + 1u), model_at(o + 2u)); }
fn mm3(o: u32) -> mat3x3<f32> { return mat3x3<f32>(mv3(o), mv3(o + 3u), mv3(o + 6u)); }
fn bf(i: u32, field: u32) -> f32 { return model_at(i * B_STRIDE + field); }
fn body_parent(i: u32) -> u32 { return u32(bf(i, B_PARENT)); }
fn branch_start(i: u32) -> u32 { return u32(bf(i, B_BRANCH_START)); }
fn branch_end(i: u32) -> u32 { return u32(bf(i, B_BRANCH_END)); }
fn joint_axis(i: u32) -> vec3<f32> { return mv3(i * B_STRIDE + B_AXIS); }
fn cf(c: u32, field: u32) -> f32 { return model_at(NB * B_STRIDE + c * C_STRIDE + field); }
fn contact_center(c: u32) -> vec3<f32> { return mv3(NB * B_STRIDE + c * C_STRIDE + C_CENTER); }
fn pv3(o: u32) -> vec3<f32> { return vec3<f32>(params[o], params[o + 1u], params[o + 2u]); }
// Contact-solve slots: the row in slot s (-1: padding), the slots of a
// sphere's normal and of a joint's limit.
fn slot_row(s: u32) -> i32 { return i32(model_at(NB * B_STRIDE + NC * C_STRIDE + s * S_STRIDE + S_ROW)); }
fn sphere_slot(c: u32) -> u32 { return u32(cf(c, C_SLOT)); }
fn limit_slot(j: u32) -> u32 { return u32(bf(j + 1u, B_LIMIT_SLOT)); }
fn leg_record(l: u32) -> u32 { return NB * B_STRIDE + NC * C_STRIDE + NS * S_STRIDE + l * L_STRIDE; }
fn leg_joint(l: u32, k: u32) -> u32 { return u32(model_at(leg_record(l) + L_JOINTS + k)); }
