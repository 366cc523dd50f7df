#version 330 core
// Slice polygons in the volume's frame; w carries the plane's lattice index.
// The fragment shader finds its sample point from gl_FragCoord and the plane,
// so only the plane index is passed on.
layout(location = 0) in vec4 a_vertex;

uniform mat4 u_view_projection;

flat out float v_plane;

void main() {
  v_plane = a_vertex.w;
  gl_Position = u_view_projection * vec4(a_vertex.xyz, 1.0);
}
