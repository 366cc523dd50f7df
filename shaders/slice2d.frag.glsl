#version 330 core
// One sample of an axis-aligned slice (SPEC 3), composited back to front with
// premultiplied "over" (GL_ONE, GL_ONE_MINUS_SRC_ALPHA).
//
// The plane lies between two layers of the stack (layer l holds the samples
// with index l along the stack's axis, at (l + 0.5) * spacing): each is
// sampled bilinearly and the two are mixed linearly by the plane's position
// between them, which is trilinear interpolation, clamped to the edge layers
// like CLAMP_TO_EDGE (Rezk-Salama et al. 2000).
//
// Opacity correction: the planes are d apart along the axis, so a ray of
// direction dir crosses them d / cos(theta) apart, cos(theta) = dot(dir, n),
// per fragment (with perspective every ray has its own). As in slice3d, each
// plane stands for half the gap to each neighbour, and the first and last
// plane a ray meets also for the stretch to where it enters or leaves the box
// (or starts at the eye): the stretches add up to the ray's exact chord, so a
// homogeneous box composites to 1 - exp(-tau L) from any side, and nothing
// changes in brightness when the stack switches at 45 degrees. Near the ends
// of a ray the gap is split in proportion to how deep each plane lies in the
// chord (capped at d/2), so a plane's share fades to 0 at the box surface.
//
// Variants: SHADING (Blinn-Phong headlight on interpolated gradients from a
// gradient stack), MIP (writes the table coordinate for GL_MAX blending;
// mip_resolve.frag.glsl applies the transfer function), RAY_END (an opaque
// surface ends each ray at the view depth u_ray_end holds for its pixel, as
// slice3d's RAY_END: planes behind it are dropped and the last plane in front
// stands for the stretch up to it, as at the box's far face).

in vec3 v_position;
flat in float v_plane;

uniform sampler2DArray u_stack;   // one chunk of the stack: layers [u_layer_base, u_layer_base + u_chunk_layers)
#include "transfer_lookup.glsl"
uniform mat3 u_to_stack;          // volume frame -> (u, v) texture coordinate in a layer and layer coordinate
uniform vec3 u_stack_offset;
uniform float u_layers;           // layers in the whole stack
uniform float u_layer_base;
uniform float u_chunk_layers;
uniform vec3 u_extent;            // the box is [0, u_extent] in the volume's frame
uniform vec3 u_eye;               // perspective centre of projection, volume frame
uniform vec3 u_view;              // unit view direction (the rays of an orthographic camera)
uniform vec3 u_normal;            // unit plane normal: the stack's axis, pointing away from the eye
uniform bool u_perspective;
uniform float u_sample_distance;  // d, between planes along u_normal
uniform float u_first_plane;      // lattice indices of the nearest and farthest plane drawn
uniform float u_last_plane;
uniform vec2 u_value_map;         // data value = texel * x + y
uniform vec2 u_table_map;         // table coordinate = data value * x + y

#ifdef RAY_END
uniform sampler2D u_ray_end;  // per pixel: depth along u_view from u_eye where the ray ends
#endif

#ifdef SHADING
uniform sampler2DArray u_gradient_stack;  // data values per world unit, chunked like u_stack
uniform float u_gradient_threshold;       // below it there is no normal
uniform vec4 u_shading;                   // ambient, diffuse, specular, shininess
#endif

out vec4 frag_color;

// The stack at stack coordinate q: layers floor(q.z) and floor(q.z) + 1,
// each clamped to the stack, then to this chunk (a plane exactly on a layer
// may round to the neighbouring pair; the clamped one then has weight ~0).
vec4 sample_stack(sampler2DArray stack, vec3 q) {
  float below = floor(q.z);
  float top = u_chunk_layers - 1.0;
  float l0 = clamp(clamp(below, 0.0, u_layers - 1.0) - u_layer_base, 0.0, top);
  float l1 = clamp(clamp(below + 1.0, 0.0, u_layers - 1.0) - u_layer_base, 0.0, top);
  return mix(texture(stack, vec3(q.xy, l0)), texture(stack, vec3(q.xy, l1)), q.z - below);
}

#include "optical_depth.glsl"

void main() {
  vec3 p = v_position;
  vec3 q = u_to_stack * p + u_stack_offset;
  float value = sample_stack(u_stack, q).r * u_value_map.x + u_value_map.y;
  float table_coordinate = value * u_table_map.x + u_table_map.y;

#ifdef MIP
  frag_color = vec4(table_coordinate, 0.0, 0.0, 1.0);
#else
  vec3 to_sample = p - u_eye;
  float eye_distance = length(to_sample);
  vec3 dir = u_perspective ? to_sample / eye_distance : u_view;
  float cos_theta = max(dot(dir, u_normal), 1e-6);

  // The ray p + t dir inside the box: t in [t0, t1], t0 <= 0 <= t1 (p is on a slice).
  vec3 safe = mix(dir, vec3(1e-30), lessThan(abs(dir), vec3(1e-30)));
  vec3 ta = -p / safe;
  vec3 tb = (u_extent - p) / safe;
  vec3 tmin = min(ta, tb), tmax = max(ta, tb);
  float t0 = max(max(tmin.x, tmin.y), tmin.z);
  float t1 = min(min(tmax.x, tmax.y), tmax.z);
  if (u_perspective) t0 = max(t0, -eye_distance);
#ifdef RAY_END
  // Depth grows along the ray by dot(dir, u_view) per unit of t (1 orthographic).
  float depth_per_t = max(dot(dir, u_view), 1e-6);
  float end_t = (texelFetch(u_ray_end, ivec2(gl_FragCoord.xy), 0).r - dot(to_sample, u_view)) / depth_per_t;
  if (end_t < 0.0) discard;
  t1 = min(t1, end_t);
#endif
  // Distances along the normal from this plane back to the ray's start and on to its end.
  float before = max(-t0 * cos_theta, 0.0);
  float after = max(t1 * cos_theta, 0.0);
  float d = u_sample_distance;
  bool has_previous = v_plane - 1.0 >= u_first_plane && before >= d;
  bool has_next = v_plane + 1.0 <= u_last_plane && after >= d;
  float ray_length = plane_stretch(before, after, has_previous, has_next, d) / cos_theta;

  vec4 entry = transfer_entry(table_coordinate);
  float alpha = opacity(entry.a * ray_length);
  vec3 color = entry.rgb * alpha;
#ifdef SHADING
  color = headlight(color, alpha, sample_stack(u_gradient_stack, q).xyz, u_gradient_threshold, -dir, u_shading);
#endif
  frag_color = vec4(color, alpha);
#endif
}
