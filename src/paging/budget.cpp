#include "lamina/paging/budget.h"

#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <string>

#include "lamina/common/error.h"

namespace lamina {

int64_t texture_budget_bytes(const TextureBudgetParams& params) {
  if (params.requested_mb > 0) return params.requested_mb << 20;
  if (params.gl_available_kb > 0) return params.gl_available_kb * 1024 / 4 * 3;
  const int64_t host = params.host_memory_mb > 0 ? (params.host_memory_mb << 20) / 2 : INT64_MAX;
  if (params.physical_bytes > 0) return std::min(params.physical_bytes / 4, host);
  return std::min(int64_t(1) << 30, host);
}

void check_host_memory(const HostMemoryParams& params) {
  if (params.memory_mb <= 0) return;
  const int64_t budget = params.memory_mb << 20;
  const auto mb = [](int64_t bytes) { return std::to_string((bytes + (1 << 20) - 1) >> 20) + " MB"; };
  if (params.textures_in_host && params.gpu_memory_given && params.texture_bytes > budget)
    throw_bad_input("--memory", std::to_string(params.memory_mb) + " MB is less than --gpu-memory " +
                                    mb(params.texture_bytes) + ": this GL's textures are host memory");
  const int64_t need = params.in_core_bytes + (params.textures_in_host ? params.min_texture_bytes : 0) +
                       params.surface_bytes + kHostReserveBytes;
  if (need > budget)
    throw_bad_input("--memory", std::to_string(params.memory_mb) + " MB is too small: this needs at least " + mb(need) +
                                    " (" + mb(params.in_core_bytes) + " held in memory, " +
                                    mb(params.textures_in_host ? params.min_texture_bytes : 0) + " of textures, " +
                                    (params.surface_bytes ? mb(params.surface_bytes) + " for the surface, " : "") +
                                    mb(kHostReserveBytes) + " for the GL and buffers)");
}

int64_t physical_memory_bytes() {
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
  return pages > 0 && page > 0 ? int64_t(pages) * page : 0;
}

}  // namespace lamina
