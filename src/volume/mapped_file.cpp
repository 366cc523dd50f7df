#include "lamina/volume/mapped_file.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "lamina/common/error.h"

namespace lamina {

namespace {

struct FileDescriptor {
  int fd = -1;
  ~FileDescriptor() {
    if (fd >= 0) close(fd);
  }
};

uint64_t length_of(int fd, const std::string& path) {
  struct stat st{};
  if (fstat(fd, &st) != 0) throw_bad_input(path, std::string("cannot read the file's size (") + std::strerror(errno) + ")");
  if (!S_ISREG(st.st_mode)) throw_bad_input(path, "not a regular file");
  return uint64_t(st.st_size);
}

int open_file(const std::string& path) {
  const int fd = open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    if (errno == ENOENT) throw_bad_input(path, "no such file");
    throw_bad_input(path, std::string("cannot open the file (") + std::strerror(errno) + ")");
  }
  return fd;
}

}  // namespace

uint64_t file_length(const std::string& path) {
  FileDescriptor file{open_file(path)};
  return length_of(file.fd, path);
}

MappedRegion::MappedRegion(const std::string& path, uint64_t offset, uint64_t length, uint64_t release_window)
    : size_(length), window_(std::max<uint64_t>(release_window, 1)) {
  FileDescriptor file{open_file(path)};
  const uint64_t file_size = length_of(file.fd, path);
  if (length == 0 || offset > file_size || length > file_size - offset)
    throw_bad_input(path, "needs " + std::to_string(length) + " bytes at offset " + std::to_string(offset) +
                              ", the file holds " + std::to_string(file_size));
  const uint64_t page = uint64_t(sysconf(_SC_PAGE_SIZE));
  const uint64_t start = offset / page * page;
  base_length_ = size_t(offset - start + length);
  base_ = mmap(nullptr, base_length_, PROT_READ, MAP_SHARED, file.fd, off_t(start));
  if (base_ == MAP_FAILED) {
    base_ = nullptr;
    throw_bad_input(path, std::string("cannot map the file (") + std::strerror(errno) + ")");
  }
  data_ = static_cast<const uint8_t*>(base_) + (offset - start);
}

MappedRegion::~MappedRegion() {
  if (base_) munmap(base_, base_length_);
}

void MappedRegion::note_read(uint64_t bytes) const {
  if (read_.fetch_add(bytes, std::memory_order_relaxed) + bytes < window_) return;
  read_.store(0, std::memory_order_relaxed);
  release();
}

void MappedRegion::release() const {
  // Read-only shared file pages: dropping them loses nothing, the next read
  // maps them again from the page cache (or the disk).
  madvise(base_, base_length_, MADV_DONTNEED);
}

std::shared_ptr<const MappedRegion> map_file(const std::string& path, uint64_t offset, uint64_t length,
                                             uint64_t release_window) {
  return std::make_shared<const MappedRegion>(path, offset, length, release_window);
}

uint64_t release_window_bytes(int64_t memory_mb) {
  const uint64_t most = uint64_t(256) << 20, least = uint64_t(16) << 20;
  if (memory_mb <= 0) return most;
  return std::clamp<uint64_t>((uint64_t(memory_mb) << 20) / 8, least, most);
}

void note_voxels_read(const VoxelBuffer& voxels, uint64_t bytes) {
  if (const MappedRegion* map = voxels.mapping()) map->note_read(bytes);
}

}  // namespace lamina
