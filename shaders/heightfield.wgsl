// Bilinear heightfield sample, mirrors src/terrain/heightfield.rs.
// Returns (height, normal.x, normal.y, normal.z).

#include "model_access.wgsl"

fn height_and_normal(x: f32, y: f32) -> vec4<f32> {
    let nx = u32(params[P_HF_NX]);
    let ny = u32(params[P_HF_NY]);
    let sp = params[P_HF_SPACING];
    let gx = (x - params[P_HF_ORIGIN]) / sp;
    let gy = (y - params[P_HF_ORIGIN + 1u]) / sp;
    let fx = clamp(gx, 0.0, f32(nx - 1u));
    let fy = clamp(gy, 0.0, f32(ny - 1u));
    let ix = min(u32(fx), nx - 2u);
    let iy = min(u32(fy), ny - 2u);
    let u = fx - f32(ix);
    let v = fy - f32(iy);
    let h00 = heights[iy * nx + ix];
    let h10 = heights[iy * nx + ix + 1u];
    let h01 = heights[(iy + 1u) * nx + ix];
    let h11 = heights[(iy + 1u) * nx + ix + 1u];
    let h = h00 * (1.0 - u) * (1.0 - v) + h10 * u * (1.0 - v) + h01 * (1.0 - u) * v + h11 * u * v;
    // Beyond an edge the height is the edge's: no slope across it there.
    let inside_x = select(0.0, 1.0, gx == fx);
    let inside_y = select(0.0, 1.0, gy == fy);
    let dhdx = inside_x * ((h10 - h00) * (1.0 - v) + (h11 - h01) * v) / sp;
    let dhdy = inside_y * ((h01 - h00) * (1.0 - u) + (h11 - h10) * u) / sp;
    return vec4<f32>(h, normalize(vec3<f32>(-dhdx, -dhdy, 1.0)));
}
