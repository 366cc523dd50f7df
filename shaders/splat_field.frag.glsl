#version 330 core
// A block's eight trilinear kernels at this pixel's point p in the sheet's
// plane (render/footprint.h, field_kernel): adds sum w v (red), sum w
// (green), sum w' v (blue, w' the weight's derivative along the pixel's
// ray per unit of camera depth) and sum w' (alpha) to the sheet buffer. Each kernel is a product
// of per-axis weights:
// the tent max(0, 1 - |u|) from its centre, but 1 up to the box's face and 0
// beyond it for a voxel on that face, and 0 for a voxel past the volume
// (their slopes: -sign(u) inside the tent, 0 on the flat part). The
// kernels of all voxels sum to 1 inside the box and to 0 outside it, so
// nothing reaches past the faces; splat_sheet.frag.glsl classifies the sum.
flat in vec3 v_origin;
flat in vec4 v_values0;
flat in vec4 v_values1;
flat in vec3 v_first0;   // splat_field.vert.glsl: where the block's voxels lie on the box's faces
flat in vec3 v_last0;
flat in vec3 v_last1;
flat in vec3 v_inside1;
flat in int v_on_face;

// The plane's point at window position (x, y), in voxel units: origin + x dx + y dy.
uniform vec3 u_plane_origin;
uniform vec3 u_plane_dx;
uniform vec3 u_plane_dy;
// The pixel's ray direction per unit of camera depth, voxel units: r0 + x r1 + y r2.
uniform vec3 u_ray_step[3];

out vec4 frag_color;

// The per-axis weights of a voxel at offset u from its centre, and in
// `slope` their derivatives along the axes; `face` 1 where the voxel's
// weight is flat (up to the box's face).
vec3 axis_weights(vec3 u, vec3 face, out vec3 slope) {
  vec3 a = abs(u);
  slope = -sign(u) * vec3(lessThan(a, vec3(1.0))) * (1.0 - face);
  return mix(max(vec3(1.0) - a, vec3(0.0)), vec3(lessThanEqual(a, vec3(0.5))), face);
}

void main() {
  vec2 xy = gl_FragCoord.xy;
  vec3 p = u_plane_origin + xy.x * u_plane_dx + xy.y * u_plane_dy;
  vec3 r = u_ray_step[0] + xy.x * u_ray_step[1] + xy.y * u_ray_step[2];
  vec3 u0 = p - (v_origin + 0.5), u1 = u0 - 1.0;
  // Per axis, each voxel's weight w and its slope along the ray t.
  vec3 w0, w1, t0, t1;
  if (v_on_face != 0) {
    vec3 face0 = max(v_first0 * vec3(lessThan(u0, vec3(0.0))), v_last0 * vec3(greaterThanEqual(u0, vec3(0.0))));
    vec3 face1 = v_last1 * vec3(greaterThanEqual(u1, vec3(0.0)));
    w0 = axis_weights(u0, face0, t0);
    w1 = axis_weights(u1, face1, t1) * v_inside1;
    t0 *= r;
    t1 *= r * v_inside1;
  } else {
    // Most blocks: the tents alone, a branch taken alike by all of a block's fragments.
    w0 = vec3(1.0) - abs(u0);
    w1 = vec3(1.0) - abs(u1);
    t0 = mix(mix(-r, r, lessThan(u0, vec3(0.0))), vec3(0.0), lessThanEqual(w0, vec3(0.0)));
    t1 = mix(mix(-r, r, lessThan(u1, vec3(0.0))), vec3(0.0), lessThanEqual(w1, vec3(0.0)));
    w0 = max(w0, vec3(0.0));
    w1 = max(w1, vec3(0.0));
  }
  // The block's values, entry dx + 2 dy at dz = 0 and 1, and their slopes,
  // interpolated in z, then y (pairs dx = 0, 1), then x.
  vec4 vz = v_values0 * w0.z + v_values1 * w1.z;
  vec4 tz = v_values0 * t0.z + v_values1 * t1.z;
  vec2 vy = vz.xy * w0.y + vz.zw * w1.y;
  vec2 ty = tz.xy * w0.y + tz.zw * w1.y + vz.xy * t0.y + vz.zw * t1.y;
  float value = vy.x * w0.x + vy.y * w1.x;
  float slope = ty.x * w0.x + ty.y * w1.x + vy.x * t0.x + vy.y * t1.x;
  vec3 axis_sum = w0 + w1, axis_slope = t0 + t1;
  float weight = axis_sum.x * axis_sum.y * axis_sum.z;
  float weight_slope = axis_slope.x * axis_sum.y * axis_sum.z + axis_sum.x * axis_slope.y * axis_sum.z +
                       axis_sum.x * axis_sum.y * axis_slope.z;
  frag_color = vec4(value, weight, slope, weight_slope);
}
