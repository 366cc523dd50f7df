#version 330 core
// Composites one sheet buffer onto the image (premultiplied "over"): the
// sheet holds optical depth D (alpha) and colour times optical depth (rgb)
// of its slab, so alpha = 1 - exp(-D) with the extinction-weighted mean
// colour, exact for a slab of constant colour.
uniform sampler2D u_sheet;

out vec4 frag_color;

#include "optical_depth.glsl"

void main() {
  vec4 s = texelFetch(u_sheet, ivec2(gl_FragCoord.xy), 0);
  if (s.a <= 0.0) discard;
  float alpha = opacity(s.a);
  frag_color = vec4(s.rgb * (alpha / s.a), alpha);
}
