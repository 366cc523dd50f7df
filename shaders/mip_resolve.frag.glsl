#version 330 core
// MIP (SPEC 3): the maximum's table coordinate, then the transfer function
// without opacity correction, C = c(m) a(m), A = a(m). Rays that met no
// slice (alpha 0 in the maximum) stay transparent.
uniform sampler2D u_maximum;   // r: table coordinate of the maximum, a: 1 where a slice was drawn
#include "transfer_lookup.glsl"
uniform float u_unit_distance; // d0: a = 1 - exp(-tau d0) inverts the table's extinction

out vec4 frag_color;

void main() {
  vec4 m = texelFetch(u_maximum, ivec2(gl_FragCoord.xy), 0);
  if (m.a < 0.5) {
    frag_color = vec4(0.0);
    return;
  }
  vec4 entry = transfer_entry(m.r);
  float alpha = 1.0 - exp(-entry.a * u_unit_distance);
  frag_color = vec4(entry.rgb * alpha, alpha);
}
