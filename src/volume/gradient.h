// Central-difference gradients at the samples (docs/spec.md section 3, shading).
//   g_x(i,j,k) = (s[min(i+1, nx-1), j, k] - s[max(i-1, 0), j, k]) / (2 sx), and likewise y, z,
// in data values per world unit, in the volume's frame. Computed once per volume;
// the reference renderer interpolates them trilinearly, the GL modes upload them as a texture.
#pragma once

#include <glm/vec3.hpp>
#include <vector>

#include "lamina/volume/volume.h"

namespace lamina {

std::vector<glm::vec3> central_difference_gradients(const Volume& volume);

// |g| below this (SPEC 3: 1e-6 of the data range per unit length) means "no normal".
double gradient_threshold(const Volume& volume);

}  // namespace lamina
