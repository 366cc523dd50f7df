#version 330 core
// One orthogonal slice of the volume in grey levels through a window/level,
// with the crosshair (the other two slice planes) and the panel's frame in
// the colours of the axes they hold fixed.
in vec2 v_uv;
uniform sampler3D u_volume;
uniform float u_value_scale;   // data = texel * scale + offset (render/volume_texture.h)
uniform float u_value_offset;
uniform float u_low;           // level - window / 2
uniform float u_window;
uniform vec4 u_image;          // the slice picture inside the panel: offset, size (panel uv)
uniform vec2 u_panel_pixels;   // the panel's size in pixels
uniform vec3 u_t0;             // texture coordinate at the picture's lower-left corner
uniform vec3 u_du;             // texture coordinate change across the picture
uniform vec3 u_dv;             // and up it
uniform vec2 u_cross;          // the crosshair in picture coordinates [0, 1]^2
uniform vec3 u_color_u;        // the plane holding u fixed (the vertical line)
uniform vec3 u_color_v;        // the plane holding v fixed (the horizontal line)
uniform vec3 u_color_frame;
out vec4 color;
void main() {
  vec2 pixel = v_uv * u_panel_pixels;
  if (min(pixel.x, pixel.y) < 1.0 || pixel.x > u_panel_pixels.x - 1.0 || pixel.y > u_panel_pixels.y - 1.0) {
    color = vec4(u_color_frame, 1.0);
    return;
  }
  vec2 q = (v_uv - u_image.xy) / u_image.zw;
  if (any(lessThan(q, vec2(0.0))) || any(greaterThan(q, vec2(1.0)))) {
    color = vec4(0.08, 0.08, 0.08, 1.0);
    return;
  }
  vec2 picture_pixels = u_image.zw * u_panel_pixels;
  vec2 off = abs(q - u_cross) * picture_pixels;
  if (off.x < 0.5) {
    color = vec4(u_color_u, 1.0);
    return;
  }
  if (off.y < 0.5) {
    color = vec4(u_color_v, 1.0);
    return;
  }
  float data = texture(u_volume, u_t0 + q.x * u_du + q.y * u_dv).r * u_value_scale + u_value_offset;
  float grey = clamp((data - u_low) / u_window, 0.0, 1.0);
  color = vec4(vec3(grey), 1.0);
}
