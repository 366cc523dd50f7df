#include "lamina/paging/page_stream.h"

#include <algorithm>
#include <unordered_set>

namespace lamina {

std::vector<size_t> cut_page_runs(const std::vector<int64_t>& box_pages, int64_t capacity) {
  std::vector<size_t> starts{0};
  std::unordered_set<int64_t> pages;
  const size_t most = size_t(std::max<int64_t>(capacity, 1));
  for (size_t b = 0; b < box_pages.size(); ++b) {
    if (!pages.count(box_pages[b]) && pages.size() == most) {
      starts.push_back(b);
      pages.clear();
    }
    pages.insert(box_pages[b]);
  }
  if (box_pages.empty()) starts.clear();
  starts.push_back(box_pages.size());
  return starts;
}

}  // namespace lamina
