#version 330 core
// A block of eight voxels' trilinear kernels (render/footprint.h,
// FieldBlock) in one sheet: a point sprite (or, with QUADS, an instanced
// quad) around the part of their support, the box of +-1.5 voxels about the
// block's centre, that the sheet's plane Z = u_sheet_depth cuts. Every sheet is a plane of constant camera depth, so its
// points project with the one scale f / Z (f without perspective): the
// sprite bounds the exact cross-section, with no affine approximation. A
// sprite is one vertex per kernel and sheet, which llvmpipe sets up as one
// primitive, where a quad is four vertices and two triangles; QUADS serves
// the sheets whose sprites would exceed GL_POINT_SIZE_RANGE.
layout(location = 0) in vec3 a_origin;   // the block's first voxel
layout(location = 1) in vec4 a_values0;  // values at dz = 0, entry dx + 2 dy
layout(location = 2) in vec4 a_values1;  // at dz = 1

uniform mat3 u_voxel_to_camera;   // voxel units -> camera axes (right, up, forward), world units
uniform vec3 u_eye_in_camera;     // u_voxel_to_camera applied to the eye's voxel coordinates
uniform vec3 u_reach;             // half the support's extent along each camera axis
uniform mat3 u_half_to_camera;    // u_voxel_to_camera times the support's half size (1.5 voxels)
uniform float u_sheet_depth;      // camera depth Z of the sheet's plane
uniform float u_scale;            // pixels per world unit in the sheet's plane
uniform vec2 u_viewport;          // the image's width, height in pixels
// The viewport reaches this many pixels past each edge of the image: GL drops
// a point whose centre is outside the viewport, and a sprite reaches half its
// size past its centre.
uniform float u_guard;
// Early splat elimination: the least opacity so far per tile of u_tile
// pixels (splat_occlusion.frag.glsl); u_tile 0: none.
uniform sampler2D u_occlusion;
uniform int u_tile;
uniform float u_opaque;

uniform vec3 u_dims;              // the volume's voxels per axis

flat out vec3 v_origin;
flat out vec4 v_values0;
flat out vec4 v_values1;
// Per axis, 1 where the block's voxel 0 is the volume's first or last, where
// its voxel 1 is the last, and where voxel 1 is inside the volume.
flat out vec3 v_first0;
flat out vec3 v_last0;
flat out vec3 v_last1;
flat out vec3 v_inside1;
flat out int v_on_face;   // 1 where any of them holds: the block needs the flat weights

// The largest X (p = the camera X of the voxel axes) or Y over the support
// cut at depth offset t, sum u_a p_a over |u_a| <= 1 with sum u_a q_a = t
// (q = their depths): by duality the least of g(l) = sum |p_a - l q_a| + l t,
// convex and piecewise linear, so attained where some p_a - l q_a is 0.
float cut_extent(vec3 p, vec3 q, float t) {
  float best = 1e30;
  for (int a = 0; a < 3; ++a) {
    if (abs(q[a]) < 1e-12) continue;
    float l = p[a] / q[a];
    vec3 r = abs(p - l * q);
    best = min(best, r.x + r.y + r.z + l * t);
  }
  return best;
}

void main() {
  vec3 x = u_voxel_to_camera * (a_origin + 1.0) - u_eye_in_camera;
  float t = u_sheet_depth - x.z;
  if (abs(t) >= u_reach.z) {
    gl_Position = vec4(2.0, 2.0, 2.0, 1.0);   // outside the clip volume: nothing drawn
    return;
  }
  v_origin = a_origin;
  v_values0 = a_values0;
  v_values1 = a_values1;
  v_first0 = vec3(equal(a_origin, vec3(0.0)));
  v_last0 = vec3(equal(a_origin, u_dims - 1.0));
  v_last1 = vec3(equal(a_origin + 1.0, u_dims - 1.0));
  v_inside1 = vec3(lessThan(a_origin + 1.0, u_dims));
  v_on_face = int(any(greaterThan(v_first0 + v_last0 + v_last1 + (1.0 - v_inside1), vec3(0.0))));
  // The cut's bounding rectangle, about the centre (by symmetry, its least X at t is minus the largest at -t).
  mat3 m = transpose(u_half_to_camera);   // rows: the camera X, Y, Z of the support's three half axes
  vec2 hi = vec2(cut_extent(m[0], m[2], t), cut_extent(m[1], m[2], t));
  vec2 lo = -vec2(cut_extent(m[0], m[2], -t), cut_extent(m[1], m[2], -t));
  vec2 pixel = 0.5 * u_viewport + u_scale * (x.xy + 0.5 * (lo + hi));
  vec2 half_size = 0.5 * u_scale * (hi - lo);
  if (u_tile > 0) {
    // The tiles of the cut (at most 2 x 2: the tile is at least a sprite's size).
    ivec2 t0 = ivec2(floor((pixel - half_size - 0.5) / float(u_tile)));
    ivec2 t1 = ivec2(floor((pixel + half_size + 0.5) / float(u_tile)));
    ivec2 last = textureSize(u_occlusion, 0) - 1;
    t0 = clamp(t0, ivec2(0), last);
    t1 = clamp(t1, ivec2(0), last);
    float least = min(min(texelFetch(u_occlusion, t0, 0).r, texelFetch(u_occlusion, ivec2(t1.x, t0.y), 0).r),
                      min(texelFetch(u_occlusion, ivec2(t0.x, t1.y), 0).r, texelFetch(u_occlusion, t1, 0).r));
    if (least >= u_opaque && all(lessThanEqual(t1 - t0, ivec2(1)))) {
      gl_Position = vec4(2.0, 2.0, 2.0, 1.0);
      return;
    }
  }
  // Half a pixel more each way: the rasteriser snaps to its subpixel grid, and
  // a pixel lost at the edge would leave the weights there short of 1.
#ifdef QUADS
  vec2 corner = vec2(float(gl_VertexID & 1), float(gl_VertexID >> 1)) * 2.0 - 1.0;
  pixel += corner * (half_size + 0.5);
#else
  gl_PointSize = 2.0 * max(half_size.x, half_size.y) + 1.0;
#endif
  gl_Position = vec4((pixel + u_guard) / (u_viewport + 2.0 * u_guard) * 2.0 - 1.0, 0.0, 1.0);
}
