#version 330 core
// Classifies and composites (front to back) the slab of a ray between two
// neighbouring sheets. Each sheet holds, at this pixel's point in its plane,
// sum w v (red), sum w (green), sum w' v (blue) and sum w' (alpha) of the
// trilinear kernels, w' the weight's derivative along the ray per unit of
// camera depth. Where the weights sum to 1 the point lies in a cell all of
// whose corners were splatted, and red and blue are the clamped trilinear
// field and its slope along the ray; elsewhere the cell is transparent
// (render/footprint.h). The test allows 1% short of 1 (a kernel's fragment
// lost to the rasteriser's snapping at its polygon's edge, where its weight
// is ~0) and divides by the sum. The value is then v = sum w v / sum w and
// its slope, by the quotient rule, (sum w' v - v sum w') / sum w: the sheets'
// sum w' is not 0 (a kernel's slope does not vanish at its edge, where its
// weight does), and sum w' v / sum w alone gave a ray through a constant
// field a slope in proportion to its value, which carried a step colour
// map's rays across their jumps.
//
// Where both sheets hold the field, the value between them is the cubic
// Hermite curve through their values and slopes. Where only one does, its
// tangent line stands for its half of the slab, or for the whole stretch to
// the box face where the ray enters or leaves inside the slab (as slice3d's
// plane_stretch does), so a homogeneous box adds up to its exact chord. The
// stretch is integrated as kPieces homogeneous pieces. Against point samples
// (each sheet's value for its half-slabs) this cuts the error on the CT
// volumes several-fold at 0.5 and 1 sheet per voxel (lamina bench;
// docs/modes.md, splatting).
uniform sampler2D u_front;       // the sheet at camera depth u_sheet_depth - u_d
uniform sampler2D u_back;        // the sheet at u_sheet_depth
#include "transfer_lookup.glsl"
uniform vec2 u_table_map;        // table coordinate = value * x + y
uniform float u_sheet_depth;     // camera depth Z of the back sheet's plane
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

// Pieces per slab, each a transfer-function fetch: more cut the error a
// little for a fetch each (docs/performance.md, "What was tried and not kept").
const int kPieces = 2;

// A homogeneous piece of value v and ray length `length`, premultiplied.
vec4 piece(float v, float length) {
  vec4 entry = transfer_entry(v * u_table_map.x + u_table_map.y);
  float alpha = opacity(entry.a * length);
  return vec4(entry.rgb * alpha, alpha);
}

// The Hermite curve at fraction s of the slab from its ends' values and slopes (per slab).
float hermite(float vf, float mf, float vb, float mb, float s) {
  float s2 = s * s, s3 = s2 * s;
  return (2.0 * s3 - 3.0 * s2 + 1.0) * vf + (s3 - 2.0 * s2 + s) * mf + (3.0 * s2 - 2.0 * s3) * vb + (s3 - s2) * mb;
}

void main() {
  ivec2 pixel = ivec2(gl_FragCoord.xy);
  vec4 f = texelFetch(u_front, pixel, 0);
  vec4 k = texelFetch(u_back, pixel, 0);
  bool has_front = f.g >= 0.99, has_back = k.g >= 0.99;
  if (!has_front && !has_back) discard;
  vec2 p = gl_FragCoord.xy;
  vec3 b = u_ray_b[0] + p.x * u_ray_b[1] + p.y * u_ray_b[2];
  float back_z = u_sheet_depth, front_z = back_z - u_d;
  // Values, and slopes per slab (d times per unit of depth).
  float vf = f.r / f.g, mf = (f.b - vf * f.a) / f.g * u_d, vb = k.r / k.g, mb = (k.b - vb * k.a) / k.g * u_d;
  // The depths [lo, hi] this slab composites: all of it between two points
  // in the box, else a half or the stretch to where the ray enters or leaves.
  float lo = front_z, hi = back_z;
  if (!has_front || !has_back) {
    vec3 a = u_ray_a[0] + p.x * u_ray_a[1] + p.y * u_ray_a[2];
    vec3 inv = 1.0 / b;   // +-inf along an axis the ray is parallel to: the slab test still holds
    vec3 t0 = (u_box_min - a) * inv, t1 = (u_box_max - a) * inv;
    vec3 near3 = min(t0, t1), far3 = max(t0, t1);
    float z0 = max(max(max(near3.x, near3.y), near3.z), u_near);
    float z1 = min(min(far3.x, far3.y), far3.z);
    if (!has_front) lo = front_z < z0 ? z0 : back_z - 0.5 * u_d;
    if (!has_back) hi = back_z > z1 ? z1 : front_z + 0.5 * u_d;
    lo = max(lo, z0);
    hi = min(hi, z1);
  }
  float piece_length = max(hi - lo, 0.0) * length(b) / float(kPieces);
  vec4 sum = vec4(0.0);
  for (int i = 0; i < kPieces; ++i) {
    float s = (mix(lo, hi, (float(i) + 0.5) / float(kPieces)) - front_z) / u_d;
    float v = !has_front ? vb + mb * (s - 1.0) : !has_back ? vf + mf * s : hermite(vf, mf, vb, mb, s);
    sum += (1.0 - sum.a) * piece(v, piece_length);
  }
  frag_color = sum;
}
