#version 330 core
// A host's framebuffer (ParaView's): lamina's premultiplied frame, blended
// "over" what the host drew (GL_ONE, GL_ONE_MINUS_SRC_ALPHA). The frame's
// pixel (0, 0) is the host pixel u_viewport_origin (the viewport's
// lower-left corner, moved by a shift of the host's projection); host
// pixels off the frame keep what the host drew.
uniform sampler2D u_frame;
uniform ivec2 u_viewport_origin;

out vec4 frag_color;

void main() {
  ivec2 texel = ivec2(gl_FragCoord.xy) - u_viewport_origin;
  if (any(lessThan(texel, ivec2(0))) || any(greaterThanEqual(texel, textureSize(u_frame, 0)))) discard;
  frag_color = texelFetch(u_frame, texel, 0);
}
