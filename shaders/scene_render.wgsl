// Off-screen render of recorded envs (`pronk play --video`): lit
// triangles in the world frame (z up), one view per tile of the frame.
//
// Vertex: world position (m), unit normal, colour; colour.a > 0.5 marks
// ground, drawn with a 0.5 m checker so that motion over flat ground shows.
// The instance index selects the tile's camera.

struct Camera {
    // Clip from world, column-major.
    view_proj: mat4x4<f32>,
    // Eye position (world, m); w unused.
    eye: vec4<f32>,
};

@group(0) @binding(0) var<storage, read> cameras: array<Camera>;

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) colour: vec4<f32>,
    @location(3) @interpolate(flat) tile: u32,
};

@vertex
fn vs_main(
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) colour: vec4<f32>,
    @builtin(instance_index) tile: u32,
) -> VertexOut {
    var out: VertexOut;
    out.clip = cameras[tile].view_proj * vec4<f32>(position, 1.0);
    out.world = position;
    out.normal = normal;
    out.colour = colour;
    out.tile = tile;
    return out;
}

// Direction towards the sun (world, unit).
const SUN: vec3<f32> = vec3<f32>(0.36, 0.48, 0.8);

@fragment
fn fs_main(v: VertexOut) -> @location(0) vec4<f32> {
    var base = v.colour.rgb;
    if (v.colour.a > 0.5) {
        let cell = floor(v.world.xy / 0.5);
        let odd = (i32(cell.x) + i32(cell.y)) & 1;
        base = base * select(1.0, 0.82, odd == 1);
    }
    var n = normalize(v.normal);
    // Two-sided: light the face turned towards the eye.
    if (dot(n, cameras[v.tile].eye.xyz - v.world) < 0.0) {
        n = -n;
    }
    let lambert = max(dot(n, SUN), 0.0);
    return vec4<f32>(base * (0.35 + 0.65 * lambert), 1.0);
}
