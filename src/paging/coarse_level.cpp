#include "lamina/paging/coarse_level.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <glm/geometric.hpp>
#include <limits>
#include <type_traits>
#include <vector>

#include "lamina/common/error.h"
#include "lamina/common/parallel.h"
#include "lamina/volume/chunked_volume.h"

namespace lamina {

namespace {

// One fine sample's weight in a coarse sample, along one axis.
struct Tap {
  int fine = 0;
  double weight = 0;
};

// For each of `coarse` samples, the fine samples its cell overlaps and the
// overlap (in fine voxels) over the cell's width.
std::vector<std::vector<Tap>> axis_taps(int fine, int coarse) {
  const double width = double(fine) / coarse;
  std::vector<std::vector<Tap>> taps(static_cast<size_t>(coarse));
  for (int c = 0; c < coarse; ++c) {
    const double lo = c * width, hi = c + 1 == coarse ? double(fine) : (c + 1) * width;
    for (int i = int(std::floor(lo)); i < int(std::ceil(hi)) && i < fine; ++i) {
      const double overlap = std::min(hi, i + 1.0) - std::max(lo, double(i));
      if (overlap > 1e-12) taps[size_t(c)].push_back({i, overlap / width});
    }
  }
  return taps;
}

// Calls f with a value of the C++ type stored for `type`.
template <class F>
void with_stored_type(VoxelType type, F&& f) {
  switch (type) {
    case VoxelType::u8: f(uint8_t{}); break;
    case VoxelType::i8: f(int8_t{}); break;
    case VoxelType::u16: f(uint16_t{}); break;
    case VoxelType::i16: f(int16_t{}); break;
    case VoxelType::u32: f(uint32_t{}); break;
    case VoxelType::i32: f(int32_t{}); break;
    case VoxelType::f32: f(float{}); break;
  }
}

template <class T>
void load_row(const uint8_t* voxels, size_t first, int count, double* row) {
  for (int i = 0; i < count; ++i) {
    T v;
    std::memcpy(&v, voxels + (first + size_t(i)) * sizeof(T), sizeof(T));
    row[i] = double(v);
  }
}

template <class T>
void store_value(double x, uint8_t* out) {
  T v;
  if constexpr (std::is_integral_v<T>)
    v = T(std::clamp(std::round(x), double(std::numeric_limits<T>::lowest()), double(std::numeric_limits<T>::max())));
  else
    v = T(x);
  std::memcpy(out, &v, sizeof(T));
}

// Everything of the fine volume but its dims, spacing and voxels.
Volume coarse_geometry(const Volume& fine, const glm::ivec3& dims) {
  Volume c = volume_geometry(fine);
  c.dims = dims;
  c.spacing = fine.spacing * (glm::dvec3(fine.dims) / glm::dvec3(dims));
  return c;
}

}  // namespace

int coarse_level_factor(const glm::ivec3& dims) {
  const int64_t voxels = int64_t(dims.x) * dims.y * dims.z;
  if (voxels <= kCoarseLevelMinVoxels) return 1;
  for (int f : {2, 4, 8}) {
    const glm::ivec3 c = coarse_level_dims(dims, f);
    if (int64_t(c.x) * c.y * c.z <= kCoarseLevelTargetVoxels) return f;
  }
  return 16;
}

glm::ivec3 coarse_level_dims(const glm::ivec3& dims, int factor) {
  factor = std::max(factor, 1);
  return (glm::max(dims, glm::ivec3(1)) + factor - 1) / factor;
}

Volume make_coarse_level(const Volume& volume, const CoarseLevelParams& params) {
  if (params.factor < 2) throw_usage("factor", "a coarse level needs a factor of at least 2");
  const size_t vb = voxel_size(volume.type);
  const bool chunked = volume.chunks && volume.voxels.empty();
  if (!chunked && volume.voxels.size() != size_t(volume.voxel_count()) * vb)
    throw_bad_input(volume.source, "voxel buffer does not match its dimensions");
  const glm::ivec3 d = volume.dims, c = coarse_level_dims(d, params.factor);
  Volume coarse = coarse_geometry(volume, c);
  coarse.notes.push_back("coarse level: 1/" + std::to_string(params.factor) + " of " + std::to_string(d.x) + "x" +
                         std::to_string(d.y) + "x" + std::to_string(d.z));
  coarse.chunks.reset();
  coarse.voxels.resize(size_t(coarse.voxel_count()) * vb);
  const std::vector<std::vector<Tap>> tx = axis_taps(d.x, c.x), ty = axis_taps(d.y, c.y), tz = axis_taps(d.z, c.z);
  const uint8_t* fine = volume.voxels.data();
  uint8_t* out = coarse.voxels.data();
  ProgressCounter progress(params.progress, "coarse level", c.z);
  progress.start();
  with_stored_type(volume.type, [&](auto type) {
    using T = decltype(type);
    // A coarse z-layer at a time: its fine layers (about `factor` of them)
    // are read row by row, each row reduced along x at once. A volume left
    // in its chunks gives those layers as a slab read from the chunks.
    parallel_for(0, c.z, [&](int64_t kc) {
      std::vector<double> layer(size_t(c.x) * size_t(c.y), 0.0), row(size_t(d.x));
      const std::vector<Tap>& layers = tz[size_t(kc)];
      Volume slab;
      const uint8_t* samples = fine;
      const int z0 = chunked ? layers.front().fine : 0;
      if (chunked) {
        slab = volume.chunks->read_region({0, 0, z0}, {d.x, d.y, layers.back().fine - z0 + 1});
        samples = slab.voxels.data();
      }
      for (const Tap& z : layers)
        for (int jc = 0; jc < c.y; ++jc)
          for (const Tap& y : ty[size_t(jc)]) {
            load_row<T>(samples, volume.index(0, y.fine, z.fine - z0), d.x, row.data());
            double* acc = layer.data() + size_t(jc) * size_t(c.x);
            for (int ic = 0; ic < c.x; ++ic) {
              double sum = 0;
              for (const Tap& x : tx[size_t(ic)]) sum += x.weight * row[size_t(x.fine)];
              acc[ic] += z.weight * y.weight * sum;
            }
          }
      uint8_t* o = out + coarse.index(0, 0, kc) * sizeof(T);
      for (size_t n = 0; n < layer.size(); ++n) store_value<T>(layer[n], o + n * sizeof(T));
      progress.add(1);
    });
  });
  return coarse;
}

double pixel_footprint(const Camera& camera) {
  const double distance = camera.perspective ? glm::length(camera.center - camera.eye) : 1.0;
  return 2.0 * camera.half_height * distance / double(std::max(camera.height, 1));
}

bool far_view_draws_level(const Camera& camera, const Volume& level) {
  return pixel_footprint(camera) >= std::min({level.spacing.x, level.spacing.y, level.spacing.z});
}

Volume coarse_level_from_file(const Volume& volume, const std::string& path, const ReadParams& read,
                              const CoarseLevelParams& params, int* level) {
  const int chosen = is_chunked_path(path) && read.level == 0
                         ? pyramid_level_within(path, read, coarse_level_dims(volume.dims, params.factor))
                         : 0;
  if (level) *level = chosen;
  if (chosen == 0) return make_coarse_level(volume, params);
  ReadParams at = read;
  at.level = chosen;
  const auto chunked = open_chunked_volume(path, at);
  Volume file_level = read_chunked_whole(*chunked, at);
  // The fine volume's box, geometry and stored range, as make_coarse_level gives them.
  Volume coarse = coarse_geometry(volume, file_level.dims);
  coarse.chunks.reset();
  coarse.voxels = std::move(file_level.voxels);
  coarse.notes.push_back("coarse level: level " + std::to_string(chosen) + " of the file's pyramid, " +
                         std::to_string(coarse.dims.x) + "x" + std::to_string(coarse.dims.y) + "x" +
                         std::to_string(coarse.dims.z) + " (" + std::to_string(chunked->stats().chunks_decoded) +
                         " chunks read)");
  return coarse;
}

}  // namespace lamina
