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

}  // namespace

Volume coarse_level_geometry(const Volume& fine, const glm::ivec3& dims) {
  Volume c = volume_geometry(fine);
  c.dims = dims;
  c.spacing = fine.spacing * (glm::dvec3(fine.dims) / glm::dvec3(dims));
  return c;
}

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

namespace {

// The coarse samples [first, first + dims) of the coarse level of `volume`
// (whose dims are c), into `coarse` (of those dims): each coarse z-layer's
// fine layers (about `factor` of them) read row by row, over the x-range its
// samples average, each row reduced along x at once. A volume left in its
// chunks gives those rows as a box read from the chunks.
void average_into(const Volume& volume, const glm::ivec3& c, const glm::ivec3& first, Volume& coarse,
                  const ProgressFn& on_progress) {
  const bool chunked = volume.chunks && volume.voxels.empty();
  const glm::ivec3 d = volume.dims, dims = coarse.dims;
  const std::vector<std::vector<Tap>> tx = axis_taps(d.x, c.x), ty = axis_taps(d.y, c.y), tz = axis_taps(d.z, c.z);
  // The fine samples along x that the region's coarse samples average.
  const int x0 = tx[size_t(first.x)].front().fine, x1 = tx[size_t(first.x + dims.x - 1)].back().fine + 1;
  const int y0 = ty[size_t(first.y)].front().fine, y1 = ty[size_t(first.y + dims.y - 1)].back().fine + 1;
  const uint8_t* fine = volume.voxels.data();
  uint8_t* out = coarse.voxels.data();
  ProgressCounter progress(on_progress, "coarse level", dims.z);
  progress.start();
  with_stored_type(volume.type, [&](auto type) {
    using T = decltype(type);
    parallel_for(0, dims.z, [&](int64_t kr) {
      std::vector<double> layer(size_t(dims.x) * size_t(dims.y), 0.0), row(size_t(x1 - x0));
      const std::vector<Tap>& layers = tz[size_t(first.z + kr)];
      Volume slab;
      const Volume* samples = &volume;
      glm::ivec3 at{0};  // where `samples` starts in the fine volume
      if (chunked) {
        at = {x0, y0, layers.front().fine};
        slab = volume.chunks->read_region(at, {x1 - x0, y1 - y0, layers.back().fine - at.z + 1});
        samples = &slab;
      }
      const uint8_t* bytes = chunked ? slab.voxels.data() : fine;
      for (const Tap& z : layers)
        for (int jr = 0; jr < dims.y; ++jr)
          for (const Tap& y : ty[size_t(first.y + jr)]) {
            load_row<T>(bytes, samples->index(x0 - at.x, y.fine - at.y, z.fine - at.z), x1 - x0, row.data());
            double* acc = layer.data() + size_t(jr) * size_t(dims.x);
            for (int ir = 0; ir < dims.x; ++ir) {
              double sum = 0;
              for (const Tap& x : tx[size_t(first.x + ir)]) sum += x.weight * row[size_t(x.fine - x0)];
              acc[ir] += z.weight * y.weight * sum;
            }
          }
      uint8_t* o = out + coarse.index(0, 0, int(kr)) * sizeof(T);
      for (size_t n = 0; n < layer.size(); ++n) store_value<T>(layer[n], o + n * sizeof(T));
      progress.add(1);
    });
  });
}

void check_coarse_input(const Volume& volume, const CoarseLevelParams& params) {
  if (params.factor < 2) throw_usage("factor", "a coarse level needs a factor of at least 2");
  const bool chunked = volume.chunks && volume.voxels.empty();
  if (!chunked && volume.voxels.size() != size_t(volume.voxel_count()) * voxel_size(volume.type))
    throw_bad_input(volume.source, "voxel buffer does not match its dimensions");
}

}  // namespace

Volume make_coarse_level(const Volume& volume, const CoarseLevelParams& params) {
  check_coarse_input(volume, params);
  const glm::ivec3 d = volume.dims, c = coarse_level_dims(d, params.factor);
  Volume coarse = coarse_level_geometry(volume, c);
  coarse.notes.push_back("coarse level: 1/" + std::to_string(params.factor) + " of " + std::to_string(d.x) + "x" +
                         std::to_string(d.y) + "x" + std::to_string(d.z));
  coarse.chunks.reset();
  coarse.voxels.resize(size_t(coarse.voxel_count()) * voxel_size(volume.type));
  average_into(volume, c, glm::ivec3(0), coarse, params.progress);
  return coarse;
}

Volume make_coarse_region(const Volume& volume, const CoarseLevelParams& params, const glm::ivec3& first,
                          const glm::ivec3& dims) {
  check_coarse_input(volume, params);
  const glm::ivec3 c = coarse_level_dims(volume.dims, params.factor);
  if (glm::any(glm::lessThan(first, glm::ivec3(0))) || glm::any(glm::lessThan(dims, glm::ivec3(1))) ||
      glm::any(glm::greaterThan(first + dims, c)))
    throw_usage("region", "the coarse samples asked for are not inside the coarse level");
  const Volume whole = coarse_level_geometry(volume, c);
  Volume part = whole;
  part.dims = dims;
  part.origin = whole.origin + whole.direction * (glm::dvec3(first) * whole.spacing);
  part.chunks.reset();
  part.voxels.resize(size_t(part.voxel_count()) * voxel_size(volume.type));
  average_into(volume, c, first, part, params.progress);
  return part;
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
  Volume coarse = coarse_level_geometry(volume, file_level.dims);
  coarse.chunks.reset();
  coarse.voxels = std::move(file_level.voxels);
  coarse.notes.push_back("coarse level: level " + std::to_string(chosen) + " of the file's pyramid, " +
                         std::to_string(coarse.dims.x) + "x" + std::to_string(coarse.dims.y) + "x" +
                         std::to_string(coarse.dims.z) + " (" + std::to_string(chunked->stats().chunks_decoded) +
                         " chunks read)");
  return coarse;
}

}  // namespace lamina
