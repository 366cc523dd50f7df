#include "lamina/volume/phantoms.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <glm/geometric.hpp>
#include <numbers>

#include "lamina/common/error.h"
#include "lamina/common/parallel.h"

namespace lamina {

namespace {

// An f32 volume whose sample (i, j, k) holds value(sample position in the
// volume's frame), positions cell-centred: ((i, j, k) + 0.5) * spacing.
Volume make_field(const PhantomParams& params, const std::string& name,
                  const std::function<float(const glm::dvec3&)>& value) {
  check_geometry(name, glm::i64vec3(params.dims), params.spacing, VoxelType::f32);
  Volume volume;
  volume.dims = params.dims;
  volume.spacing = params.spacing;
  volume.type = VoxelType::f32;
  volume.source = name;
  volume.voxels.resize(size_t(volume.voxel_count()) * sizeof(float));
  float* out = reinterpret_cast<float*>(volume.voxels.data());
  const glm::ivec3 n = params.dims;
  parallel_for(0, n.z, [&](int64_t k) {
    for (int j = 0; j < n.y; ++j)
      for (int i = 0; i < n.x; ++i) {
        const float v = value((glm::dvec3(i, j, double(k)) + 0.5) * params.spacing);
        std::memcpy(out + volume.index(i, j, k), &v, sizeof(float));
      }
  });
  update_stored_range(volume);
  return volume;
}

}  // namespace

Volume make_constant_box(const PhantomParams& params, float value) {
  return make_field(params, "box", [value](const glm::dvec3&) { return value; });
}

Volume make_gaussian_blob(const PhantomParams& params, double sigma_fraction) {
  const glm::dvec3 extent = glm::dvec3(params.dims) * params.spacing;
  const glm::dvec3 center = 0.5 * extent;
  const double sigma = sigma_fraction * std::min({extent.x, extent.y, extent.z});
  return make_field(params, "blob", [=](const glm::dvec3& p) {
    const glm::dvec3 d = p - center;
    return float(std::exp(-glm::dot(d, d) / (2 * sigma * sigma)));
  });
}

Volume make_spherical_shell(const PhantomParams& params, double radius, double width) {
  // Normalised radius: world distance from the centre over the smallest box
  // extent, so the shell is a sphere that fits the box for radius < 0.5.
  const glm::dvec3 extent = glm::dvec3(params.dims) * params.spacing;
  const glm::dvec3 center = 0.5 * extent;
  const double scale = std::min({extent.x, extent.y, extent.z});
  return make_field(params, "shell", [=](const glm::dvec3& p) {
    const double r = glm::length(p - center) / scale;
    const double t = (r - radius) / width;
    return float(std::exp(-t * t));
  });
}

Volume make_marschner_lobb(const PhantomParams& params, double f_m, double alpha) {
  // Sample positions mapped onto [-1, 1]^3: x = 2 p / extent - 1 (cell-centred).
  const glm::dvec3 extent = glm::dvec3(params.dims) * params.spacing;
  const double pi = std::numbers::pi;
  return make_field(params, "marschner-lobb", [=](const glm::dvec3& p) {
    const glm::dvec3 q = 2.0 * p / extent - 1.0;
    const double r = std::sqrt(q.x * q.x + q.y * q.y);
    const double rho_r = std::cos(2 * pi * f_m * std::cos(pi * r / 2));
    return float((1 - std::sin(pi * q.z / 2) + alpha * (1 + rho_r)) / (2 * (1 + alpha)));
  });
}

std::vector<std::string> phantom_names() { return {"box", "blob", "shell", "marschner-lobb"}; }

Volume make_phantom(const std::string& name, const PhantomParams& params) {
  if (name == "box") return make_constant_box(params);
  if (name == "blob") return make_gaussian_blob(params);
  if (name == "shell") return make_spherical_shell(params);
  if (name == "marschner-lobb") return make_marschner_lobb(params);
  throw_usage(name, "unknown phantom (known: box, blob, shell, marschner-lobb)");
}

}  // namespace lamina
