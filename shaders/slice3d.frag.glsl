#version 330 core
// One sample of a view-aligned slice (SPEC 3), composited with premultiplied
// "over" back to front (GL_ONE, GL_ONE_MINUS_SRC_ALPHA) or "under" front to
// back (GL_ONE_MINUS_DST_ALPHA, GL_ONE) for early ray termination.
//
// The sample point is the pixel's own ray met with the fragment's plane,
// computed from gl_FragCoord and the plane index alone, not interpolated
// across the polygon: a pixel samples the same point whichever polygon
// (whole box or brick) covers it, so empty-space skipping changes no pixel.
//
// Each plane stands for a stretch of the fragment's ray: half the gap to
// each neighbouring plane (thickness d along the plane normal, so
// d / cos(theta) along a perspective ray: opacity correction per fragment).
// The first and the last plane a ray crosses stand also for the stretch to
// where the ray enters or leaves the box (or starts at the eye), so the
// stretches of a ray add up to its exact chord and a homogeneous box
// composites to exactly 1 - exp(-tau L) wherever the ray meets a plane.
// Near the ray's ends the gap is split in proportion to how deep each of its
// two planes lies in the chord (capped at d/2), so a plane's share fades to 0
// as it reaches the box surface: where a pixel centre lies on a polygon's edge
// and rasterisation and this shader disagree on whether the ray meets that
// plane, nothing is counted twice or lost.
//
// Variants: SHADING (Blinn-Phong headlight on interpolated gradients),
// MIP (writes the table coordinate for GL_MAX blending; mip_resolve.frag.glsl
// applies the transfer function), PREINTEGRATED (each plane stands for the
// slab to the next plane along its ray, looked up in the pre-integration
// table by the scalars at both ends; the partial pieces from the ray's entry
// to the first plane and from the last plane to its exit are classified as
// above, from the sample at the plane).

flat in float v_plane;

uniform sampler3D u_volume;
uniform sampler1D u_transfer;
uniform vec3 u_extent;        // the box is [0, u_extent] in the volume's frame
uniform vec3 u_eye;           // perspective centre of projection, or a point behind the box (volume frame)
uniform vec3 u_forward;       // unit view direction
uniform vec3 u_pixel_origin;  // image-plane offset of window position (0, 0) from the view axis
uniform vec3 u_pixel_right;   // image-plane step per pixel to the right
uniform vec3 u_pixel_up;      // image-plane step per pixel up
uniform vec3 u_normal;        // unit plane normal (the view direction)
uniform bool u_perspective;
uniform float u_spacing;      // d, between planes along u_normal
uniform float u_first_plane;  // lattice indices of the nearest and farthest plane drawn
uniform float u_last_plane;
uniform vec2 u_value_map;     // data value = texel * x + y
uniform vec2 u_table_map;     // table coordinate = data value * x + y

#ifdef SHADING
uniform sampler3D u_gradient;       // data values per world unit
uniform float u_gradient_threshold; // below it there is no normal
uniform vec4 u_shading;             // ambient, diffuse, specular, shininess
#endif

#ifdef PREINTEGRATED
uniform sampler2D u_preintegrated;  // x: front scalar, y: back scalar; premultiplied slab of thickness d
uniform vec2 u_slab_map;            // its coordinate = data value * x + y
#endif

out vec4 frag_color;

// 1 - exp(-x) without the cancellation of small x.
float opacity(float x) {
  return x < 1e-3 ? x * (1.0 - x * (0.5 - x / 6.0)) : 1.0 - exp(-x);
}

// The part of a gap between two planes that goes to the one whose depth in
// the chord is `mine` (the other's is `theirs`).
float share(float mine, float theirs, float d) {
  float a = clamp(mine, 0.0, 0.5 * d), b = clamp(theirs, 0.0, 0.5 * d);
  return a + b > 0.0 ? a / (a + b) : 0.5;
}

float data_value(vec3 p) {
  return texture(u_volume, p / u_extent).r * u_value_map.x + u_value_map.y;
}

void main() {
  // The pixel's ray and its point on this plane: dot(n, origin + t dir) = k d.
  vec3 image_plane = u_pixel_origin + gl_FragCoord.x * u_pixel_right + gl_FragCoord.y * u_pixel_up;
  vec3 origin = u_perspective ? u_eye : u_eye + image_plane;
  vec3 dir = u_perspective ? normalize(u_forward + image_plane) : u_forward;
  float cos_theta = max(dot(dir, u_normal), 1e-6);
  float t_plane = (v_plane * u_spacing - dot(u_normal, origin)) / cos_theta;
  vec3 p = origin + t_plane * dir;
  float value = data_value(p);
  float table_coordinate = value * u_table_map.x + u_table_map.y;

#ifdef MIP
  frag_color = vec4(table_coordinate, 0.0, 0.0, 1.0);
#else
  // The ray p + t dir inside the box: t in [t0, t1], t0 <= 0 <= t1 (p is on a slice).
  vec3 safe = mix(dir, vec3(1e-30), lessThan(abs(dir), vec3(1e-30)));
  vec3 ta = -p / safe;
  vec3 tb = (u_extent - p) / safe;
  vec3 tmin = min(ta, tb), tmax = max(ta, tb);
  float t0 = max(max(tmin.x, tmin.y), tmin.z);
  float t1 = min(min(tmax.x, tmax.y), tmax.z);
  if (u_perspective) t0 = max(t0, -t_plane);
  // Distances along the normal from this plane back to the ray's start and on to its end.
  float before = max(-t0 * cos_theta, 0.0);
  float after = max(t1 * cos_theta, 0.0);
  float d = u_spacing;
  bool has_previous = v_plane - 1.0 >= u_first_plane && before >= d;
  bool has_next = v_plane + 1.0 <= u_last_plane && after >= d;

  vec4 entry = texture(u_transfer, table_coordinate);
#ifdef PREINTEGRATED
  // The entry piece (first plane only) in front, then the slab to the next
  // plane or, on the last plane, the exit piece.
  vec4 sample_color = vec4(0.0);
  if (!has_previous) {
    float a = opacity(entry.a * before / cos_theta);
    sample_color = vec4(entry.rgb * a, a);
  }
  vec4 behind;
  if (has_next) {
    float slab_length = d / cos_theta;
    float back = data_value(p + slab_length * dir);
    behind = texture(u_preintegrated, vec2(value, back) * u_slab_map.x + u_slab_map.y);
    // The table is for thickness d; a slanted perspective ray crosses
    // d / cos(theta): A' = 1 - (1 - A)^(1 / cos(theta)), colour scaled alike.
    if (u_perspective && behind.a > 0.0) {
      float a = 1.0 - pow(max(1.0 - behind.a, 0.0), 1.0 / cos_theta);
      behind = vec4(behind.rgb * (a / behind.a), a);
    }
  } else {
    float a = opacity(entry.a * after / cos_theta);
    behind = vec4(entry.rgb * a, a);
  }
  sample_color += (1.0 - sample_color.a) * behind;
  vec3 color = sample_color.rgb;
  float alpha = sample_color.a;
#else
  float lower = before, upper = after;
  if (has_previous) lower = d * share(after, before - d, d);
  if (has_next) upper = d * share(before, after - d, d);
  float ray_length = (lower + upper) / cos_theta;
  float alpha = opacity(entry.a * ray_length);
  vec3 color = entry.rgb * alpha;
#endif

#ifdef SHADING
  // Premultiplied: C (ka + kd n.l) + ks (n.l)^p A.
  vec3 g = texture(u_gradient, p / u_extent).xyz;
  float g_length = length(g);
  if (g_length < u_gradient_threshold) {
    color *= u_shading.x + u_shading.y;
  } else {
    vec3 n = -g / g_length;
    vec3 l = u_perspective ? -dir : -u_normal;
    float n_dot_l = max(dot(n, l), 0.0);
    color = color * (u_shading.x + u_shading.y * n_dot_l) + u_shading.z * pow(n_dot_l, u_shading.w) * alpha;
  }
#endif
  frag_color = vec4(color, alpha);
#endif
}
