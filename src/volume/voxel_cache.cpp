#include "lamina/volume/voxel_cache.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <random>

#include "lamina/common/error.h"

namespace fs = std::filesystem;

namespace lamina::detail {

namespace {

constexpr char kMagic[8] = {'L', 'A', 'M', 'I', 'N', 'A', 'V', 'C'};
constexpr uint32_t kVersion = 1;
constexpr uint64_t kHeaderBytes = 4096;  // the voxels start page-aligned
constexpr uint64_t kHashedPrefix = uint64_t(1) << 20;

uint64_t fnv1a(std::string_view bytes, uint64_t h = 1469598103934665603ull) {
  for (const char c : bytes) {
    h ^= uint8_t(c);
    h *= 1099511628211ull;
  }
  return h;
}

std::string hex(uint64_t v) {
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(v));
  return text;
}

// What identifies the file's contents without reading all of it.
struct CacheKey {
  std::string text;  // absolute path and the reader's choices
  uint64_t size = 0;
  int64_t mtime_ns = 0;
  uint64_t head_hash = 0;
};

CacheKey make_key(const std::string& path, const std::string& reader) {
  std::error_code ec;
  const fs::path absolute = fs::absolute(path, ec);
  CacheKey key;
  key.text = (ec ? path : absolute.lexically_normal().string()) + '\n' + reader;
  struct stat st{};
  if (stat(path.c_str(), &st) != 0) throw_bad_input(path, std::string("cannot stat the file (") + std::strerror(errno) + ")");
  key.size = uint64_t(st.st_size);
  key.mtime_ns = int64_t(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec;
  key.head_hash = fnv1a(read_file_range(path, 0, kHashedPrefix));
  return key;
}

// The entry's header: fixed fields, the key text, then a checksum of all before it.
struct EntryHeader {
  CacheKey key;
  uint32_t type = 0;
  uint64_t count = 0;
  uint64_t payload = 0;
  double lo = 0, hi = 0;
};

template <class T>
void put(std::string& out, const T& v) {
  out.append(reinterpret_cast<const char*>(&v), sizeof v);
}

std::string encode_header(const EntryHeader& h) {
  std::string out(kMagic, 8);
  put(out, kVersion);
  put(out, h.key.size);
  put(out, h.key.mtime_ns);
  put(out, h.key.head_hash);
  put(out, h.type);
  put(out, h.count);
  put(out, h.payload);
  put(out, h.lo);
  put(out, h.hi);
  put(out, uint32_t(h.key.text.size()));
  out += h.key.text;
  put(out, fnv1a(out));
  out.resize(size_t(kHeaderBytes), '\0');
  return out;
}

// The header of an entry for `key` if it is whole and matches it; else nothing.
std::optional<EntryHeader> valid_entry(const std::string& entry, const CacheKey& key, VoxelType type) {
  std::error_code ec;
  const uint64_t length = fs::file_size(entry, ec);
  if (ec || length < kHeaderBytes) return std::nullopt;
  const std::string bytes = read_file_range(entry, 0, kHeaderBytes);
  if (bytes.size() != kHeaderBytes || key.text.size() > kHeaderBytes - 128) return std::nullopt;
  EntryHeader h;
  h.key = key;
  size_t at = 8;
  const auto get = [&](auto& v) {
    std::memcpy(&v, bytes.data() + at, sizeof v);
    at += sizeof v;
  };
  uint32_t version = 0, text_size = 0;
  CacheKey stored;
  get(version);
  get(stored.size);
  get(stored.mtime_ns);
  get(stored.head_hash);
  get(h.type);
  get(h.count);
  get(h.payload);
  get(h.lo);
  get(h.hi);
  get(text_size);
  if (std::memcmp(bytes.data(), kMagic, 8) != 0 || version != kVersion || text_size != key.text.size() ||
      bytes.compare(at, text_size, key.text) != 0)
    return std::nullopt;
  at += text_size;
  uint64_t checksum = 0;
  get(checksum);
  if (checksum != fnv1a(std::string_view(bytes).substr(0, at - sizeof checksum))) return std::nullopt;
  if (stored.size != key.size || stored.mtime_ns != key.mtime_ns || stored.head_hash != key.head_hash ||
      h.type != uint32_t(type) || h.payload != h.count * voxel_size(type) || length != kHeaderBytes + h.payload)
    return std::nullopt;
  return h;
}

// A file written under a temporary name, removed unless committed.
struct TemporaryFile {
  std::string path;
  int fd = -1;
  bool committed = false;
  ~TemporaryFile() {
    if (fd >= 0) close(fd);
    if (!committed && !path.empty()) unlink(path.c_str());
  }
};

void write_all(int fd, const char* data, size_t size, uint64_t offset, const std::string& what) {
  while (size > 0) {
    const ssize_t n = pwrite(fd, data, size, off_t(offset));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw_bad_input(what, std::string("cannot write the cache entry (") + std::strerror(errno) + ")");
    data += n;
    size -= size_t(n);
    offset += uint64_t(n);
  }
}

}  // namespace

std::string cache_folder(const ReadParams& params) {
  if (!params.cache_dir.empty()) return params.cache_dir;
  if (const char* dir = std::getenv("LAMINA_CACHE_DIR"); dir && *dir) return dir;
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg) return (fs::path(xdg) / "lamina").string();
  if (const char* home = std::getenv("HOME"); home && *home) return (fs::path(home) / ".cache" / "lamina").string();
  return "";
}

bool wants_cache(uint64_t decoded_bytes, const ReadParams& params) {
  if (decoded_bytes >= params.cache_min_bytes) return true;
  return params.memory_mb > 0 && decoded_bytes > (uint64_t(params.memory_mb) << 20) / 2;
}

std::string cache_entry_path(const std::string& path, const std::string& reader, const ReadParams& params) {
  std::error_code ec;
  const fs::path absolute = fs::absolute(path, ec);
  const std::string name = (ec ? path : absolute.lexically_normal().string()) + '\n' + reader;
  return (fs::path(cache_folder(params)) / (hex(fnv1a(name)) + ".voxels")).string();
}

bool read_through_cache(Volume& volume, const std::string& path, const std::string& reader, FileType type,
                        bool big_endian, int components, int component, const ReadParams& params,
                        const ByteSource& source) {
  const std::string folder = cache_folder(params);
  std::error_code ec;
  if (folder.empty() || (fs::create_directories(folder, ec), ec) || access(folder.c_str(), W_OK) != 0) return false;
  const CacheKey key = make_key(path, reader);
  const std::string entry = cache_entry_path(path, reader, params);
  VoxelConverter converter(volume.source, type, big_endian, components, component);
  const VoxelType stored = converter.stored_type();
  const uint64_t count = uint64_t(volume.voxel_count()), payload = count * voxel_size(stored);
  std::optional<EntryHeader> header = valid_entry(entry, key, stored);
  if (!header || header->count != count) {
    struct statvfs fsinfo{};
    const auto mib = [](uint64_t b) { return std::to_string((b + (1 << 20) - 1) >> 20) + " MiB"; };
    if (statvfs(folder.c_str(), &fsinfo) == 0 && uint64_t(fsinfo.f_bavail) * fsinfo.f_frsize < payload + kHeaderBytes)
      throw_bad_input(volume.source, "its decoded voxels need " + mib(payload) + " in the cache " + quote(folder) +
                                         ", which has " + mib(uint64_t(fsinfo.f_bavail) * fsinfo.f_frsize) + " free");
    TemporaryFile temp;
    std::random_device random;
    temp.path = entry + ".tmp." + std::to_string(getpid()) + "." + hex(random());
    temp.fd = open(temp.path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (temp.fd < 0) return false;
    // Buffered writes into the page cache: the process holds only the buffer.
    std::string buffer;
    buffer.reserve(size_t(8) << 20);
    uint64_t written = kHeaderBytes;
    const auto flush = [&] {
      write_all(temp.fd, buffer.data(), buffer.size(), written, entry);
      written += buffer.size();
      buffer.clear();
    };
    source([&](std::string_view bytes) {
      converter.push(bytes, [&](const uint8_t* voxels, size_t size) {
        if (written - kHeaderBytes + buffer.size() + size > payload)
          throw_bad_input(volume.source, "the data holds more voxels than the header says");
        buffer.append(reinterpret_cast<const char*>(voxels), size);
        if (buffer.size() >= (size_t(8) << 20)) flush();
      });
    });
    flush();
    if (converter.voxels() != count)
      throw_bad_input(volume.source, "the data holds " + std::to_string(converter.voxels()) + " voxels, the header " +
                                         std::to_string(count));
    EntryHeader made;
    made.key = key;
    made.type = uint32_t(stored);
    made.count = count;
    made.payload = payload;
    made.lo = converter.range().min;
    made.hi = converter.range().max;
    const std::string head = encode_header(made);
    write_all(temp.fd, head.data(), head.size(), 0, entry);
    close(temp.fd);
    temp.fd = -1;
    if (std::rename(temp.path.c_str(), entry.c_str()) != 0)
      throw_bad_input(entry, std::string("cannot rename the cache entry into place (") + std::strerror(errno) + ")");
    temp.committed = true;
    header = made;
  }
  volume.type = stored;
  const auto map = map_file(entry, kHeaderBytes, payload, release_window_bytes(params.memory_mb));
  volume.voxels = VoxelBuffer::mapped(map->data(), size_t(payload), map);
  volume.stored_range = {header->lo, header->hi};
  if (type.f64) volume.notes.push_back("f64 voxels converted to f32");
  volume.notes.push_back("voxels decoded once into the cache " + entry);
  return true;
}

}  // namespace lamina::detail
