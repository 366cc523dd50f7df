#include "lamina/paging/page_layout.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "lamina/common/error.h"

namespace lamina {

glm::ivec3 PageLayout::slot_origin(int64_t slot) const {
  const int64_t x = slot % slots.x, y = (slot / slots.x) % slots.y, z = slot / (int64_t(slots.x) * slots.y);
  return glm::ivec3(int(x), int(y), int(z)) * slot_side;
}

glm::ivec3 PageLayout::page_brick(int64_t page) const {
  const glm::ivec3 n = pages.bricks;
  return {int(page % n.x), int((page / n.x) % n.y), int(page / (int64_t(n.x) * n.y))};
}

PageLayout make_page_layout(const glm::ivec3& dims, const glm::dvec3& spacing, const PageLayoutParams& params) {
  PageLayout layout;
  layout.pages = make_brick_grid(dims, spacing, std::max(params.page_size, 1));
  layout.ghost = std::max(params.ghost, 0);
  layout.slot_side = layout.page_size() + 2 * layout.ghost;
  const int per_side = params.max_texture_side / layout.slot_side;
  if (per_side < 1)
    throw_gl("paging", "a page of " + std::to_string(layout.slot_side) + " texels a side exceeds the 3D texture limit of " +
                           std::to_string(params.max_texture_side));
  int64_t wanted = std::max<int64_t>(layout.pages.count(), 1);
  if (params.max_slots > 0) wanted = std::min(wanted, params.max_slots);
  // As near a cube of slots as the side limit allows, never more than `wanted`.
  const int64_t limit = per_side;
  const int64_t x = std::clamp<int64_t>(int64_t(std::floor(std::cbrt(double(wanted)) + 1e-9)), 1, limit);
  const int64_t y = std::clamp<int64_t>(int64_t(std::floor(std::sqrt(double(wanted / x)) + 1e-9)), 1, limit);
  const int64_t z = std::clamp<int64_t>(wanted / (x * y), 1, limit);
  layout.slots = {int(x), int(y), int(z)};
  return layout;
}

}  // namespace lamina
