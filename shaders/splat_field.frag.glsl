#version 330 core
// One voxel's trilinear kernel at this pixel's point in the sheet's plane
// (render/footprint.h, field_kernel): adds w v (red) and w (green) to the
// sheet buffer. The kernels sum to 1 inside the box and to 0 outside it, so
// nothing reaches past the faces; splat_sheet.frag.glsl classifies the sum.
flat in vec3 v_centre;
flat in float v_value;
flat in uint v_faces;

// The plane's point at window position (x, y), in voxel units: origin + x dx + y dy.
uniform vec3 u_plane_origin;
uniform vec3 u_plane_dx;
uniform vec3 u_plane_dy;

out vec4 frag_color;

void main() {
  vec3 u = u_plane_origin + gl_FragCoord.x * u_plane_dx + gl_FragCoord.y * u_plane_dy - v_centre;
  vec3 a = abs(u);
  // Towards a face the voxel lies on: 1 up to the face, half a voxel away, 0 beyond it.
  uvec3 side = uvec3(greaterThanEqual(u, vec3(0.0)));
  uvec3 on_face = (uvec3(v_faces) >> (uvec3(0u, 2u, 4u) + side)) & 1u;
  vec3 tent = max(vec3(1.0) - a, vec3(0.0));
  vec3 flat_part = vec3(lessThanEqual(a, vec3(0.5)));
  vec3 w3 = mix(tent, flat_part, vec3(on_face));
  float w = w3.x * w3.y * w3.z;
  frag_color = vec4(w * v_value, w, 0.0, 0.0);
}
