#version 330 core
// One voxel's trilinear kernel (render/footprint.h) in one sheet: a
// screen-aligned quad around the part of its support, the box of +-1 voxel
// about its centre, that the sheet's plane Z = u_sheet_depth cuts. Every
// sheet is a plane of constant camera depth, so its points project with the
// one scale f / Z (f without perspective): the quad bounds the exact
// cross-section, with no affine approximation.
layout(location = 0) in vec3 a_centre;   // voxel units
layout(location = 1) in float a_value;
layout(location = 2) in uint a_faces;

uniform mat3 u_voxel_to_camera;   // voxel units -> camera axes (right, up, forward), world units
uniform vec3 u_eye_in_camera;     // u_voxel_to_camera applied to the eye's voxel coordinates
uniform vec3 u_reach;             // half the support's extent along each camera axis
uniform float u_sheet_depth;      // camera depth Z of the sheet's plane
uniform float u_scale;            // pixels per world unit in the sheet's plane
uniform vec2 u_viewport;          // width, height in pixels

flat out vec3 v_centre;
flat out float v_value;
flat out uint v_faces;

void main() {
  vec3 x = u_voxel_to_camera * a_centre - u_eye_in_camera;
  // The plane's distance from the centre bounds the cross-section: in each
  // image axis it reaches at most reach.xy, and less the farther the plane
  // is (the support is convex and ends at depth offsets +-reach.z).
  float t = abs(u_sheet_depth - x.z);
  if (t >= u_reach.z) {
    gl_Position = vec4(2.0, 2.0, 2.0, 1.0);   // outside the clip volume: nothing drawn
    return;
  }
  v_centre = a_centre;
  v_value = a_value;
  v_faces = a_faces;
  vec2 corner = vec2(float(gl_VertexID & 1), float(gl_VertexID >> 1)) * 2.0 - 1.0;
  vec2 pixel = 0.5 * u_viewport + u_scale * (x.xy + corner * u_reach.xy);
  gl_Position = vec4(pixel / u_viewport * 2.0 - 1.0, 0.0, 1.0);
}
