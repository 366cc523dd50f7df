#include "paging/budget.h"

#include <unistd.h>

namespace lamina {

int64_t texture_budget_bytes(const TextureBudgetParams& params) {
  if (params.requested_mb > 0) return params.requested_mb << 20;
  if (params.gl_available_kb > 0) return params.gl_available_kb * 1024 / 4 * 3;
  if (params.physical_bytes > 0) return params.physical_bytes / 4;
  return int64_t(1) << 30;
}

int64_t physical_memory_bytes() {
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
  return pages > 0 && page > 0 ? int64_t(pages) * page : 0;
}

}  // namespace lamina
