#version 330 core
// Slab polygons in the volume's frame (geometry/slabs.h). Each carries its
// box and plane range; the fragment shader finds its ray from gl_FragCoord
// and takes the ray's samples on those planes inside that box.
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec4 a_box_lo;  // xyz: the box's lower corner, w: the slab's first plane
layout(location = 2) in vec4 a_box_hi;  // xyz: the box's upper corner, w: the slab's last plane

uniform mat4 u_view_projection;

flat out vec4 v_box_lo;
flat out vec4 v_box_hi;

void main() {
  v_box_lo = a_box_lo;
  v_box_hi = a_box_hi;
  gl_Position = u_view_projection * vec4(a_position, 1.0);
}
