// Isosurfaces of volumes not held in memory whole (surface/paged_isosurface.h):
// the mesh of a chunked file extracted stage by stage and of a mapped file
// are the in-memory mesh byte for byte, the stages read only their layers,
// and a budget the mesh does not fit is refused before the mesh is allocated.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>

#include "lamina/common/error.h"
#include "lamina/surface/paged_isosurface.h"
#include "lamina/volume/chunked_volume.h"
#include "lamina/volume/mapped_file.h"
#include "lamina/volume/readers.h"
#include "support/test_support.h"
#include "support/zarr_of_volume.h"

namespace lamina {
namespace {

// A u8 field with a closed surface and fine detail: a rippled ball, odd sizes,
// anisotropic spacing and an offset origin (so placement is exercised too).
Volume rippled_ball(const glm::ivec3& dims) {
  Volume v;
  v.dims = dims;
  v.spacing = {0.8, 1.0, 1.3};
  v.origin = {-3.0, 2.5, 7.0};
  v.type = VoxelType::u8;
  v.source = "rippled ball";
  v.voxels.resize(size_t(v.voxel_count()));
  const glm::dvec3 c = glm::dvec3(dims) / 2.0;
  for (int k = 0; k < dims.z; ++k)
    for (int j = 0; j < dims.y; ++j)
      for (int i = 0; i < dims.x; ++i) {
        const glm::dvec3 p = (glm::dvec3(i, j, k) - c) / c;
        const double r = std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z);
        const double f = 1 - r + 0.08 * std::sin(9 * p.x) * std::cos(7 * p.y) * std::sin(5 * p.z + 1);
        v.voxels[v.index(i, j, k)] = uint8_t(std::clamp(128 + 300 * f, 0.0, 255.0));
      }
  update_stored_range(v);
  return v;
}

void expect_same_bytes(const surface_mesh& a, const surface_mesh& b) {
  ASSERT_EQ(a.positions.size(), b.positions.size());
  ASSERT_EQ(a.triangles.size(), b.triangles.size());
  EXPECT_EQ(a.surface_first_triangle, b.surface_first_triangle);
  EXPECT_EQ(std::memcmp(a.positions.data(), b.positions.data(), a.positions.size() * sizeof(glm::vec3)), 0);
  EXPECT_EQ(std::memcmp(a.normals.data(), b.normals.data(), a.normals.size() * sizeof(glm::vec3)), 0);
  EXPECT_EQ(std::memcmp(a.triangles.data(), b.triangles.data(), a.triangles.size() * 12), 0);
}

isosurface_params two_isovalues() {
  isosurface_params params;
  params.isovalues = {128, 171.5};
  params.threads = 3;
  return params;
}

TEST(PagedIsosurface, AChunkedFileGivesTheInMemoryMeshFromItsChunks) {
  const Volume whole = rippled_ball({71, 53, 90});
  const std::string path = test::scratch_dir("paged_zarr") + "/ball.zarr";
  test::write_zarr_of(whole, path, ConvertParams{.chunk = 16, .levels = 1, .progress = {}});
  ReadParams read;
  read.chunked_reading = ReadParams::ChunkedReading::in_place;
  read.memory_mb = 1;  // a chunk cache of 128 KiB: far less than the volume
  const Volume chunked = read_volume(path, std::nullopt, read);
  ASSERT_TRUE(chunked.chunks);
  ASSERT_TRUE(chunked.voxels.empty());
  const surface_mesh expected = extract_isosurface(whole, two_isovalues());
  ASSERT_GT(expected.triangles.size(), 10000u);
  expect_same_bytes(extract_isosurface_paged(chunked, two_isovalues()), expected);
  const ChunkStats stats = chunked.chunks->stats();
  EXPECT_LT(stats.peak_decoded_bytes, whole.voxel_count() / 2) << "decoded chunks alive at once";
}

TEST(PagedIsosurface, StagesReadOnlyTheirLayers) {
  const Volume whole = rippled_ball({40, 36, 77});
  const uint64_t layer = uint64_t(whole.dims.x) * uint64_t(whole.dims.y);
  int64_t calls = 0, layers_read = 0, widest = 0;
  const layer_reader read = [&](int64_t first, int64_t end, uint8_t* out) {
    ++calls;
    layers_read += end - first;
    widest = std::max(widest, end - first);
    std::memcpy(out, whole.voxels.data() + uint64_t(first) * layer, uint64_t(end - first) * layer);
  };
  const surface_mesh mesh = extract_isosurface_by_layers(volume_geometry(whole), read, 16, two_isovalues());
  expect_same_bytes(mesh, extract_isosurface(whole, two_isovalues()));
  // Two passes (count, write) per isovalue over 77 layers in stages of 16 cell
  // layers and the layer on either side: each layer read about once a pass.
  const int64_t passes = 4, stages = 5;
  EXPECT_LE(widest, 16 + 3);
  EXPECT_GE(calls, passes * stages);
  EXPECT_LE(layers_read, passes * (whole.dims.z + 3 * stages));
}

TEST(PagedIsosurface, AMappedFileGivesTheInMemoryMesh) {
  const Volume whole = rippled_ball({64, 48, 50});
  const std::string path = test::scratch_dir("paged_nrrd") + "/ball.nrrd";
  {
    std::ofstream out(path, std::ios::binary);
    out << "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 64 48 50\nspacings: 0.8 1 1.3\nencoding: raw\n\n";
    out.write(reinterpret_cast<const char*>(whole.voxels.data()), std::streamsize(whole.voxels.size()));
  }
  const Volume mapped = read_volume(path);
  ASSERT_NE(mapped.voxels.mapping(), nullptr) << "a raw NRRD is mapped, not copied";
  Volume in_memory = volume_geometry(mapped);
  in_memory.voxels = VoxelBuffer(std::vector<uint8_t>(mapped.voxels.begin(), mapped.voxels.end()));
  expect_same_bytes(extract_isosurface_paged(mapped, two_isovalues(), {.memory_mb = 256}),
                    extract_isosurface(in_memory, two_isovalues()));
}

// The volume as a .pvti of pieces along z (VTK's extents: neighbours share a layer), ascii .vti pieces.
std::string write_pvti(const Volume& v, const std::string& dir, const std::vector<int>& cuts) {
  const glm::ivec3 n = v.dims;
  std::ostringstream pvti;
  pvti << "<?xml version=\"1.0\"?>\n<VTKFile type=\"PImageData\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
       << "<PImageData WholeExtent=\"0 " << n.x - 1 << " 0 " << n.y - 1 << " 0 " << n.z - 1
       << "\" GhostLevel=\"0\" Origin=\"1 2 3\" Spacing=\"0.8 1 1.3\">\n"
       << "<PPointData Scalars=\"s\"><PDataArray type=\"UInt8\" Name=\"s\"/></PPointData>\n";
  for (size_t p = 0; p + 1 < cuts.size(); ++p) {
    const std::string extent = "0 " + std::to_string(n.x - 1) + " 0 " + std::to_string(n.y - 1) + " " +
                               std::to_string(cuts[p]) + " " + std::to_string(cuts[p + 1]);
    const std::string name = "piece_" + std::to_string(p) + ".vti";
    pvti << "<Piece Extent=\"" << extent << "\" Source=\"" << name << "\"/>\n";
    std::ofstream piece(dir + "/" + name);
    piece << "<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
          << "<ImageData WholeExtent=\"" << extent << "\" Origin=\"1 2 3\" Spacing=\"0.8 1 1.3\">\n<Piece Extent=\""
          << extent << "\">\n<PointData Scalars=\"s\"><DataArray type=\"UInt8\" Name=\"s\" format=\"ascii\">\n";
    for (int k = cuts[p]; k <= cuts[p + 1]; ++k)
      for (int j = 0; j < n.y; ++j)
        for (int i = 0; i < n.x; ++i) piece << int(v.voxels[v.index(i, j, k)]) << ' ';
    piece << "\n</DataArray></PointData>\n</Piece>\n</ImageData>\n</VTKFile>\n";
  }
  pvti << "</PImageData>\n</VTKFile>\n";
  const std::string path = dir + "/ball.pvti";
  std::ofstream(path) << pvti.str();
  return path;
}

TEST(PagedIsosurface, APvtiReadByLayersFromItsPiecesGivesTheWholeVolumesMesh) {
  const Volume whole = rippled_ball({37, 41, 60});
  const std::string path = write_pvti(whole, test::scratch_dir("paged_pvti"), {0, 19, 38, 59});
  const Volume read_whole = read_volume(path);
  layered_volume layered = open_pvti_layers(path);
  find_stored_range(layered);
  EXPECT_EQ(layered.geometry.stored_range.min, read_whole.stored_range.min);
  EXPECT_EQ(layered.geometry.stored_range.max, read_whole.stored_range.max);
  EXPECT_EQ(layered.stage_layers, 20);
  expect_same_bytes(extract_isosurface_by_layers(layered.geometry, layered.read, layered.stage_layers, two_isovalues()),
                    extract_isosurface(read_whole, two_isovalues()));
}

TEST(PagedIsosurface, AMeshOverTheBudgetIsRefusedBeforeItIsAllocated) {
  // Random samples: a mesh of about 13 bytes of triangles a voxel.
  Volume noise = volume_geometry(rippled_ball({2, 2, 2}));
  noise.dims = {96, 96, 96};
  noise.voxels.resize(size_t(noise.voxel_count()));
  std::mt19937 random(7);
  for (uint8_t& v : noise.voxels) v = uint8_t(random() & 0xff);
  update_stored_range(noise);
  isosurface_params params;
  params.isovalues = {127.5};
  std::string message;
  // The samples and the extraction fit in 100 MB with the reserve; the mesh does not.
  EXPECT_EQ(test::error_kind([&] { extract_isosurface_paged(noise, params, {.memory_mb = 100}); }, &message),
            int(ErrorKind::bad_input));
  EXPECT_NE(message.find("the mesh at --iso 127.5"), std::string::npos) << message;
  EXPECT_NE(message.find("more than --memory 100"), std::string::npos) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  // What the refusal counted, given as the budget, extracts.
  const surface_mesh mesh = extract_isosurface_paged(noise, params, {.memory_mb = 200});
  EXPECT_GT(mesh_bytes(mesh.positions.size(), mesh.triangles.size()), uint64_t(6) << 20);
  EXPECT_LE(mesh_bytes(mesh.positions.size(), mesh.triangles.size()) + noise.voxels.size() +
                extraction_working_bytes(noise, params, mesh.positions.size()) + kMeshReserveBytes,
            uint64_t(200) << 20);
}

}  // namespace
}  // namespace lamina
