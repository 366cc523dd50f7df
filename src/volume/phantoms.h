// Built-in phantoms: self-contained volumes for tests and the default render.
#pragma once

#include <string>
#include <vector>

#include "lamina/volume/volume.h"

namespace lamina {

struct PhantomParams {
  glm::ivec3 dims{41, 41, 41};
  glm::dvec3 spacing{1.0};
};

// Every voxel `value` (f32).
Volume make_constant_box(const PhantomParams& params, float value = 1.0f);
// exp(-r^2 / (2 sigma^2)) with r measured in world units from the box centre
// and sigma = `sigma_fraction` of the smallest box extent (f32, peak 1).
Volume make_gaussian_blob(const PhantomParams& params, double sigma_fraction = 0.15);
// A shell exp(-((r - radius)/width)^2) of the normalised radius (f32, peak 1).
Volume make_spherical_shell(const PhantomParams& params, double radius = 0.36, double width = 0.05);
// Marschner & Lobb (1994): rho(x, y, z) = (1 - sin(pi z / 2) + alpha (1 + rho_r(sqrt(x^2 + y^2)))) / (2 (1 + alpha)),
// rho_r(r) = cos(2 pi f_M cos(pi r / 2)), f_M = 6, alpha = 0.25, on [-1, 1]^3 (f32, range [0, 1]).
Volume make_marschner_lobb(const PhantomParams& params = {}, double f_m = 6.0, double alpha = 0.25);

// Names accepted by make_phantom: "box", "blob", "shell", "marschner-lobb".
std::vector<std::string> phantom_names();
Volume make_phantom(const std::string& name, const PhantomParams& params = {});

}  // namespace lamina
