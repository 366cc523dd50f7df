// Memory budgets (GL-free): how many bytes of texture memory the page pool
// may take, from what the user asked for and what the GL reports.
#pragma once

#include <cstdint>

namespace lamina {

struct TextureBudgetParams {
  int64_t requested_mb = 0;      // --gpu-memory MB; 0: from the GL or the host
  int64_t gl_available_kb = 0;   // GL_NVX_gpu_memory_info / GL_ATI_meminfo, 0 where neither exists
  int64_t physical_bytes = 0;    // host memory, for a GL whose textures live in it (llvmpipe)
};

// The texture budget in bytes: the request if given; else 3/4 of what the
// GL reports free; else a quarter of physical memory (llvmpipe's textures
// are host memory, shared with the volume and everything else); else 1 GiB.
int64_t texture_budget_bytes(const TextureBudgetParams& params);

// Physical memory of this machine in bytes (0 when unknown).
int64_t physical_memory_bytes();

}  // namespace lamina
