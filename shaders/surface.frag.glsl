#version 330 core
// The opaque isosurface (docs/spec.md section 3, "Isosurfaces"): SPEC 3's
// headlight on both sides, c (ka + kd |n.l|) + ks |n.l|^p with l the ray's
// direction reversed (transfer/surface_style.h, shade_surface), and the
// fragment's depth along u_forward from u_eye, where slice3d's rays end
// (RAY_END).
in vec3 v_position;
in vec3 v_normal;
uniform vec3 u_eye;
uniform vec3 u_forward;
uniform bool u_perspective;
uniform vec3 u_color;
uniform vec4 u_shading;  // ka, kd, ks, p
// The volume's central-difference gradients (its own frame), linearly
// filtered: the trilinear gradient at the fragment, SPEC 3's normal. Without
// them (a volume too large), the mesh's vertex normals interpolated.
uniform bool u_has_gradients;
uniform sampler3D u_gradients;
uniform mat4 u_world_to_texture;
uniform mat3 u_direction;
uniform float u_gradient_threshold;

layout(location = 0) out vec4 frag_color;
layout(location = 1) out float frag_depth;

void main() {
  vec3 dir = u_perspective ? normalize(v_position - u_eye) : u_forward;
  vec3 n = v_normal;
  float least = 0.0;
  if (u_has_gradients) {
    n = u_direction * texture(u_gradients, (u_world_to_texture * vec4(v_position, 1.0)).xyz).xyz;
    least = u_gradient_threshold;
  }
  float len = length(n);
  // No normal where the gradient vanishes: c (ka + kd), as SPEC 3 says.
  if (len > least && len > 0.0) {
    float d = abs(dot(n, dir)) / len;
    frag_color = vec4(u_color * (u_shading.x + u_shading.y * d) + vec3(u_shading.z * pow(d, u_shading.w)), 1.0);
  } else {
    frag_color = vec4(u_color * (u_shading.x + u_shading.y), 1.0);
  }
  frag_depth = dot(v_position - u_eye, u_forward);
}
