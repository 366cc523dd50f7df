// The shear-warp factorisation of a view (GL-free; Lacroute and Levoy 1994).
//
// Coordinates: "object" units are voxel units, o = p / spacing for a point p
// of the volume's frame, so the box is [0, dims] and sample i sits at i + 0.5.
// The principal axis w is the object axis the rays run most along; u and v
// are the other two (run_encoding.h, axis_frame). Every ray crosses the
// planes of constant w once, in one direction, so it is named by where it
// crosses the reference plane w = w_ref (the box face nearest the eye):
// intermediate pixel (a, b) is the ray through
//   q = q0 + (a h_u, b h_v)  on that plane.
// On the sample plane at w the same ray is at
//   (u, v) = shift(w) + scale(w) q,
//   orthographic: scale = 1, shift = D_uv / D_w (w - w_ref), D the ray direction;
//   perspective:  scale = (w - E_w) / (w_ref - E_w), shift = E_uv (1 - scale), E the eye,
// a shear (and, with perspective, a scale) of the plane. Sample planes sit at
// w_n = 0.5 + n dw: dw = d |f_w| for the sample distance d and f the view
// direction in object units per world unit, so consecutive samples of a ray
// along f are d apart in world units, whatever the tilt. The warp maps a
// final pixel's ray back to its q (the same family of rays: orthographic
// rays share D, perspective ones meet at E).
#pragma once

#include <cstdint>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "lamina/geometry/camera.h"
#include "lamina/shearwarp/run_encoding.h"
#include "lamina/volume/volume.h"

namespace lamina {

struct FactorizeParams {
  double sample_distance = 1;  // world units (resolve_sample_distance)
  // Intermediate pixels per final pixel along each side; 0: the rule below.
  double oversample = 0;
};

// The intermediate image's pixel along u or v, world units, when
// FactorizeParams::oversample is 0: Lacroute's voxel lattice, refined where
// the planes sample finer than a voxel (to the sample distance d), and no
// finer than a quarter of the final pixel (where the final pixels are
// smallest on the box) times the rate's refinement beyond one sample per
// voxel (s the smallest spacing):
//   h = max(min(spacing, d), final_pixel / 4 * min(1, d / s)).
// So the compositing costs per voxel, not per final pixel, at the low rates
// that match VolPack's error, and the warp's error still falls with the
// rate as the planes' does: h shrinks with d at every rate above one per
// voxel (a final image whose pixels are larger than the voxels,
// point-sampled by the reference, needs an intermediate image finer than
// itself to be matched; its step edges are matched only as h -> 0).
double intermediate_pixel(double spacing, double sample_distance, double final_pixel, double smallest_spacing);

// Zero pixels on each side of the intermediate image: with them a warp
// filter of up to 4 x 4 taps reads only zeros wherever its taps do not all
// fit inside the image (compositing.h, warp_intermediate).
inline constexpr int kWarpMargin = 3;

// Where a ray meets one sample plane: (u, v) = shift + scale q.
struct PlaneMap {
  double scale = 1;
  glm::dvec2 shift{0.0};
};

struct ShearWarpView {
  int principal_axis = 2;
  AxisFrame axes;
  bool perspective = false;
  glm::dvec3 spacing{1.0};
  glm::ivec3 dims{0};
  glm::dvec3 direction{0.0, 0.0, 1.0};  // orthographic: the rays' direction, object units (volume axes)
  glm::dvec3 eye{0.0};                  // perspective: the eye, object units (volume axes)
  double w_ref = 0;                     // the reference plane (the face nearest the eye)
  int order = 1;                        // +1: front to back is increasing w
  glm::dvec2 q0{0.0};                   // intermediate pixel (0, 0) on the reference plane
  glm::dvec2 pixel{1.0};                // h_u, h_v: object units per intermediate pixel
  int width = 0, height = 0;            // intermediate image
  double dw = 1;                        // object units between sample planes
  int64_t first_plane = 0, last_plane = -1;  // w_n = 0.5 + n dw, n in [first, last]
  double sample_distance = 1;           // d, world units

  int64_t planes() const { return last_plane >= first_plane ? last_plane - first_plane + 1 : 0; }
  double plane_w(int64_t n) const { return 0.5 + double(n) * dw; }
  PlaneMap plane_map(double w) const;
  // The point q of intermediate pixel (a, b) on the reference plane.
  glm::dvec2 pixel_point(double a, double b) const { return q0 + glm::dvec2(a, b) * pixel; }
  // Intermediate pixel (a, b)'s ray: its unit direction in the volume's frame
  // (world units) and the world length of its stretch between two sample planes.
  void pixel_ray(double a, double b, glm::dvec3& direction, double& stretch) const;
};

// Factorises `local_camera` (in the volume's frame: camera_in_volume_frame)
// for `volume`. Throws a bad-input error naming the volume for a view it
// cannot do: a perspective eye inside the box, or an intermediate image
// beyond 16384 pixels a side or 2^24 pixels.
ShearWarpView factorize_view(const Camera& local_camera, const Volume& volume, const FactorizeParams& params);

// Where a final pixel's ray (in the volume's frame) meets the reference
// plane, in intermediate pixels; false when it never does (a perspective ray
// pointing away from the box, or one parallel to the plane).
bool warp_source(const ShearWarpView& view, const Ray& ray, glm::dvec2& pixel);

}  // namespace lamina
