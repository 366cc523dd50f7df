#version 330 core
// One kernel (render/footprint.h) as a screen-aligned quad around its
// elliptical footprint (EWA, Zwicker et al. 2001).
//
// In camera coordinates x = (X, Y, Z) (right, up, depth along the view) the
// kernel's covariance is u_covariance. The map to the screen, pixel =
// centre + f (X, Y) / Z with perspective or centre + f (X, Y) without, is
// replaced by its Jacobian J at the kernel's centre, keeping depth Z as the
// third coordinate: V = J u_covariance J^T is then the kernel's covariance in
// (pixel x, pixel y, Z). Its image block A is the footprint's, its depth
// profile along a pixel's ray has mean Z_c + b^T A^-1 o at offset o (b = V's
// image/depth column) and variance V_zz - b^T A^-1 b. The density scales by
// |det J|, so the integral over Z of the kernel at offset o is
//   volume |det J| / (2 pi sqrt(det A)) * T(r, zeta)   (footprint.h),
// and along the ray (length = Z times the pixel's 1 / cos(theta)) the
// fragment shader multiplies by that stretch.
//
// Variants: PERSPECTIVE computes V and the footprint per kernel; without it
// (orthographic) J is the same for every kernel, so the footprint is computed
// once on the CPU (footprint.h, screen_footprint) and given as uniforms.
layout(location = 0) in vec3 a_position;    // the kernel's centre, volume frame
layout(location = 1) in float a_extinction;
layout(location = 2) in vec3 a_color;

uniform mat3 u_to_camera;      // volume frame -> camera axes (right, up, forward)
uniform vec3 u_eye;            // volume frame
uniform float u_focal;         // pixels per world unit (orthographic) or per unit of X / Z (perspective)
uniform vec2 u_viewport;       // width, height in pixels
#ifdef PERSPECTIVE
uniform mat3 u_covariance;     // the kernel's covariance in camera axes, world units^2
uniform float u_radius;        // the kernel's cut-off, Mahalanobis
uniform float u_volume_scale;  // the voxel's volume / (2 pi)
#else
uniform vec3 u_conic;          // the shared footprint (screen_footprint)
uniform float u_weight;
uniform vec2 u_half_size;
#endif

out vec2 v_offset;              // pixels from the footprint's centre
flat out vec3 v_conic;          // A^-1 as (xx, xy, yy)
flat out float v_weight;        // extinction * volume |det J| / (2 pi sqrt(det A))
flat out vec3 v_color;

void main() {
  vec3 x = u_to_camera * (a_position - u_eye);
  vec2 half_size;
#ifdef PERSPECTIVE
  float f = u_focal / x.z;
  vec2 centre = 0.5 * u_viewport + f * x.xy;
  // Columns: d(pixel x, pixel y, Z) / dX, / dY, / dZ.
  mat3 J = mat3(vec3(f, 0.0, 0.0), vec3(0.0, f, 0.0), vec3(-f * x.x / x.z, -f * x.y / x.z, 1.0));
  mat3 V = J * u_covariance * transpose(J);
  mat2 A = mat2(V[0].xy, V[1].xy);
  float det_a = max(determinant(A), 1e-30);
  mat2 A_inv = mat2(A[1][1], -A[0][1], -A[1][0], A[0][0]) / det_a;
  v_conic = vec3(A_inv[0][0], A_inv[0][1], A_inv[1][1]);
  v_weight = a_extinction * u_volume_scale * f * f / sqrt(det_a);
  half_size = u_radius * sqrt(vec2(A[0][0], A[1][1]));
#else
  vec2 centre = 0.5 * u_viewport + u_focal * x.xy;
  v_conic = u_conic;
  v_weight = a_extinction * u_weight;
  half_size = u_half_size;
#endif
  v_color = a_color;

  // The quad: the ellipse r <= R spans R sqrt(A_xx) by R sqrt(A_yy) pixels about its centre.
  vec2 corner = vec2(float(gl_VertexID & 1), float(gl_VertexID >> 1)) * 2.0 - 1.0;
  v_offset = corner * half_size;
  gl_Position = vec4((centre + v_offset) / u_viewport * 2.0 - 1.0, 0.0, 1.0);
}
