// The reference renderer: the ground truth every mode is measured against.
//
// Computes docs/spec.md section 3 per pixel in double precision: the exact ray/box
// intersection, trilinear reconstruction of the data, the transfer function
// evaluated exactly (no lookup table) and emission-absorption integration with
// a step fine enough that halving it changes the image by < 1e-5 RMSE.
//
// The ray is cut at every cell face (where the trilinear field along it is one
// exact cubic), at the cubic's turning points and exactly where the field
// crosses a transfer-function point, then each piece is integrated with
// Simpson's rule on the extinction and halved adaptively (emission_absorption.cpp).
// With ReferenceParams::surface the ray stops at the isosurface (surface.cpp,
// first_surface_crossing) and the surface's colour is composited behind.
// A categorical transfer function is sampled from the nearest voxel instead,
// so labels never blend; each voxel-to-voxel piece is then exact.
// `step` sets the resolution of all of it: the longest piece, and an error
// tolerance that falls with step^2.
//
//   const Volume volume = read_volume("head.nrrd");
//   const TransferFunction tf = resolve_transfer_function("ct-skin-bone", volume);
//   const Camera camera = make_volume_camera(volume, {.azimuth = 30, .width = 256, .height = 256});
//   ReferenceParams params;
//   params.shading = true;
//   const Image image = render_reference(volume, tf, camera, params);  // premultiplied RGBA
//   write_png("head.png", image, glm::vec3(0.0f));
#pragma once

#include <vector>

#include "lamina/geometry/camera.h"
#include "lamina/image/image.h"
#include "lamina/transfer/shading.h"
#include "lamina/transfer/surface_style.h"
#include "lamina/transfer/transfer_function.h"
#include "lamina/volume/volume.h"

namespace lamina {

struct ReferenceParams {
  double step = 0;          // world units; 0: the converged default (see reference.cpp)
  bool shading = false;
  ShadingParams shading_params;
  bool mip = false;         // maximum intensity projection, then the transfer function (no shading)
  int threads = 0;          // 0: all cores; rows are spread over them
  // Where each pixel's ray ends, for opaque geometry a host drew (empty: at
  // the volume's far side): width * height depths, row 0 at the top, along
  // camera.forward from camera.eye in world units (+inf: no surface). The
  // ray integrates only its stretch in front of that depth, as slice3d does
  // with RenderParams::ray_end_texture.
  std::vector<float> ray_end;
  // An opaque isosurface (docs/spec.md section 3, "Isosurfaces"): each ray
  // ends at its first crossing of the trilinear interpolant with an
  // isovalue, found exactly on the cubic of its cell, and the volume in front
  // composites over the shaded surface. Not with mip.
  SurfaceStyle surface;
};

// `camera` is in world space (as make_camera(world_bounds(volume), ...) gives it).
Image render_reference(const Volume& volume, const TransferFunction& tf, const Camera& camera,
                       const ReferenceParams& params = {});

// The default step for this volume and transfer function.
double reference_step(const Volume& volume, const TransferFunction& tf);

}  // namespace lamina
