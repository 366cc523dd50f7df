// The page table (GL-free): which page each pool slot holds, and which slot
// to recycle. Pages stay resident across frames; a slot is recycled least
// recently used first, never one already placed in the current batch (a
// batch is the pages one draw needs at once; see page_stream.h).
#pragma once

#include <algorithm>
#include <cstdint>
#include <optional>
#include <set>
#include <unordered_map>
#include <utility>
#include <vector>

namespace lamina {

class PageTable {
 public:
  explicit PageTable(int64_t slots = 0);

  struct Placement {
    int64_t slot = -1;
    bool upload = false;       // the page was not resident: fill the slot
    int64_t evicted = -1;      // the page the slot held before, or -1
  };
  // Makes `page` resident for the batch `stamp` (stamps start at 1 and only grow): its
  // slot if it is resident, else the least recently used slot not placed at
  // `stamp`. Empty when every slot is already placed at `stamp`.
  std::optional<Placement> place(int64_t page, uint64_t stamp);
  // The slot holding `page`, or -1.
  int64_t slot_of(int64_t page) const;
  int64_t capacity() const { return int64_t(slot_page_.size()); }
  int64_t resident() const { return int64_t(page_slot_.size()); }
  // Forgets every page (the pool's contents became invalid).
  void clear();

 private:
  std::vector<int64_t> slot_page_;
  std::vector<uint64_t> slot_stamp_;
  std::unordered_map<int64_t, int64_t> page_slot_;
  std::set<std::pair<uint64_t, int64_t>> by_age_;  // (stamp, slot), oldest first
};

}  // namespace lamina
