#version 330 core
// One slab of view-aligned slices (SPEC 3): the samples of this pixel's ray
// on the slab's planes inside the slab's box, composited front to back in
// registers, then blended once: premultiplied "over" back to front
// (GL_ONE, GL_ONE_MINUS_SRC_ALPHA) or "under" front to back
// (GL_ONE_MINUS_DST_ALPHA, GL_ONE) for early ray termination.
//
// A sample point is the pixel's own ray met with a lattice plane, computed
// from gl_FragCoord and the plane index alone, not interpolated across the
// polygon, and a point belongs to exactly one box ([lo, hi) per axis; the
// boxes' outer faces are moved out a little so the volume's faces belong to
// them): a pixel takes the same samples whichever boxes (bricks or the whole
// volume) are drawn, so empty-space skipping changes no sample, only how the
// samples of a ray are grouped into blends (float rounding).
//
// Each plane stands for a stretch of the fragment's ray: half the gap to
// each neighbouring plane (thickness d along the plane normal, so
// d / cos(theta) along a perspective ray: opacity correction per fragment).
// The first and the last plane a ray crosses stand also for the stretch to
// where the ray enters or leaves the volume (or starts at the eye), so the
// stretches of a ray add up to its exact chord and a homogeneous box
// composites to exactly 1 - exp(-tau L) wherever the ray meets a plane.
// Near the ray's ends the gap is split in proportion to how deep each of its
// two planes lies in the chord (capped at d/2), so a plane's share fades to 0
// as it reaches the volume's surface, where a sample is a matter of rounding.
// Only the planes within 1.5 d of the ray's ends have such shares; the
// others stand for d exactly and take the cheaper main loop.
//
// Variants: QUANTISE (see voxel_texel), PART (see texture_point),
// COUNT_SAMPLES (adds the samples taken to a counter), CORRECTED_TABLE
// (orthographic: the main loop reads opacity and premultiplied colour for d
// from a table instead of evaluating exp), TERMINATE
// (front to back: a ray ends within the slab once it is opaque),
// FETCH_TERMINATION (with TERMINATE: the fragment reads its pixel's
// composite of the boxes in front, composites under it itself, with
// blending off, and ends the ray where the whole composite turns opaque), SHADING
// (Blinn-Phong headlight on the gradient, from six more samples), MIP (writes the largest
// table coordinate for GL_MAX blending; mip_resolve.frag.glsl applies the
// transfer function), PREINTEGRATED (each
// plane stands for the slab to the next plane along its ray, looked up in
// the pre-integration table by the scalars at both ends; the partial pieces
// from the ray's entry to the first plane and from the last plane to its exit
// are classified as above, from the sample at the plane), TRIM_EMPTY (drops
// the planes at the run's ends that lie in empty bricks: trim_empty_ends;
// TRIM_CELLS instead those in empty cells of a finer grid),
// TEXEL_AXES (a swizzle: the texture holds the volume's axes in that order,
// see volume_texel), RAY_END (a host's opaque surface ends each ray at the
// view depth u_ray_end holds for its pixel: the chord stops there, the
// planes behind are dropped and the last one stands for the stretch up to
// it, as at the volume's far face), TABLE_JUMPS (transfer_lookup.glsl),
// SHADER_FILTERING (see volume_texel).

#ifdef FETCH_TERMINATION
#extension GL_EXT_shader_framebuffer_fetch : require
#endif
#ifdef COUNT_SAMPLES
#extension GL_ARB_shader_storage_buffer_object : require
#extension GL_ARB_shader_image_load_store : require
// A shader with side effects runs before the depth test unless told
// otherwise; terminated pixels must stay uncounted, as they stay unshaded.
layout(early_fragment_tests) in;
layout(std430, binding = 0) buffer SamplesTaken { uint samples_taken; };
int taken = 0;  // this fragment's samples
#define COUNT_SAMPLE ++taken
#else
#define COUNT_SAMPLE
#endif

flat in vec4 v_box_lo;  // xyz: the box's lower corner, w: the slab's first plane
flat in vec4 v_box_hi;  // xyz: the box's upper corner, w: the slab's last plane
flat in vec3 v_texel_offset;  // added to a voxel coordinate: the texel coordinate in u_volume

uniform sampler3D u_volume;
#include "transfer_lookup.glsl"
uniform vec3 u_extent;        // the volume is [0, u_extent] in its frame
uniform vec3 u_voxels_per_unit; // volume frame to voxel coordinates (sample i at i + 0.5)
uniform vec3 u_inverse_texels;  // 1 / the texture's size in texels
uniform vec3 u_eye;           // perspective centre of projection, or a point behind the volume (volume frame)
uniform vec3 u_forward;       // unit view direction
uniform vec3 u_pixel_origin;  // image-plane offset of window position (0, 0) from the view axis
uniform vec3 u_pixel_right;   // image-plane step per pixel to the right
uniform vec3 u_pixel_up;      // image-plane step per pixel up
uniform vec3 u_normal;        // unit plane normal (the view direction)
uniform bool u_perspective;
uniform float u_sample_distance;  // d, between planes along u_normal
uniform float u_first_plane;  // lattice indices of the nearest and farthest plane drawn
uniform float u_last_plane;
uniform vec2 u_value_map;     // data value = texel * x + y
uniform vec2 u_table_map;     // table coordinate = data value * x + y

#ifdef TERMINATE
uniform float u_terminal_opacity;   // early ray termination: the rest of a ray adds at most 1 - A
#endif

#ifdef SHADING
uniform vec3 u_inverse_2h;          // 1 / (2 spacing): central differences in data values per world unit
uniform vec3 u_voxels;              // the volume's dims
uniform float u_gradient_threshold; // below it there is no normal
uniform vec4 u_shading;             // ambient, diffuse, specular, shininess
#endif

#ifdef CORRECTED_TABLE
uniform sampler1D u_corrected;  // premultiplied colour and opacity of a stretch d (transfer/opacity_correction.h)
uniform vec2 u_corrected_map;   // its coordinate = texel value (as u_volume returns it) * x + y
#endif

#ifdef PREINTEGRATED
uniform sampler2D u_preintegrated;  // x: front scalar, y: back scalar; premultiplied segment of length d
uniform vec2 u_segment_map;            // its coordinate = data value * x + y
#endif

#if defined(TRIM_EMPTY) && !defined(TRIM_CELLS)
uniform usamplerBuffer u_occupancy;  // per brick (BrickGrid::index): 0 where it is drawn, else its empty reach
uniform vec3 u_brick_scale;          // volume frame to brick coordinates
uniform ivec3 u_bricks;              // the brick grid's size
#endif

#ifdef TRIM_CELLS
uniform usamplerBuffer u_cells;  // per cell of the finer grid: 0 where it can show something in a drawn brick, else its empty reach
uniform vec3 u_cell_scale;       // volume frame to cell coordinates
uniform ivec3 u_cell_grid;       // the cell grid's size
#endif

#ifdef RAY_END
uniform sampler2D u_ray_end;  // per pixel: depth along u_forward from u_eye where the ray ends
#endif

#ifdef FETCH_TERMINATION
inout vec4 frag_color;  // in: the composite of the boxes in front of this one
#else
out vec4 frag_color;
#endif

#include "optical_depth.glsl"

// The texel coordinate in u_volume of voxel coordinate v. Boxes of the whole volume
// (offset 0) and of a page (offset to its slot) must sample the same value:
// with QUANTISE (8-bit textures, whose filtering weights have 8 fractional
// bits on llvmpipe and on GPUs) the voxel coordinate is put a quarter into
// its 1/256 step, so the float rounding of either texture coordinate cannot
// move it to another step, whether the hardware rounds or truncates; wider
// formats filter in float, where that rounding changes a value by about
// 1e-9 of a voxel step.
vec3 voxel_texel(vec3 v) {
#ifdef QUANTISE
  v = (floor(v * 256.0) + 0.25) / 256.0;
#endif
  return v + v_texel_offset;
}

// The texel coordinate of point p (the volume's frame).
vec3 texel_coordinate(vec3 p) { return voxel_texel(p * u_voxels_per_unit); }

#ifdef PART
uniform vec3 u_whole_texels;          // the whole volume's size in texels
uniform vec3 u_inverse_whole_texels;
uniform vec3 u_part_first;            // the whole's texel that is the part's texel 0
#endif

// The texture coordinate of texel coordinate t. With PART (distributed
// rendering, 16- and 32-bit data, whose filtering weights are floats) the
// texture holds only a part of the volume and has power-of-two sides: the
// point the whole volume's texture would filter at, t * (1 / size) * size
// rounded as the GL rounds it, is moved to the part and scaled by a power of
// two, both exact, so the part filters at exactly that point, with the same
// texels and weights, and a rank's samples equal one process's.
vec3 texture_point(vec3 t) {
#ifdef PART
  vec3 at = (t * u_inverse_whole_texels) * u_whole_texels;
  return (at - u_part_first) * u_inverse_texels;
#else
  return t * u_inverse_texels;
#endif
}

#ifdef SHADER_FILTERING
// GL_LINEAR with CLAMP_TO_EDGE as the GL defines it, from the eight texels
// around texture coordinate c, mixed in float: for a driver whose own
// filter reads wrong texels (gl/filter_probe.h). With QUANTISE the weights
// have 8 fractional bits, as voxel_texel expects of an R8 texture's filter:
// the coordinate lies a quarter into its 1/256 step, so the weight is the
// same in every texture holding the voxel (whole volume, page).
float filtered_texel(vec3 c) {
  ivec3 size = textureSize(u_volume, 0);
  vec3 u = c * vec3(size) - 0.5;
  vec3 below = floor(u);
  vec3 w = u - below;
#ifdef QUANTISE
  w = floor(w * 256.0) / 256.0;
#endif
  ivec3 a = clamp(ivec3(below), ivec3(0), size - 1), b = clamp(ivec3(below) + 1, ivec3(0), size - 1);
  // Along x on each of the four rows (y, z), then along y, then z.
  vec4 row_a = vec4(texelFetch(u_volume, a, 0).r, texelFetch(u_volume, ivec3(a.x, b.y, a.z), 0).r,
                    texelFetch(u_volume, ivec3(a.x, a.y, b.z), 0).r, texelFetch(u_volume, ivec3(a.x, b.y, b.z), 0).r);
  vec4 row_b = vec4(texelFetch(u_volume, ivec3(b.x, a.y, a.z), 0).r, texelFetch(u_volume, ivec3(b.x, b.y, a.z), 0).r,
                    texelFetch(u_volume, ivec3(b.x, a.y, b.z), 0).r, texelFetch(u_volume, b, 0).r);
  vec4 x = mix(row_a, row_b, w.x);
  vec2 y = mix(x.xz, x.yw, w.y);
  return mix(y.x, y.y, w.z);
}
#endif

// The texel at texture coordinate c, given along the volume's axes. With
// TEXEL_AXES the texture's x, y and z run along those volume axes
// (render/volume_texture.h, TexelAxes); with SHADER_FILTERING the shader
// filters, not the driver.
float volume_texel(vec3 c) {
#ifdef TEXEL_AXES
  c = c.TEXEL_AXES;
#endif
#ifdef SHADER_FILTERING
  return filtered_texel(c);
#else
  return texture(u_volume, c).r;
#endif
}

float data_value(vec3 p) { return volume_texel(texture_point(texel_coordinate(p))) * u_value_map.x + u_value_map.y; }

#ifdef SHADING
// SPEC 3's gradient: the trilinear interpolation of the voxels' clamped
// central differences. Inside the outermost voxel centres that is exactly
// the central difference of the trilinear field one voxel either side (the
// same weights; CLAMP_TO_EDGE, or a page's two ghost voxels, clamp the
// neighbours as SPEC 3 does); in the half voxel beyond them it is the
// gradient at the centre, so the point is clamped there first.
vec3 gradient(vec3 p) {
  vec3 c = voxel_texel(clamp(p * u_voxels_per_unit, vec3(0.5), u_voxels - 0.5));
  vec3 g;
  for (int a = 0; a < 3; ++a) {
    vec3 e = vec3(0.0);
    e[a] = 1.0;
    g[a] = volume_texel(texture_point(c + e)) - volume_texel(texture_point(c - e));
  }
  return g * u_value_map.x * u_inverse_2h;
}
#endif

// The ray's parameter interval inside the box [lo, hi] (empty when x > y).
vec2 ray_box(vec3 origin, vec3 inverse_dir, vec3 lo, vec3 hi) {
  vec3 ta = (lo - origin) * inverse_dir, tb = (hi - origin) * inverse_dir;
  vec3 tmin = min(ta, tb), tmax = max(ta, tb);
  return vec2(max(max(tmin.x, tmin.y), tmin.z), min(min(tmax.x, tmax.y), tmax.z));
}

// The pixel's ray; it meets plane k where dot(n, origin + t dir) = k d.
struct Ray {
  vec3 origin;
  vec3 dir;
  float origin_offset;  // dot(n, origin)
  float cos_theta;
  float inverse_cos;    // ray length per unit along the normal
  vec2 chord;           // the ray inside the volume: t in [chord.x, chord.y], from the eye on
  vec3 line_origin;     // the ray in voxel (QUANTISE) or texture coordinates: line_origin + t line_dir
  vec3 line_dir;
};

// The ray's line in the coordinates interior samples are read in. One
// multiply-add per sample then gives what the point, its voxel and its
// texture coordinates give (float rounding aside). The line depends only on
// the ray and the box's texel offset, so the boxes of one texture take the
// same samples; QUANTISE quantises the voxel coordinate as voxel_texel
// does, and PART finds the whole texture's coordinate first, as texture_point does.
void set_texture_line(inout Ray ray) {
  vec3 origin = ray.origin * u_voxels_per_unit, dir = ray.dir * u_voxels_per_unit;
#if defined(QUANTISE)
  ray.line_origin = origin;
  ray.line_dir = dir;
#elif defined(PART)
  ray.line_origin = origin * u_inverse_whole_texels;
  ray.line_dir = dir * u_inverse_whole_texels;
#else
  ray.line_origin = (origin + v_texel_offset) * u_inverse_texels;
  ray.line_dir = dir * u_inverse_texels;
#endif
}

float line_texel(Ray ray, float t) {
  vec3 c = ray.line_origin + t * ray.line_dir;
#if defined(QUANTISE)
  c = texture_point(voxel_texel(c));
#elif defined(PART)
  c = (c * u_whole_texels - u_part_first) * u_inverse_texels;
#endif
  return volume_texel(c);
}

float plane_t(Ray ray, float plane) { return (plane * u_sample_distance - ray.origin_offset) * ray.inverse_cos; }
// The lattice index (not rounded) of the plane through the ray's point at t,
// and how far float rounding may have moved it.
float plane_at(Ray ray, float t) { return (ray.origin_offset + t * ray.cos_theta) / u_sample_distance; }
float plane_slack(Ray ray, float t) {
  return 1e-3 + 1e-6 * (abs(ray.origin_offset) + abs(t) * ray.cos_theta) / u_sample_distance;
}
vec3 plane_point(Ray ray, float plane) { return ray.origin + plane_t(ray, plane) * ray.dir; }
bool in_box(vec3 p) { return all(greaterThanEqual(p, v_box_lo.xyz)) && all(lessThan(p, v_box_hi.xyz)); }

#ifndef MIP
// A sample composited as plane_stretch says (near the ray's ends), or as
// interior planes are when `interior` (the stretch is d there).
vec4 classified_sample(Ray ray, float plane, bool interior) {
#ifdef CORRECTED_TABLE
  if (interior) {
    // Premultiplied colour and opacity of a stretch d (orthographic rays).
    float t = plane_t(ray, plane);
    vec4 s = texture(u_corrected, line_texel(ray, t) * u_corrected_map.x + u_corrected_map.y);
#ifdef SHADING
    s.rgb = headlight(s.rgb, s.a, gradient(ray.origin + t * ray.dir), u_gradient_threshold, -u_normal, u_shading);
#endif
    return s;
  }
#endif
  vec3 p = plane_point(ray, plane);
  float value = data_value(p);
  vec4 entry = transfer_entry(value * u_table_map.x + u_table_map.y);
  float stretch = u_sample_distance;
  if (!interior) {
    float t = plane_t(ray, plane);
    // Distances along the normal from this plane back to the ray's start and on to its end.
    float before = max((t - ray.chord.x) * ray.cos_theta, 0.0);
    float after = max((ray.chord.y - t) * ray.cos_theta, 0.0);
    bool has_previous = plane - 1.0 >= u_first_plane && before >= u_sample_distance;
    bool has_next = plane + 1.0 <= u_last_plane && after >= u_sample_distance;
    stretch = plane_stretch(before, after, has_previous, has_next, u_sample_distance);
  }
  float alpha = opacity(entry.a * stretch * ray.inverse_cos);
  vec3 color = entry.rgb * alpha;
#ifdef SHADING
  color = headlight(color, alpha, gradient(p), u_gradient_threshold, u_perspective ? -ray.dir : -u_normal, u_shading);
#endif
  return vec4(color, alpha);
}
#endif

#ifdef TRIM_EMPTY
// A grid of blocks over the volume (the bricks, or TRIM_CELLS' finer cells)
// with one texel a block, its empty reach r (geometry/bricks.h,
// empty_reach): 0 where the block is drawn, else every block within r - 1 of
// it is empty. `scale` maps the volume frame to block coordinates, `blocks`
// is the grid's size.
float empty_reach(usamplerBuffer occupancy, ivec3 b, ivec3 blocks) {
  return float(texelFetch(occupancy, b.x + blocks.x * (b.y + blocks.y * b.z)).r);
}

// Drops the planes at either end of the run whose points lie in empty
// blocks: their samples are transparent (a block is empty when no value its
// box can show has opacity), so the composite is the same. Each step drops
// the end plane, whose point is in an empty block b of reach r, and the
// planes before the ray leaves (or, from the far end, after it enters) the
// cube of empty blocks b - (r - 1) .. b + (r - 1).
//
// The walk follows the ray's plane points in block coordinates, q(k) = at0
// + k per_plane for plane k, one multiply-add a point: rounded apart from
// plane_point by far less than half a voxel, and kept to the box's blocks.
// That cannot matter: an empty block's range holds every value within half
// a voxel of its faces (geometry/bricks.h), so a point that rounding moves
// across a face into an empty block of the box is transparent all the same.
void trim_empty_ends(Ray ray, usamplerBuffer occupancy, vec3 scale, ivec3 blocks, inout float first,
                     inout int planes) {
  vec3 at0 = (ray.origin - ray.origin_offset * ray.inverse_cos * ray.dir) * scale;
  vec3 per_plane = (u_sample_distance * ray.inverse_cos) * ray.dir * scale;
  vec3 ahead = step(0.0, per_plane);  // 1 on the axes the ray moves up
  vec3 planes_per_block = 1.0 / mix(per_plane, vec3(1e-30), lessThan(abs(per_plane), vec3(1e-30)));
  // The box's blocks (its faces lie on block faces, its outer ones a little
  // beyond, the volume's last blocks may be partial).
  ivec3 first_block = clamp(ivec3(floor(v_box_lo.xyz * scale + 1e-3)), ivec3(0), blocks - 1);
  ivec3 last_block = clamp(ivec3(ceil(v_box_hi.xyz * scale - 1e-3)) - 1, first_block, blocks - 1);
  while (planes > 0) {
    ivec3 b = clamp(ivec3(floor(at0 + first * per_plane)), first_block, last_block);
    float r = empty_reach(occupancy, b, blocks);
    if (r == 0.0) break;
    // The plane where the ray leaves the cube: its far faces are b + r where
    // the ray moves up an axis and b - (r - 1) where it moves down.
    vec3 leave = (vec3(b) + ahead * (2.0 * r - 1.0) - (r - 1.0) - at0) * planes_per_block;
    float k = min(min(leave.x, leave.y), leave.z);
    int dropped = int(clamp(ceil(k - 1e-3) - first, 1.0, float(planes)));
    first += float(dropped);
    planes -= dropped;
  }
  while (planes > 0) {
    float last = first + float(planes - 1);
    ivec3 b = clamp(ivec3(floor(at0 + last * per_plane)), first_block, last_block);
    float r = empty_reach(occupancy, b, blocks);
    if (r == 0.0) break;
    // Where it enters: the near faces, b - (r - 1) moving up, b + r moving down.
    vec3 enter = (vec3(b) + (1.0 - ahead) * (2.0 * r - 1.0) - (r - 1.0) - at0) * planes_per_block;
    float k = max(max(enter.x, enter.y), enter.z);
    planes -= int(clamp(last - floor(k + 1e-3), 1.0, float(planes)));
  }
}
#endif

void main() {
#ifdef FETCH_TERMINATION
  vec4 in_front = frag_color;
  if (in_front.a > u_terminal_opacity) return;  // terminated: the pixel keeps its composite
#endif
  vec3 image_plane = u_pixel_origin + gl_FragCoord.x * u_pixel_right + gl_FragCoord.y * u_pixel_up;
  Ray ray;
  ray.origin = u_perspective ? u_eye : u_eye + image_plane;
  ray.dir = u_perspective ? normalize(u_forward + image_plane) : u_forward;
  ray.cos_theta = max(dot(ray.dir, u_normal), 1e-6);
  ray.inverse_cos = 1.0 / ray.cos_theta;
  float d = u_sample_distance;
  ray.origin_offset = dot(u_normal, ray.origin);
  vec3 safe = mix(ray.dir, vec3(1e-30), lessThan(abs(ray.dir), vec3(1e-30)));
  vec3 inverse_dir = 1.0 / safe;

  // The planes whose points on this ray can lie in the box, widened by
  // their float rounding (a sample lost here would be lost by both boxes
  // that share a face).
  vec2 in_box_t = ray_box(ray.origin, inverse_dir, v_box_lo.xyz, v_box_hi.xyz);
  vec2 plane_range = (ray.origin_offset + in_box_t * ray.cos_theta) / d;
  float slack = plane_slack(ray, max(abs(in_box_t.x), abs(in_box_t.y)));
  float first = max(v_box_lo.w, ceil(plane_range.x - slack));
  float last = min(v_box_hi.w, floor(plane_range.y + slack));
  // Counted in ints, clamped to the slab: a float loop bound is unsafe in
  // lanes that llvmpipe runs outside the polygon, whose values may be NaN.
  int planes = in_box_t.x <= in_box_t.y ? int(clamp(last - first + 1.0, 0.0, v_box_hi.w - v_box_lo.w + 1.0)) : 0;
  // The planes whose points do lie in the box are one run of them (each
  // coordinate of a point moves one way as the plane index grows), so
  // trimming the run's ends decides for all; the sample loops test nothing.
  while (planes > 0 && !in_box(plane_point(ray, first))) {
    first += 1.0;
    --planes;
  }
  while (planes > 0 && !in_box(plane_point(ray, first + float(planes - 1)))) --planes;
#if defined(TRIM_CELLS)
  // Cells of empty bricks are empty cells: one walk in cells trims both.
  trim_empty_ends(ray, u_cells, u_cell_scale, u_cell_grid, first, planes);
#elif defined(TRIM_EMPTY)
  trim_empty_ends(ray, u_occupancy, u_brick_scale, u_bricks, first, planes);
#endif

#ifdef MIP
  float maximum = -1e30;
  for (int i = 0; i < planes; ++i) {
    COUNT_SAMPLE;
    maximum = max(maximum, data_value(plane_point(ray, first + float(i))) * u_table_map.x + u_table_map.y);
  }
  frag_color = planes > 0 ? vec4(maximum, 0.0, 0.0, 1.0) : vec4(0.0);
#else
  ray.chord = ray_box(ray.origin, inverse_dir, vec3(0.0), u_extent);
  if (u_perspective) ray.chord.x = max(ray.chord.x, 0.0);
#ifdef RAY_END
  // A point at t lies at depth dot(ray.origin - u_eye + t ray.dir, u_forward),
  // and ray.origin - u_eye (0, or the image-plane offset) is across u_forward.
  float end_depth = texelFetch(u_ray_end, ivec2(gl_FragCoord.xy), 0).r;
  ray.chord.y = min(ray.chord.y, end_depth / max(dot(ray.dir, u_forward), 1e-6));
  float end_plane = floor((ray.origin_offset + ray.chord.y * ray.cos_theta) / d);
  planes = int(clamp(end_plane - first + 1.0, 0.0, float(planes)));
#endif
  if (!(ray.chord.x < ray.chord.y)) planes = 0;
  vec4 composite = vec4(0.0);
#if defined(FETCH_TERMINATION)
  // The pixel's opacity behind this fragment is in_front.a + (1 - in_front.a) composite.a,
  // past u_terminal_opacity where composite.a passes this.
  float opaque = (u_terminal_opacity - in_front.a) / (1.0 - in_front.a);
#elif defined(TERMINATE)
  float opaque = u_terminal_opacity;  // early ray termination: the rest of a ray adds at most 1 - A
#else
  float opaque = 2.0;
#endif
#ifdef PREINTEGRATED
  float carried = 0.0;       // the data value at the next plane, fetched as the back of this segment
  bool has_carried = false;
  for (int i = 0; i < planes && composite.a <= opaque; ++i) {
    COUNT_SAMPLE;
    float plane = first + float(i);
    float t = plane_t(ray, plane);
    vec3 p = ray.origin + t * ray.dir;
    float before = max((t - ray.chord.x) * ray.cos_theta, 0.0);
    float after = max((ray.chord.y - t) * ray.cos_theta, 0.0);
    bool has_previous = plane - 1.0 >= u_first_plane && before >= d;
    bool has_next = plane + 1.0 <= u_last_plane && after >= d;
    float value = has_carried ? carried : data_value(p);
    vec4 entry = transfer_entry(value * u_table_map.x + u_table_map.y);
    // The entry piece (first plane only) in front, then the segment to the next
    // plane or, on the last plane, the exit piece.
    vec4 sample_color = vec4(0.0);
    if (!has_previous) {
      float a = opacity(entry.a * before * ray.inverse_cos);
      sample_color = vec4(entry.rgb * a, a);
    }
    vec4 behind;
    has_carried = has_next;
    if (has_next) {
      // The next plane's point by the same formula as p, so the value is
      // the one a fragment starting there fetches.
      float back = data_value(plane_point(ray, plane + 1.0));
      carried = back;
      behind = texture(u_preintegrated, vec2(value, back) * u_segment_map.x + u_segment_map.y);
      // The table is for thickness d; a slanted perspective ray crosses
      // d / cos(theta): A' = 1 - (1 - A)^(1 / cos(theta)), colour scaled alike.
      if (u_perspective && behind.a > 0.0) {
        float a = 1.0 - pow(max(1.0 - behind.a, 0.0), ray.inverse_cos);
        behind = vec4(behind.rgb * (a / behind.a), a);
      }
    } else {
      float a = opacity(entry.a * after * ray.inverse_cos);
      behind = vec4(entry.rgb * a, a);
    }
    sample_color += (1.0 - sample_color.a) * behind;
#ifdef SHADING
    sample_color.rgb = headlight(sample_color.rgb, sample_color.a, gradient(p), u_gradient_threshold,
                                 u_perspective ? -ray.dir : -u_normal, u_shading);
#endif
    composite += (1.0 - composite.a) * sample_color;
  }
#else
  // A plane stands for the stretch d when it and both neighbours lie 1.5 d
  // or more inside the chord (plane_stretch); the planes before and after
  // those, at most two at either end of a ray, take the general formula in
  // their own loops, so the main loop computes no stretch.
  set_texture_line(ray);
  float entry_plane = (ray.origin_offset + ray.chord.x * ray.cos_theta) / d;
  float exit_plane = (ray.origin_offset + ray.chord.y * ray.cos_theta) / d;
  float inner_first = max(ceil(entry_plane + 1.5), u_first_plane + 1.0);
  float inner_last = min(floor(exit_plane - 1.5), u_last_plane - 1.0);
  // Planes [0, lead) and [inner_end, planes) of the run take the general
  // formula, which is also right for interior planes (NaN falls there).
  int lead = int(clamp(inner_first - first, 0.0, float(planes)));
  int inner_end = int(clamp(inner_last - first + 1.0, float(lead), float(planes)));
  for (int i = 0; i < lead && composite.a <= opaque; ++i) {
    COUNT_SAMPLE;
    composite += (1.0 - composite.a) * classified_sample(ray, first + float(i), false);
  }
  for (int i = lead; i < inner_end && composite.a <= opaque; ++i) {
    COUNT_SAMPLE;
    composite += (1.0 - composite.a) * classified_sample(ray, first + float(i), true);
  }
  for (int i = inner_end; i < planes && composite.a <= opaque; ++i) {
    COUNT_SAMPLE;
    composite += (1.0 - composite.a) * classified_sample(ray, first + float(i), false);
  }
#endif
#ifdef FETCH_TERMINATION
  // "Under": C = C_front + (1 - A_front) C, likewise A (the blend of the other paths).
  frag_color = in_front + (1.0 - in_front.a) * composite;
#else
  frag_color = composite;
#endif
#endif
#ifdef COUNT_SAMPLES
  if (taken > 0) atomicAdd(samples_taken, uint(taken));
#endif
}
