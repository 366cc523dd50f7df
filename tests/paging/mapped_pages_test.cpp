// Pages filled from a mapped (or cached) file are the pages filled from the
// same file read into memory: the same texels, ghosts included, and the same
// brick ranges, on files written here and on the repository's data/.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "lamina/paging/page_fill.h"
#include "lamina/paging/page_layout.h"
#include "support/test_support.h"
#include "lamina/volume/reader_support.h"
#include "lamina/volume/readers.h"

namespace lamina {
namespace {

void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

void expect_same_pages(const Volume& mapped, const Volume& memory, int page_size, bool must_map = true) {
  if (must_map) {
    ASSERT_NE(mapped.voxels.mapping(), nullptr) << mapped.source;
  }
  ASSERT_EQ(memory.voxels.mapping(), nullptr);
  ASSERT_EQ(mapped.dims, memory.dims);
  ASSERT_EQ(mapped.type, memory.type);
  const PageLayout layout = make_page_layout(mapped.dims, mapped.spacing, {page_size, 2, 0, 2048});
  const size_t texels = size_t(layout.slot_side) * layout.slot_side * layout.slot_side * texel_bytes(mapped.type);
  std::vector<uint8_t> a(texels), b(texels);
  for (int64_t page = 0; page < layout.pages.count(); ++page) {
    const glm::ivec3 lo = layout.page_lo(page) - layout.ghost;
    fill_block_texels(mapped, lo, glm::ivec3(layout.slot_side), a.data());
    fill_block_texels(memory, lo, glm::ivec3(layout.slot_side), b.data());
    ASSERT_EQ(std::memcmp(a.data(), b.data(), texels), 0) << mapped.source << " page " << page;
  }
  const BrickGrid grid = make_brick_grid(mapped.dims, mapped.spacing, 8);
  const std::vector<BrickRange> ra = volume_brick_ranges(grid, mapped), rb = volume_brick_ranges(grid, memory);
  ASSERT_EQ(ra.size(), rb.size());
  for (size_t i = 0; i < ra.size(); ++i) {
    ASSERT_EQ(ra[i].lo, rb[i].lo) << i;
    ASSERT_EQ(ra[i].hi, rb[i].hi) << i;
  }
}

TEST(MappedPages, FilesWrittenToDisk) {
  const std::string dir = test::scratch_dir("mapped_pages");
  const glm::ivec3 dims{37, 21, 19};  // pages of 16 do not divide it
  const size_t count = size_t(dims.x) * dims.y * dims.z;
  for (const char* type : {"uint8", "int16", "uint16", "float"}) {
    const size_t size = std::string(type) == "float" ? 4 : std::string(type) == "uint8" ? 1 : 2;
    std::string data(count * size, '\0');
    for (size_t n = 0; n < count; ++n) {
      const double v = std::sin(0.37 * double(n)) * 0.5 + 0.5;
      if (size == 4) {
        const float f = float(v * 1000 - 300);
        std::memcpy(&data[n * 4], &f, 4);
      } else if (size == 2) {
        const uint16_t u = uint16_t(v * 65535);
        std::memcpy(&data[n * 2], &u, 2);
      } else {
        data[n] = char(uint8_t(v * 255));
      }
    }
    const std::string bytes = std::string("NRRD0004\ntype: ") + type +
                              "\ndimension: 3\nsizes: 37 21 19\nendian: little\nencoding: raw\n\n" + data;
    const std::string path = dir + "/" + type + ".nrrd";
    write_bytes(path, bytes);
    expect_same_pages(read_volume(path), read_nrrd_memory(bytes, path), 16);
  }
}

TEST(MappedPages, RepositoryData) {
  const std::string cache = test::scratch_dir("mapped_pages_cache");
  ReadParams params;
  params.cache_dir = cache;
  params.cache_min_bytes = 1;  // the compressed files go through the cache
  for (const char* name : {"ct_head_vtk_headsq_64x64x93_i16.nrrd", "ct_tooth_103x94x161_u8.nrrd",
                           "sim_ironprot_68x68x68_u8.nrrd", "sim_hydrogen_orbital_64x64x64_f32.vti",
                           "ct_engine_256x256x128_u8.vti", "mri_head_t1_seg3d_160x232x160_u8.nii.gz"}) {
    const std::string path = test::data_file(name);
    const std::string bytes = detail::read_file_bytes(path);
    const std::string lower = detail::lower(path);
    const Volume memory = lower.ends_with(".vti")    ? read_vti_memory(bytes, path)
                          : lower.ends_with(".nrrd") ? read_nrrd_memory(bytes, path)
                                                     : read_nifti_memory(bytes, path);
    // Inline (base64) VTI data is decoded in memory, the rest is mapped.
    expect_same_pages(read_volume(path, std::nullopt, params), memory, 64,
                      std::string(name) != "sim_hydrogen_orbital_64x64x64_f32.vti");
  }
}

}  // namespace
}  // namespace lamina
