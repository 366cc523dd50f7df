#version 330 core
// Axis-aligned slice polygons in the volume's frame; w carries the plane's lattice index.
layout(location = 0) in vec4 a_vertex;

uniform mat4 u_view_projection;

out vec3 v_position;
flat out float v_plane;

void main() {
  v_position = a_vertex.xyz;
  v_plane = a_vertex.w;
  gl_Position = u_view_projection * vec4(a_vertex.xyz, 1.0);
}
