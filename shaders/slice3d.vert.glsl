#version 330 core
// Slab polygons in the volume's frame (geometry/slabs.h). Each carries its
// box and plane range; the fragment shader finds its ray from gl_FragCoord
// and takes the ray's samples on those planes inside that box, from the
// texture (the volume's, or the page pool's slot) the box's texel offset names.
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec4 a_box_lo;  // xyz: the box's lower corner, w: the slab's first plane
layout(location = 2) in vec4 a_box_hi;  // xyz: the box's upper corner, w: the slab's last plane
layout(location = 3) in vec3 a_texel_offset;  // voxel to texel coordinate in the texture holding the box

uniform mat4 u_view_projection;

flat out vec4 v_box_lo;
flat out vec4 v_box_hi;
flat out vec3 v_texel_offset;

void main() {
  v_box_lo = a_box_lo;
  v_box_hi = a_box_hi;
  v_texel_offset = a_texel_offset;
  gl_Position = u_view_projection * vec4(a_position, 1.0);
}
