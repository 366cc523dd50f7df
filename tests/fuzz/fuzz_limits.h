// What every reader fuzz target shares: the reader limits, and the rule that
// a lamina::Error is a clean refusal while anything else is a finding.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "lamina/common/error.h"
#include "lamina/volume/readers.h"

namespace lamina::fuzz {

// 256 MB of voxels at most, and no detached data files: the fuzzer must not
// exhaust memory or read the machine's files.
inline ReadParams read_params() {
  ReadParams p;
  p.max_bytes = uint64_t(256) << 20;
  p.allow_data_files = false;
  return p;
}

inline std::string_view as_text(const uint8_t* data, size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

// Runs `read`; a Error must be a one-line bad-input message naming the source.
template <typename Read>
int run(Read read, const char* source) {
  try {
    const Volume v = read();
    // A volume that loads must be self-consistent.
    if (v.voxels.size() != size_t(v.voxel_count()) * voxel_size(v.type)) __builtin_trap();
  } catch (const Error& e) {
    const std::string_view m = e.what();
    if (e.kind != ErrorKind::bad_input || !m.starts_with(source) || m.find('\n') != std::string_view::npos)
      __builtin_trap();
  }
  return 0;
}

}  // namespace lamina::fuzz
