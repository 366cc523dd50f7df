// The shading of SPEC 3, shared by every renderer (GL and CPU alike).
#pragma once

namespace lamina {

// Blinn-Phong with a headlight (SPEC 3). Opacity is not changed by shading.
struct ShadingParams {
  double ambient = 0.3;
  double diffuse = 0.7;
  double specular = 0.2;
  double shininess = 20;
};

}  // namespace lamina
