#version 330 core
// A host's framebuffer (ParaView's): lamina's premultiplied frame, blended
// "over" what the host drew (GL_ONE, GL_ONE_MINUS_SRC_ALPHA). The frame's
// pixel (0, 0) is the host viewport's lower-left corner.
uniform sampler2D u_frame;
uniform ivec2 u_viewport_origin;

out vec4 frag_color;

void main() { frag_color = texelFetch(u_frame, ivec2(gl_FragCoord.xy) - u_viewport_origin, 0); }
