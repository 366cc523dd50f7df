// Memory budgets (GL-free): how many bytes of texture memory the page pool
// may take, from what the user asked for and what the GL reports.
#pragma once

#include <cstdint>

namespace lamina {

struct TextureBudgetParams {
  int64_t requested_mb = 0;      // --gpu-memory MB; 0: from the GL or the host
  int64_t gl_available_kb = 0;   // GL_NVX_gpu_memory_info / GL_ATI_meminfo, 0 where neither exists
  int64_t physical_bytes = 0;    // host memory, for a GL whose textures live in it (llvmpipe)
  int64_t host_memory_mb = 0;    // --memory MB; 0: none given
};

// The texture budget in bytes: the request if given; else 3/4 of what the
// GL reports free; else a quarter of physical memory (llvmpipe's textures
// are host memory, shared with the volume and everything else), and no more
// than half the host memory budget when one is given; else 1 GiB.
int64_t texture_budget_bytes(const TextureBudgetParams& params);

// What a frame needs of the host memory budget.
struct HostMemoryParams {
  int64_t memory_mb = 0;          // --memory MB; 0: none given (nothing is checked)
  bool textures_in_host = false;  // the GL's textures are host memory (it reports no texture memory: llvmpipe)
  int64_t texture_bytes = 0;      // the texture budget
  int64_t min_texture_bytes = 0;  // the least the textures can take (slice3d: one page slot)
  int64_t in_core_bytes = 0;      // what the mode holds in memory whatever the budget (slice2d, splat)
  bool gpu_memory_given = false;  // texture_bytes is --gpu-memory
  int64_t surface_bytes = 0;      // an isosurface drawn (--iso): its mesh, buffers, gradient texture and extraction
};
// Host memory besides the volume's own and its textures: the GL, the
// framebuffers, a mapping's release window, scratch.
inline constexpr int64_t kHostReserveBytes = int64_t(192) << 20;
// Throws a bad-input error naming --memory when the budget cannot work: below
// what the mode must hold in core, or the least texture memory, plus the
// surface and the reserve; or, where textures are host memory, below a given --gpu-memory.
void check_host_memory(const HostMemoryParams& params);

// Physical memory of this machine in bytes (0 when unknown).
int64_t physical_memory_bytes();

}  // namespace lamina
