#version 330 core
// The volume's premultiplied frame "over" the opaque surface behind it:
// V + (1 - V.a) S. Without a volume (u_has_volume 0) the surface alone.
uniform sampler2D u_surface;
uniform sampler2D u_volume;
uniform bool u_has_volume;

out vec4 frag_color;

void main() {
  vec4 s = texelFetch(u_surface, ivec2(gl_FragCoord.xy), 0);
  vec4 v = u_has_volume ? texelFetch(u_volume, ivec2(gl_FragCoord.xy), 0) : vec4(0.0);
  frag_color = v + (1.0 - v.a) * s;
}
