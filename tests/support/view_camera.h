// The test views (GL-free): shared by the render tests and the CPU renderers' tests.
#pragma once

#include "lamina/geometry/camera.h"
#include "lamina/volume/volume.h"

namespace lamina::test {

// A square image of `size` pixels looking at the volume per SPEC 4.
inline Camera view_camera(const Volume& volume, double azimuth, double elevation, int size, bool perspective = false,
                          double zoom = 1) {
  CameraParams cp;
  cp.azimuth = azimuth;
  cp.elevation = elevation;
  cp.perspective = perspective;
  cp.zoom = zoom;
  cp.width = cp.height = size;
  return make_volume_camera(volume, cp);
}

}  // namespace lamina::test
