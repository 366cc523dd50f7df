#version 330 core
// Classifies and composites one sheet (front to back): the sheet holds
// sum w v (red) and sum w (green) of the trilinear kernels at this pixel's
// point in the sheet's plane. Where the weights sum to 1 the point lies in a
// cell all of whose corners were splatted and sum w v is the clamped
// trilinear field; elsewhere the cell is transparent (render/footprint.h).
// The test allows 1% short of 1 (a kernel's fragment lost to the
// rasteriser's snapping at its polygon's edge, where its weight is ~0) and
// divides by the sum.
// The sample stands for its ray's stretch from halfway to the previous plane
// to halfway to the next, or to the box face where the ray enters or leaves
// before that plane (as slice3d's plane_stretch does), so a homogeneous box
// adds up to its exact chord.
uniform sampler2D u_sheet;
uniform sampler1D u_transfer;
uniform vec2 u_table_map;        // table coordinate = value * x + y
uniform float u_sheet_depth;     // camera depth Z of the sheet's plane
uniform float u_d;               // the spacing of the planes in Z
uniform float u_near;            // rays start at this depth (the eye with perspective)
uniform vec3 u_box_min;          // the box, volume frame
uniform vec3 u_box_max;
// This pixel's ray P(Z) = A + Z B in the volume frame, A and B affine in the
// window position: A = a[0] + x a[1] + y a[2], likewise B.
uniform vec3 u_ray_a[3];
uniform vec3 u_ray_b[3];

out vec4 frag_color;

#include "optical_depth.glsl"

void main() {
  vec2 s = texelFetch(u_sheet, ivec2(gl_FragCoord.xy), 0).rg;
  if (s.g < 0.99) discard;
  vec4 entry = texture(u_transfer, (s.r / s.g) * u_table_map.x + u_table_map.y);
  if (entry.a <= 0.0) discard;
  vec2 p = gl_FragCoord.xy;
  vec3 a = u_ray_a[0] + p.x * u_ray_a[1] + p.y * u_ray_a[2];
  vec3 b = u_ray_b[0] + p.x * u_ray_b[1] + p.y * u_ray_b[2];
  vec3 inv = 1.0 / b;   // +-inf along an axis the ray is parallel to: the slab test still holds
  vec3 t0 = (u_box_min - a) * inv, t1 = (u_box_max - a) * inv;
  vec3 near3 = min(t0, t1), far3 = max(t0, t1);
  float z0 = max(max(max(near3.x, near3.y), near3.z), u_near);
  float z1 = min(min(far3.x, far3.y), far3.z);
  float z = u_sheet_depth;
  float lower = z - u_d < z0 ? z - z0 : 0.5 * u_d;
  float upper = z + u_d > z1 ? z1 - z : 0.5 * u_d;
  float alpha = opacity(entry.a * max(lower + upper, 0.0) * length(b));
  frag_color = vec4(entry.rgb * alpha, alpha);
}
