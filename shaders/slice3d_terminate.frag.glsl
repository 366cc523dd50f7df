#version 330 core
// Early ray termination (slice3d, front to back): marks the pixels whose
// accumulated opacity exceeds the terminal opacity by writing depth 0, so
// the depth test (GL_LESS against a cleared 1) rejects the later slices
// there before they are shaded. Draws into a framebuffer holding only the
// depth buffer, so the colour texture it reads is not a render target.
uniform sampler2D u_accumulated;
uniform float u_terminal_opacity;

void main() {
  if (texelFetch(u_accumulated, ivec2(gl_FragCoord.xy), 0).a <= u_terminal_opacity) discard;
  gl_FragDepth = 0.0;
}
