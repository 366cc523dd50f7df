#version 330 core
// The renderer's premultiplied frame over the background (SPEC 3): the
// texture has the 3D panel's size, so texel = fragment, no filtering.
uniform sampler2D u_image;
uniform ivec2 u_origin;      // the panel's lower-left corner in framebuffer pixels
uniform vec3 u_background;
out vec4 color;
void main() {
  vec4 c = texelFetch(u_image, ivec2(gl_FragCoord.xy) - u_origin, 0);
  color = vec4(c.rgb + (1.0 - c.a) * u_background, 1.0);
}
