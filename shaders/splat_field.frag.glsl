#version 330 core
// A block's eight trilinear kernels at this pixel's point p in the sheet's
// plane (render/footprint.h, field_kernel): adds sum w v (red), sum w
// (green) and sum w' v (blue, w' the weight's derivative along the pixel's
// ray per unit of camera depth) to the sheet buffer. Each kernel is a product
// of per-axis weights:
// the tent max(0, 1 - |u|) from its centre, but 1 up to the box's face and 0
// beyond it for a voxel on that face, and 0 for a voxel past the volume
// (their slopes: -sign(u) inside the tent, 0 on the flat part). The
// kernels of all voxels sum to 1 inside the box and to 0 outside it, so
// nothing reaches past the faces; splat_sheet.frag.glsl classifies the sum.
flat in vec3 v_origin;
flat in vec4 v_values0;
flat in vec4 v_values1;

// The plane's point at window position (x, y), in voxel units: origin + x dx + y dy.
uniform vec3 u_plane_origin;
uniform vec3 u_plane_dx;
uniform vec3 u_plane_dy;
uniform vec3 u_dims;   // the volume's voxels per axis
// The pixel's ray direction per unit of camera depth, voxel units: r0 + x r1 + y r2.
uniform vec3 u_ray_step[3];

out vec4 frag_color;

// The per-axis weights at p of the voxel with indices `index`, and in
// `slope` their derivatives along the axes.
vec3 axis_weights(vec3 p, vec3 index, out vec3 slope) {
  vec3 u = p - (index + 0.5);
  vec3 a = abs(u);
  vec3 on_face = max(vec3(equal(index, vec3(0.0))) * vec3(lessThan(u, vec3(0.0))),
                     vec3(equal(index, u_dims - 1.0)) * vec3(greaterThanEqual(u, vec3(0.0))));
  vec3 inside = vec3(lessThan(index, u_dims));
  vec3 tent = vec3(lessThan(a, vec3(1.0)));
  slope = -sign(u) * tent * (1.0 - on_face) * inside;
  vec3 w = mix(max(vec3(1.0) - a, vec3(0.0)), vec3(lessThanEqual(a, vec3(0.5))), on_face);
  return w * inside;
}

void main() {
  vec2 xy = gl_FragCoord.xy;
  vec3 p = u_plane_origin + xy.x * u_plane_dx + xy.y * u_plane_dy;
  vec3 r = u_ray_step[0] + xy.x * u_ray_step[1] + xy.y * u_ray_step[2];
  vec3 s0, s1;
  vec3 w0 = axis_weights(p, v_origin, s0), w1 = axis_weights(p, v_origin + 1.0, s1);
  // Derivatives along the ray.
  s0 *= r;
  s1 *= r;
  // Entry dx + 2 dy of the block's values at one dz, and their weights in x and y.
  vec4 wxy = vec4(w0.x * w0.y, w1.x * w0.y, w0.x * w1.y, w1.x * w1.y);
  vec4 dxy = vec4(s0.x * w0.y + w0.x * s0.y, s1.x * w0.y + w1.x * s0.y, s0.x * w1.y + w0.x * s1.y,
                  s1.x * w1.y + w1.x * s1.y);
  float value = dot(v_values0, wxy) * w0.z + dot(v_values1, wxy) * w1.z;
  float slope = dot(v_values0, dxy) * w0.z + dot(v_values0, wxy) * s0.z + dot(v_values1, dxy) * w1.z +
                dot(v_values1, wxy) * s1.z;
  float weight = (w0.x + w1.x) * (w0.y + w1.y) * (w0.z + w1.z);
  frag_color = vec4(value, weight, slope, 0.0);
}
