// HDF5 datasets (FILE.h5:/path/to/dataset), read by hyperslab one chunk at a
// time: HDF5 reads and unfilters (gzip, shuffle, szip, ...) only the chunks a
// hyperslab touches. A contiguous dataset is read in slabs of z-planes.
//
// HDF5's library is not thread-safe in Debian's serial build, so every call
// into it holds one lock; its error stack is silenced and each failure is a
// one-line error naming the file.
#include <hdf5.h>

#include <cmath>
#include <cstring>
#include <mutex>

#include "lamina/common/error.h"
#include "lamina/volume/chunked_volume.h"
#include "lamina/volume/reader_support.h"

namespace lamina {

using namespace detail;

namespace {

std::mutex& hdf5_lock() {
  static std::mutex m;
  return m;
}

// An HDF5 handle closed by `close` when it goes.
struct Handle {
  hid_t id = H5I_INVALID_HID;
  herr_t (*close)(hid_t) = nullptr;
  Handle() = default;
  Handle(hid_t i, herr_t (*c)(hid_t)) : id(i), close(c) {}
  Handle(Handle&& o) noexcept : id(o.id), close(o.close) { o.id = H5I_INVALID_HID; }
  Handle& operator=(Handle&& o) noexcept {
    std::swap(id, o.id);
    std::swap(close, o.close);
    return *this;
  }
  ~Handle() {
    if (id >= 0 && close) close(id);
  }
  bool valid() const { return id >= 0; }
};

void silence_hdf5() {
  static std::once_flag once;
  std::call_once(once, [] { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); });
}

// The dataset's element type as lamina reads it, and the native type HDF5 converts it to.
FileType element_type(hid_t type, const std::string& source, hid_t& native) {
  const H5T_class_t c = H5Tget_class(type);
  const size_t size = H5Tget_size(type);
  if (c == H5T_INTEGER) {
    const bool sign = H5Tget_sign(type) == H5T_SGN_2;
    switch (size) {
      case 1: native = sign ? H5T_NATIVE_INT8 : H5T_NATIVE_UINT8; return {sign ? VoxelType::i8 : VoxelType::u8};
      case 2: native = sign ? H5T_NATIVE_INT16 : H5T_NATIVE_UINT16; return {sign ? VoxelType::i16 : VoxelType::u16};
      case 4: native = sign ? H5T_NATIVE_INT32 : H5T_NATIVE_UINT32; return {sign ? VoxelType::i32 : VoxelType::u32};
      default: break;
    }
  } else if (c == H5T_FLOAT && (size == 4 || size == 8)) {
    native = H5T_NATIVE_FLOAT;  // HDF5 converts f64 to f32 itself
    return {VoxelType::f32, size == 8};
  }
  throw_bad_input(source, "its element type (class " + std::to_string(int(c)) + ", " + std::to_string(size) +
                              " bytes) is not one lamina reads (8, 16, 32-bit integers, 32 and 64-bit floats)");
}

// A numeric attribute of 3 values (or 1, for all axes) named one of `names`,
// on the dataset or else its parent group; empty when none.
std::vector<double> find_attribute(hid_t dataset, hid_t parent, const std::vector<const char*>& names) {
  for (const hid_t owner : {dataset, parent}) {
    if (owner < 0) continue;
    for (const char* name : names) {
      if (H5Aexists(owner, name) <= 0) continue;
      Handle attr(H5Aopen(owner, name, H5P_DEFAULT), H5Aclose);
      if (!attr.valid()) continue;
      Handle type(H5Aget_type(attr.id), H5Tclose);
      const H5T_class_t c = H5Tget_class(type.id);
      if (c != H5T_INTEGER && c != H5T_FLOAT) continue;
      Handle space(H5Aget_space(attr.id), H5Sclose);
      const hssize_t n = H5Sget_simple_extent_npoints(space.id);
      if (n != 1 && n != 3) continue;
      std::vector<double> values(static_cast<size_t>(n));
      if (H5Aread(attr.id, H5T_NATIVE_DOUBLE, values.data()) < 0) continue;
      if (n == 1) values.assign(3, values[0]);
      return values;
    }
  }
  return {};
}

class Hdf5Chunks : public ChunkSource {
 public:
  Hdf5Chunks(Handle file, Handle dataset, hid_t native, std::vector<hsize_t> dims, glm::ivec3 chunk, bool chunked,
             VoxelType type, std::string source)
      : file_(std::move(file)), dataset_(std::move(dataset)), native_(native), dims_(std::move(dims)), chunk_(chunk),
        chunked_(chunked), type_(type), source_(std::move(source)) {}
  ~Hdf5Chunks() override {
    const std::lock_guard lock(hdf5_lock());
    dataset_ = Handle();
    file_ = Handle();
  }

  std::vector<uint8_t> decode_chunk(const glm::ivec3& index, int64_t& bytes_read, bool& missing) override {
    // The hyperslab of the chunk, in the dataset's order (z, y, x; or y, x).
    const size_t n = dims_.size();
    glm::ivec3 lo = index * chunk_, size(1);
    for (int a = 0; a < int(n); ++a) size[a] = int(std::min<int64_t>(chunk_[a], int64_t(dims_[n - 1 - a]) - lo[a]));
    std::vector<hsize_t> start(n), count(n);
    for (size_t d = 0; d < n; ++d) {
      start[d] = hsize_t(lo[int(n - 1 - d)]);
      count[d] = hsize_t(size[int(n - 1 - d)]);
    }
    std::vector<uint8_t> out(size_t(size.x) * size_t(size.y) * size_t(size.z) * voxel_size(type_));
    const std::lock_guard lock(hdf5_lock());
    Handle file_space(H5Dget_space(dataset_.id), H5Sclose);
    Handle memory(H5Screate_simple(int(n), count.data(), nullptr), H5Sclose);
    if (!file_space.valid() || !memory.valid() ||
        H5Sselect_hyperslab(file_space.id, H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr) < 0 ||
        H5Dread(dataset_.id, native_, memory.id, file_space.id, H5P_DEFAULT, out.data()) < 0)
      throw_bad_input(source_, "cannot read the samples at " + std::to_string(lo.x) + "," + std::to_string(lo.y) + "," +
                                   std::to_string(lo.z) + " (corrupt or truncated data, or a filter HDF5 lacks)");
    // What HDF5 read from the file for it: the chunk's stored size (0 where it
    // was never written: the fill value), or the slab's bytes.
    if (chunked_) {
      hsize_t stored = 0;
      unsigned mask = 0;
      haddr_t address = 0;
      if (H5Dget_chunk_info_by_coord(dataset_.id, start.data(), &mask, &address, &stored) >= 0 &&
          address != HADDR_UNDEF)
        bytes_read += int64_t(stored);
      else
        missing = true;
    } else {
      bytes_read += int64_t(out.size());
    }
    return out;
  }

 private:
  Handle file_, dataset_;
  hid_t native_;
  std::vector<hsize_t> dims_;
  glm::ivec3 chunk_;
  bool chunked_;
  VoxelType type_;
  std::string source_;
};

}  // namespace

std::unique_ptr<ChunkedVolume> open_hdf5(const std::string& path, const ReadParams& params) {
  // Step 1: FILE[:DATASET] (the dataset may be left out when the file holds one at its root).
  std::string file_path = path, dataset_path;
  for (const char* ext : {".h5:", ".hdf5:", ".he5:", ".hdf:"}) {
    const size_t at = lower(path).rfind(ext);
    if (at != std::string::npos) {
      file_path = path.substr(0, at + std::strlen(ext) - 1);
      dataset_path = path.substr(at + std::strlen(ext));
      break;
    }
  }
  file_length(file_path);  // a missing or unreadable file: its own one-line error
  if (params.level != 0) throw_bad_input(path, "--level: an HDF5 dataset has one level");
  silence_hdf5();
  const std::unique_lock lock(hdf5_lock());
  if (H5Fis_hdf5(file_path.c_str()) <= 0) throw_bad_input(file_path, "is not an HDF5 file");
  Handle file(H5Fopen(file_path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!file.valid()) throw_bad_input(file_path, "cannot be opened as HDF5");
  if (dataset_path.empty()) {
    // The only dataset at the root.
    H5G_info_t info{};
    if (H5Gget_info(file.id, &info) < 0) throw_bad_input(file_path, "cannot list its root group");
    std::vector<std::string> datasets;
    for (hsize_t i = 0; i < info.nlinks; ++i) {
      char name[1024] = {};
      if (H5Lget_name_by_idx(file.id, ".", H5_INDEX_NAME, H5_ITER_INC, i, name, sizeof name, H5P_DEFAULT) < 0) continue;
      H5O_info_t object{};
      if (H5Oget_info_by_name(file.id, name, &object, H5P_DEFAULT) >= 0 && object.type == H5O_TYPE_DATASET)
        datasets.push_back(name);
    }
    if (datasets.size() != 1)
      throw_bad_input(file_path, "holds " + std::to_string(datasets.size()) +
                                     " datasets at its root: name one as FILE.h5:/path/to/dataset");
    dataset_path = "/" + datasets[0];
  }
  const std::string source = file_path + ":" + dataset_path;
  if (H5Lexists(file.id, dataset_path.c_str(), H5P_DEFAULT) <= 0) throw_bad_input(file_path, "has no dataset " + quote(dataset_path));
  Handle dataset(H5Dopen2(file.id, dataset_path.c_str(), H5P_DEFAULT), H5Dclose);
  if (!dataset.valid()) throw_bad_input(source, "is not a dataset");

  // Step 2: its shape, type and layout.
  Handle space(H5Dget_space(dataset.id), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space.id);
  if (rank != 2 && rank != 3)
    throw_bad_input(source, "has " + std::to_string(rank) + " dimensions (lamina reads 2 or 3: z, y, x)");
  std::vector<hsize_t> dims(static_cast<size_t>(rank));
  H5Sget_simple_extent_dims(space.id, dims.data(), nullptr);
  Handle type(H5Dget_type(dataset.id), H5Tclose);
  hid_t native = H5T_NATIVE_UINT8;
  const FileType file_type = element_type(type.id, source, native);
  Handle plist(H5Dget_create_plist(dataset.id), H5Pclose);
  const bool chunked = H5Pget_layout(plist.id) == H5D_CHUNKED;
  glm::i64vec3 shape(1);
  for (int a = 0; a < rank; ++a) shape[a] = int64_t(dims[size_t(rank - 1 - a)]);
  glm::ivec3 chunk(1);
  if (chunked) {
    std::vector<hsize_t> c(static_cast<size_t>(rank));
    H5Pget_chunk(plist.id, rank, c.data());
    for (int a = 0; a < rank; ++a) chunk[a] = int(std::min<hsize_t>(c[size_t(rank - 1 - a)], std::max<hsize_t>(dims[size_t(rank - 1 - a)], 1)));
  } else {
    // Slabs of whole planes of about 8 MiB.
    chunk = glm::ivec3(shape);
    if (rank == 3) {
      const int64_t plane = std::max<int64_t>(shape.x * shape.y * int64_t(voxel_size(file_type.type)), 1);
      chunk.z = int(std::clamp<int64_t>((int64_t(8) << 20) / plane, 1, shape.z));
    }
  }

  // Step 3: the geometry, from the attributes h5py users commonly write (in
  // the dataset's axis order, z y x), else spacing 1 and origin 0 with a note.
  Volume g;
  g.source = source;
  g.type = file_type.f64 ? VoxelType::f32 : file_type.type;
  const std::string parent_path = dataset_path.substr(0, dataset_path.find_last_of('/') + 1);
  Handle parent(H5Oopen(file.id, parent_path.empty() ? "/" : parent_path.c_str(), H5P_DEFAULT), H5Oclose);
  const std::vector<double> spacing =
      find_attribute(dataset.id, parent.id, {"spacing", "element_size_um", "voxel_size", "resolution", "pixel_size"});
  const std::vector<double> origin = find_attribute(dataset.id, parent.id, {"origin", "offset"});
  glm::dvec3 step(1.0), first(0.0);
  const auto xyz = [&](const std::vector<double>& v, int a) { return v[size_t(rank == 3 ? 2 - a : (a < 2 ? 1 - a : 0))]; };
  if (!spacing.empty())
    for (int a = 0; a < rank; ++a) step[a] = xyz(spacing, a);
  if (!origin.empty())
    for (int a = 0; a < rank; ++a) first[a] = xyz(origin, a);
  check_geometry(source, shape, step, g.type, std::numeric_limits<uint64_t>::max());
  g.dims = glm::ivec3(shape);
  g.spacing = step;
  set_first_sample(g, first);
  if (spacing.empty()) g.notes.push_back("no spacing attribute (spacing, element_size_um, ...): spacing 1");
  if (origin.empty()) g.notes.push_back("no origin attribute (origin, offset): origin 0");
  if (file_type.f64) g.notes.push_back("f64 voxels converted to f32");
  if (params.channel > 0 || params.time > 0) throw_bad_input(source, "--channel and --time: an HDF5 dataset here is 2D or 3D");
  g.array = "HDF5 dataset " + dataset_path + (chunked ? " (chunked)" : " (contiguous)");
  auto chunks = std::make_unique<Hdf5Chunks>(std::move(file), std::move(dataset), native, dims, chunk, chunked, g.type,
                                             source);
  return std::make_unique<ChunkedVolume>(std::move(g), chunk, std::move(chunks), chunk_cache_bytes(params.memory_mb));
}

}  // namespace lamina
