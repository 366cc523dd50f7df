// The bytes of a Volume's samples: either its own, or a view of memory that
// someone else owns (a numpy array, a memory-mapped file), kept alive by a
// shared owner so that a Volume over it can be copied and stored freely.
//
// A view of a memory-mapped file (volume/mapped_file.h) also knows its
// mapping, so that a pass over the voxels can release the pages it has read
// (note_voxels_read) and keep the process's resident memory bounded.
//
// It has the few std::vector<uint8_t> operations lamina uses. Writing through
// a view (the non-const data() or operator[]) first copies the bytes into
// the buffer's own storage, so a view never modifies the memory it shows.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <initializer_list>
#include <memory>
#include <utility>
#include <vector>

namespace lamina {

class MappedRegion;

class VoxelBuffer {
 public:
  VoxelBuffer() = default;
  VoxelBuffer(std::initializer_list<uint8_t> bytes) : owned_(bytes) {}
  VoxelBuffer(std::vector<uint8_t> bytes) : owned_(std::move(bytes)) {}

  // `size` bytes at `data`, valid as long as `owner` lives; nothing is copied.
  static VoxelBuffer view(const uint8_t* data, size_t size, std::shared_ptr<const void> owner) {
    VoxelBuffer buffer;
    buffer.view_ = data;
    buffer.view_size_ = size;
    buffer.owner_ = std::move(owner);
    return buffer;
  }

  // The same over a read-only file mapping, which `mapping` owns (it unmaps).
  static VoxelBuffer mapped(const uint8_t* data, size_t size, std::shared_ptr<const MappedRegion> mapping) {
    const MappedRegion* region = mapping.get();
    VoxelBuffer buffer = view(data, size, std::shared_ptr<const void>(std::move(mapping)));
    buffer.mapping_ = region;
    return buffer;
  }

  bool is_view() const { return owner_ != nullptr; }
  // The mapping this buffer views, or nullptr (own bytes, or another owner's memory).
  const MappedRegion* mapping() const { return mapping_; }
  size_t size() const { return is_view() ? view_size_ : owned_.size(); }
  bool empty() const { return size() == 0; }
  const uint8_t* data() const { return is_view() ? view_ : owned_.data(); }
  uint8_t* data() {
    own();
    return owned_.data();
  }
  uint8_t operator[](size_t i) const { return data()[i]; }
  uint8_t& operator[](size_t i) { return data()[i]; }
  const uint8_t* begin() const { return data(); }
  const uint8_t* end() const { return data() + size(); }
  uint8_t* begin() { return data(); }
  uint8_t* end() { return data() + size(); }
  // The same bytes, owned or viewed.
  friend bool operator==(const VoxelBuffer& a, const VoxelBuffer& b) {
    return a.size() == b.size() && (a.size() == 0 || std::memcmp(a.data(), b.data(), a.size()) == 0);
  }

  void resize(size_t size) {
    own();
    owned_.resize(size);
  }
  void push_back(uint8_t value) {
    own();
    owned_.push_back(value);
  }
  void assign(size_t size, uint8_t value) {
    drop_view();
    owned_.assign(size, value);
  }

 private:
  void own() {
    if (!is_view()) return;
    owned_.assign(view_, view_ + view_size_);
    drop_view();
  }
  void drop_view() {
    view_ = nullptr;
    view_size_ = 0;
    mapping_ = nullptr;
    owner_.reset();
  }

  std::vector<uint8_t> owned_;
  const uint8_t* view_ = nullptr;
  size_t view_size_ = 0;
  const MappedRegion* mapping_ = nullptr;  // kept alive by owner_
  std::shared_ptr<const void> owner_;
};

}  // namespace lamina
