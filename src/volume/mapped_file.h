// Read-only memory maps of volume files, and the release of what a pass over
// one has read.
//
// A mapped volume's pages count in the process's resident memory once read,
// though the kernel keeps them in its page cache either way. Every pass over
// the voxels (the stored range, the brick ranges, the page fills, a texture
// upload) says how much it read (note_voxels_read); once the reads since the
// last release exceed the mapping's window, its pages are dropped from the
// process (madvise MADV_DONTNEED) and read again from the page cache if
// needed, so a volume larger than host memory costs at most the window.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include "lamina/volume/voxel_buffer.h"

namespace lamina {

class MappedRegion {
 public:
  // Maps `length` (> 0) bytes at `offset` of the regular file `path`. The
  // file's length is checked first: a file shorter than offset + length is a
  // bad-input error naming `path` (so the map can never fault past the end of
  // the file), as are a file that cannot be opened or mapped.
  MappedRegion(const std::string& path, uint64_t offset, uint64_t length, uint64_t release_window);
  ~MappedRegion();
  MappedRegion(const MappedRegion&) = delete;
  MappedRegion& operator=(const MappedRegion&) = delete;

  const uint8_t* data() const { return data_; }
  uint64_t size() const { return size_; }
  uint64_t release_window() const { return window_; }
  // Counts `bytes` as read, releasing every page once the window is exceeded.
  void note_read(uint64_t bytes) const;
  // Drops every page of the mapping from the process now.
  void release() const;

 private:
  void* base_ = nullptr;
  size_t base_length_ = 0;
  const uint8_t* data_ = nullptr;
  uint64_t size_ = 0;
  uint64_t window_ = 0;
  mutable std::atomic<uint64_t> read_{0};
};

std::shared_ptr<const MappedRegion> map_file(const std::string& path, uint64_t offset, uint64_t length,
                                             uint64_t release_window);

// The length of the regular file `path`; throws a bad-input error naming it
// when it is missing, not a regular file or unreadable (permissions included).
uint64_t file_length(const std::string& path);

// Bytes a mapping may hold resident between releases for a host memory budget
// (0: none given): an eighth of the budget within [16 MiB, 256 MiB].
uint64_t release_window_bytes(int64_t memory_mb);

// note_read on the buffer's mapping; nothing for a buffer that is not a mapping.
void note_voxels_read(const VoxelBuffer& voxels, uint64_t bytes);

}  // namespace lamina
