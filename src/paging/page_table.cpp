#include "lamina/paging/page_table.h"

namespace lamina {

PageTable::PageTable(int64_t slots)
    : slot_page_(size_t(std::max<int64_t>(slots, 0)), -1), slot_stamp_(slot_page_.size(), 0) {
  for (int64_t s = 0; s < capacity(); ++s) by_age_.insert({0, s});
}

void PageTable::clear() {
  *this = PageTable(capacity());
}

int64_t PageTable::slot_of(int64_t page) const {
  const auto it = page_slot_.find(page);
  return it == page_slot_.end() ? -1 : it->second;
}

std::optional<PageTable::Placement> PageTable::place(int64_t page, uint64_t stamp) {
  Placement placement;
  placement.slot = slot_of(page);
  if (placement.slot < 0) {
    if (by_age_.empty()) return std::nullopt;
    const auto oldest = *by_age_.begin();
    // Stamp 0 marks slots never placed; a slot placed at `stamp` is in use.
    if (oldest.first == stamp) return std::nullopt;
    placement.slot = oldest.second;
    placement.upload = true;
    placement.evicted = slot_page_[size_t(placement.slot)];
    if (placement.evicted >= 0) page_slot_.erase(placement.evicted);
    slot_page_[size_t(placement.slot)] = page;
    page_slot_[page] = placement.slot;
  }
  const size_t s = size_t(placement.slot);
  by_age_.erase({slot_stamp_[s], placement.slot});
  slot_stamp_[s] = stamp;
  by_age_.insert({stamp, placement.slot});
  return placement;
}

}  // namespace lamina
