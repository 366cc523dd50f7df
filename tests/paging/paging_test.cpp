// The GL-free parts of paging: brick ranges in one pass, page contents,
// layout, page table (LRU), streaming runs and budgets.
#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <set>

#include "lamina/common/error.h"
#include "lamina/paging/budget.h"
#include "lamina/paging/page_fill.h"
#include "lamina/paging/page_layout.h"
#include "lamina/paging/page_stream.h"
#include "lamina/paging/page_table.h"
#include "paging/random_volume.h"
#include "lamina/volume/phantoms.h"

namespace lamina {
namespace {

using test::random_volume;

TEST(VolumeBrickRanges, EqualTheRangesOfTheFloatCopy) {
  for (VoxelType type : {VoxelType::u8, VoxelType::i8, VoxelType::u16, VoxelType::i16, VoxelType::i32, VoxelType::f32})
    for (int brick : {1, 3, 8}) {
      const Volume v = random_volume(type, {13, 7, 10}, uint32_t(brick) * 31u + uint32_t(type));
      const BrickGrid grid = make_brick_grid(v.dims, v.spacing, brick);
      const std::vector<BrickRange> a = volume_brick_ranges(grid, v), b = brick_ranges(grid, data_values(v));
      ASSERT_EQ(a.size(), b.size());
      for (size_t i = 0; i < a.size(); ++i) {
        EXPECT_EQ(a[i].lo, b[i].lo) << to_string(type) << " brick " << brick << " #" << i;
        EXPECT_EQ(a[i].hi, b[i].hi) << to_string(type) << " brick " << brick << " #" << i;
      }
    }
}

TEST(PageFill, TexelsAreTheClampedVoxelsEncoded) {
  const Volume v = random_volume(VoxelType::i16, {9, 6, 5}, 7);
  const glm::ivec3 lo{-2, 3, 1}, size{14, 5, 6};
  std::vector<uint8_t> out(size_t(size.x) * size.y * size.z * 2);
  fill_block_texels(v, lo, size, out.data());
  for (int z = 0; z < size.z; ++z)
    for (int y = 0; y < size.y; ++y)
      for (int x = 0; x < size.x; ++x) {
        const glm::ivec3 c = glm::clamp(lo + glm::ivec3(x, y, z), glm::ivec3(0), v.dims - 1);
        uint16_t t;
        std::memcpy(&t, &out[((size_t(z) * size.y + y) * size.x + x) * 2], 2);
        EXPECT_EQ(double(t) - 32768.0, stored_value(v, c.x, c.y, c.z));
      }
}

// A texture holding the volume's axes in another order (TexelAxes): axis a
// of the block's texels runs along volume axis axes[a].
TEST(PageFill, TexelsFollowTheTexturesAxes) {
  const Volume v = random_volume(VoxelType::u16, {9, 6, 5}, 11);
  const glm::ivec3 lo{-1, 2, 0}, size{11, 4, 7};
  for (const glm::ivec3 axes : {glm::ivec3(2, 0, 1), glm::ivec3(1, 0, 2), glm::ivec3(0, 2, 1)}) {
    std::vector<uint8_t> out(size_t(size.x) * size.y * size.z * 2);
    fill_block_texels(v, lo, size, out.data(), axes);
    const glm::ivec3 n(size[axes[0]], size[axes[1]], size[axes[2]]);
    for (int k = 0; k < n.z; ++k)
      for (int j = 0; j < n.y; ++j)
        for (int i = 0; i < n.x; ++i) {
          glm::ivec3 c;
          c[axes[0]] = i;
          c[axes[1]] = j;
          c[axes[2]] = k;
          c = glm::clamp(lo + c, glm::ivec3(0), v.dims - 1);
          uint16_t t;
          std::memcpy(&t, &out[((size_t(k) * n.y + j) * n.x + i) * 2], 2);
          ASSERT_EQ(double(t), stored_value(v, c.x, c.y, c.z));
        }
  }
}

TEST(PageLayout, SlotsAreDisjointInsideTheTextureAndOffsetsMapVoxelsToTheirSlot) {
  PageLayoutParams p;
  p.page_size = 16;
  p.ghost = 2;
  p.max_slots = 11;
  p.max_texture_side = 70;   // 3 slots of 20 texels per side at most
  const PageLayout layout = make_page_layout({100, 33, 40}, glm::dvec3(1.0), p);
  EXPECT_EQ(layout.slot_side, 20);
  EXPECT_EQ(layout.pages.bricks, glm::ivec3(7, 3, 3));
  EXPECT_LE(layout.capacity(), 11);
  EXPECT_GE(layout.capacity(), 8);
  EXPECT_LE(layout.pool_texels().x, 70);
  std::set<std::tuple<int, int, int>> origins;
  for (int64_t s = 0; s < layout.capacity(); ++s) {
    const glm::ivec3 o = layout.slot_origin(s);
    EXPECT_TRUE(glm::all(glm::lessThanEqual(o + layout.slot_side, layout.pool_texels())));
    origins.insert({o.x, o.y, o.z});
  }
  EXPECT_EQ(int64_t(origins.size()), layout.capacity());
  // Page (3, 1, 2), voxel (50, 20, 33), in slot 5: its texel is the slot's ghost-th texel plus its place in the page.
  const int64_t page = layout.pages.index(3, 1, 2);
  EXPECT_EQ(layout.page_lo(page), glm::ivec3(48, 16, 32));
  const glm::ivec3 texel = glm::ivec3(50, 20, 33) + layout.texel_offset(page, 5);
  EXPECT_EQ(texel, layout.slot_origin(5) + 2 + glm::ivec3(2, 4, 1));
  p.max_texture_side = 19;
  EXPECT_THROW(make_page_layout({100, 33, 40}, glm::dvec3(1.0), p), Error);
}

TEST(PageTable, KeepsResidentPagesAndRecyclesTheLeastRecentlyUsed) {
  PageTable table(3);
  auto place = [&](int64_t page, uint64_t stamp) { return table.place(page, stamp); };
  EXPECT_TRUE(place(10, 1)->upload);
  EXPECT_TRUE(place(11, 1)->upload);
  EXPECT_TRUE(place(12, 2)->upload);
  EXPECT_FALSE(place(10, 3)->upload);  // resident: no upload, now the most recent
  const auto p = place(13, 4);         // evicts 11, the least recently used
  ASSERT_TRUE(p);
  EXPECT_TRUE(p->upload);
  EXPECT_EQ(p->evicted, 11);
  EXPECT_EQ(table.slot_of(11), -1);
  EXPECT_EQ(table.slot_of(13), p->slot);
  EXPECT_EQ(table.resident(), 3);
  // Every slot placed in batch 5: a fourth page does not fit that batch.
  EXPECT_TRUE(place(10, 5));
  EXPECT_TRUE(place(12, 5));
  EXPECT_TRUE(place(13, 5));
  EXPECT_FALSE(place(14, 5));
  EXPECT_TRUE(place(14, 6));
  table.clear();
  EXPECT_EQ(table.resident(), 0);
  EXPECT_TRUE(place(10, 7)->upload);
}

TEST(PageStream, RunsNeverNeedMorePagesThanThePoolHolds) {
  const std::vector<int64_t> pages{1, 1, 2, 3, 1, 4, 4, 2, 5};
  EXPECT_EQ(cut_page_runs(pages, 3), (std::vector<size_t>{0, 5, 9}));
  EXPECT_EQ(cut_page_runs(pages, 1), (std::vector<size_t>{0, 2, 3, 4, 5, 7, 8, 9}));
  EXPECT_EQ(cut_page_runs(pages, 100), (std::vector<size_t>{0, 9}));
  EXPECT_EQ(cut_page_runs({}, 4), (std::vector<size_t>{0}));
}

TEST(TextureBudget, RequestThenGlThenHostMemory) {
  EXPECT_EQ(texture_budget_bytes({512, 4000000, 1}), int64_t(512) << 20);
  EXPECT_EQ(texture_budget_bytes({0, 4000, 1}), 3000 * 1024);
  EXPECT_EQ(texture_budget_bytes({0, 0, int64_t(8) << 30}), int64_t(2) << 30);
  EXPECT_GT(physical_memory_bytes(), 0);
}

// --memory caps the default texture budget where textures are host memory
// and is refused, naming itself and the sizes, when it cannot work.
TEST(HostMemory, BudgetCapsTexturesAndIsRefusedWhenTooSmall) {
  EXPECT_EQ(texture_budget_bytes({0, 0, int64_t(8) << 30, 1024}), int64_t(512) << 20);
  EXPECT_EQ(texture_budget_bytes({0, 0, int64_t(8) << 30, 100000}), int64_t(2) << 30);
  EXPECT_EQ(texture_budget_bytes({2048, 0, int64_t(8) << 30, 1024}), int64_t(2048) << 20);  // as asked
  const auto problem = [](const HostMemoryParams& p) -> std::string {
    try {
      check_host_memory(p);
    } catch (const Error& e) {
      EXPECT_EQ(e.kind, ErrorKind::bad_input);
      return e.what();
    }
    return "";
  };
  HostMemoryParams p;
  p.textures_in_host = true;
  p.min_texture_bytes = int64_t(1) << 20;
  EXPECT_EQ(problem(p), "");  // no budget: nothing to check
  p.memory_mb = 4096;
  p.texture_bytes = int64_t(2048) << 20;
  p.gpu_memory_given = true;
  EXPECT_EQ(problem(p), "");
  p.texture_bytes = int64_t(5000) << 20;
  EXPECT_NE(problem(p).find("--memory: 4096 MB is less than --gpu-memory 5000 MB"), std::string::npos);
  p.textures_in_host = false;  // a GPU's own memory: no conflict
  EXPECT_EQ(problem(p), "");
  p.in_core_bytes = int64_t(4000) << 20;  // e.g. splat's float copy
  EXPECT_NE(problem(p).find("--memory: 4096 MB is too small: this needs at least 4192 MB (4000 MB held in memory"),
            std::string::npos);
}

}  // namespace
}  // namespace lamina
