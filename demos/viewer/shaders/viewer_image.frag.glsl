#version 330 core
// The renderer's premultiplied frame over the background (SPEC 3). A frame
// the interaction budget drew smaller than the panel is upsampled
// bilinearly (premultiplied colours interpolate correctly); at the panel's
// own size every fragment lands on a texel centre, so texel = fragment.
uniform sampler2D u_image;
uniform ivec2 u_origin;      // the panel's lower-left corner in framebuffer pixels
uniform ivec2 u_panel_size;
uniform ivec2 u_image_size;
uniform vec3 u_background;
out vec4 color;
vec4 texel(ivec2 p) { return texelFetch(u_image, clamp(p, ivec2(0), u_image_size - 1), 0); }
void main() {
  vec2 p = (gl_FragCoord.xy - vec2(u_origin)) * vec2(u_image_size) / vec2(u_panel_size) - 0.5;
  ivec2 i = ivec2(floor(p));
  vec2 f = p - vec2(i);
  vec4 c = mix(mix(texel(i), texel(i + ivec2(1, 0)), f.x), mix(texel(i + ivec2(0, 1)), texel(i + ivec2(1, 1)), f.x), f.y);
  color = vec4(c.rgb + (1.0 - c.a) * u_background, 1.0);
}
