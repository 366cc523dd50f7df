#version 330 core
// A Gaussian kernel's footprint at one pixel (splat.vert.glsl), for the
// splat mode without sheet buffers: its integral along the pixel's ray, from
// the integrated-kernel table T(r, zeta) (footprint.h), composited at once:
// alpha = 1 - exp(-optical depth), premultiplied colour.

in vec2 v_offset;
flat in vec3 v_conic;
flat in float v_weight;
flat in vec3 v_color;

uniform sampler2D u_kernel;    // T(r, zeta): r along s, zeta along t
uniform vec2 u_radial_map;     // table coordinate = r * x + y
uniform float u_radius;
#ifdef PERSPECTIVE
uniform float u_focal;
uniform vec2 u_viewport;
#endif

out vec4 frag_color;

#include "optical_depth.glsl"

void main() {
  vec2 o = v_offset;
  float r2 = v_conic.x * o.x * o.x + 2.0 * v_conic.y * o.x * o.y + v_conic.z * o.y * o.y;
  if (r2 >= u_radius * u_radius) discard;
  float radial = sqrt(r2) * u_radial_map.x + u_radial_map.y;
  // Ray length per unit of camera depth: 1 / cos(theta) of this pixel's ray.
  float stretch = 1.0;
#ifdef PERSPECTIVE
  vec2 t = (gl_FragCoord.xy - 0.5 * u_viewport) / u_focal;
  stretch = sqrt(1.0 + dot(t, t));
#endif
  float depth = v_weight * stretch * texture(u_kernel, vec2(radial, 1.0)).r;
  float alpha = opacity(depth);
  frag_color = vec4(v_color * alpha, alpha);
}
