// The codecs the readers decode with: zlib and gzip (whole or streamed), xz,
// bzip2, LZ4 blocks and base64.
#include "lamina/volume/codecs.h"

#include <algorithm>
#include <bzlib.h>
#include <cstring>
#include <limits>
#include <lz4.h>
#include <lzma.h>
#include <zlib.h>

#include "lamina/common/error.h"
#include "lamina/volume/reader_support.h"

namespace lamina::detail {

std::string inflate_prefix(std::string_view compressed, uint64_t wanted, const std::string& source,
                           const std::string& what) {
  z_stream z{};
  // 15 + 32: a 32 KiB window and automatic zlib / gzip header detection.
  if (inflateInit2(&z, 15 + 32) != Z_OK) throw_bad_input(source, "cannot start zlib");
  std::string out;
  // Grow the output as data arrives, so a header promising more than the
  // stream holds costs no more memory than the stream itself.
  out.resize(size_t(std::min<uint64_t>(wanted, uint64_t(compressed.size()) * 4 + 4096)));
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(compressed.data()));
  uint64_t in_left = compressed.size();
  uint64_t produced = 0;
  int status = Z_OK;
  ProgressCounter progress(current_read_progress(), "decompressing", int64_t(std::min<uint64_t>(wanted, INT64_MAX)));
  progress.start();
  while (produced < wanted) {
    if (produced == out.size()) out.resize(size_t(std::min<uint64_t>(wanted, std::max<uint64_t>(out.size() * 2, 4096))));
    const uint64_t chunk_in = std::min<uint64_t>(in_left, std::numeric_limits<uInt>::max());
    // 16 MiB a call when someone follows the progress.
    const uint64_t call_out = current_read_progress() ? uint64_t(16) << 20 : std::numeric_limits<uInt>::max();
    const uint64_t chunk_out = std::min<uint64_t>(out.size() - produced, call_out);
    z.avail_in = uInt(chunk_in);
    z.next_out = reinterpret_cast<Bytef*>(out.data() + produced);
    z.avail_out = uInt(chunk_out);
    status = inflate(&z, Z_NO_FLUSH);
    in_left -= chunk_in - z.avail_in;
    produced += chunk_out - z.avail_out;
    progress.add(int64_t(chunk_out - z.avail_out));
    if (status == Z_STREAM_END) {
      // Another gzip member may follow (concatenated .gz files).
      if (in_left >= 2 && uint8_t(*z.next_in) == 0x1f && uint8_t(z.next_in[1]) == 0x8b) {
        inflateReset(&z);
        continue;
      }
      break;
    }
    if (status == Z_BUF_ERROR && in_left == 0) break;  // the input ends mid-stream: truncated
    if (status != Z_OK) {
      const std::string message = z.msg ? z.msg : "error " + std::to_string(status);
      inflateEnd(&z);
      throw_bad_input(source, "corrupt " + what + " (zlib: " + quote(message) + ")");
    }
    if (in_left == 0 && z.avail_out != 0) break;
  }
  inflateEnd(&z);
  out.resize(size_t(produced));
  return out;
}

namespace {

// Output for a decompressor that grows as data arrives (as inflate_prefix), so
// a header promising more than the stream holds costs no more than the stream.
struct GrowingOutput {
  std::string bytes;
  uint64_t produced = 0;
  uint64_t wanted = 0;
  GrowingOutput(uint64_t wanted, size_t input_size)
      : bytes(size_t(std::min<uint64_t>(wanted, uint64_t(input_size) * 4 + 4096)), '\0'), wanted(wanted) {}
  // Room for the next call: grows the buffer when it is full; returns the free bytes (capped at `cap`).
  uint64_t room(uint64_t cap) {
    if (produced == bytes.size())
      bytes.resize(size_t(std::min<uint64_t>(wanted, std::max<uint64_t>(bytes.size() * 2, 4096))));
    return std::min<uint64_t>(bytes.size() - produced, cap);
  }
  char* next() { return bytes.data() + produced; }
  std::string take() {
    bytes.resize(size_t(produced));
    return std::move(bytes);
  }
};

}  // namespace

std::string unxz_prefix(std::string_view compressed, uint64_t wanted, const std::string& source,
                        const std::string& what) {
  lzma_stream z = LZMA_STREAM_INIT;
  // 128 MiB covers every preset's dictionary (9e: 64 MiB) and refuses a
  // header asking for more before it is allocated.
  if (lzma_stream_decoder(&z, uint64_t(128) << 20, LZMA_CONCATENATED) != LZMA_OK)
    throw_bad_input(source, "cannot start the xz decoder");
  GrowingOutput out(wanted, compressed.size());
  z.next_in = reinterpret_cast<const uint8_t*>(compressed.data());
  z.avail_in = compressed.size();
  while (out.produced < wanted) {
    const uint64_t room = out.room(std::numeric_limits<size_t>::max());
    z.next_out = reinterpret_cast<uint8_t*>(out.next());
    z.avail_out = size_t(room);
    // At the end of the input LZMA_FINISH lets a concatenated stream end there.
    const lzma_ret status = lzma_code(&z, z.avail_in == 0 ? LZMA_FINISH : LZMA_RUN);
    out.produced += room - z.avail_out;
    if (status == LZMA_STREAM_END) break;
    // The input ends mid-stream (liblzma says so after a call without progress): truncated.
    if (status == LZMA_BUF_ERROR && z.avail_in == 0) break;
    if (status != LZMA_OK) {
      lzma_end(&z);
      const char* why = status == LZMA_MEMLIMIT_ERROR ? "needs more than 128 MiB to decode"
                        : status == LZMA_FORMAT_ERROR ? "not an xz stream"
                        : status == LZMA_DATA_ERROR   ? "corrupt data"
                                                      : "unreadable";
      throw_bad_input(source, "corrupt " + what + " (xz: " + why + ")");
    }
  }
  lzma_end(&z);
  return out.take();
}

std::string bunzip2_prefix(std::string_view compressed, uint64_t wanted, const std::string& source,
                           const std::string& what) {
  bz_stream z{};
  if (BZ2_bzDecompressInit(&z, 0, 0) != BZ_OK) throw_bad_input(source, "cannot start the bzip2 decoder");
  GrowingOutput out(wanted, compressed.size());
  const char* in = compressed.data();
  uint64_t in_left = compressed.size();
  while (out.produced < wanted && in_left > 0) {
    const uint64_t chunk_in = std::min<uint64_t>(in_left, std::numeric_limits<unsigned>::max());
    const uint64_t room = out.room(std::numeric_limits<unsigned>::max());
    z.next_in = const_cast<char*>(in);
    z.avail_in = unsigned(chunk_in);
    z.next_out = out.next();
    z.avail_out = unsigned(room);
    const int status = BZ2_bzDecompress(&z);
    in += chunk_in - z.avail_in;
    in_left -= chunk_in - z.avail_in;
    out.produced += room - z.avail_out;
    if (status == BZ_STREAM_END) {
      // Another stream may follow (concatenated .bz2 files).
      BZ2_bzDecompressEnd(&z);
      if (in_left < 3 || std::string_view(in, 3) != "BZh") return out.take();
      z = bz_stream{};
      if (BZ2_bzDecompressInit(&z, 0, 0) != BZ_OK) throw_bad_input(source, "cannot start the bzip2 decoder");
      continue;
    }
    if (status != BZ_OK) {
      BZ2_bzDecompressEnd(&z);
      const char* why = status == BZ_DATA_ERROR_MAGIC ? "not a bzip2 stream"
                        : status == BZ_DATA_ERROR ? "corrupt data"
                        : status == BZ_MEM_ERROR  ? "out of memory"
                                                  : "unreadable";
      throw_bad_input(source, "corrupt " + what + " (bzip2: " + why + ")");
    }
    // No progress with input left and room to write: the stream is stuck.
    if (chunk_in == z.avail_in && room == z.avail_out) break;
  }
  BZ2_bzDecompressEnd(&z);
  return out.take();
}

std::string lz4_block(std::string_view compressed, uint64_t size, const std::string& source, const std::string& what) {
  constexpr uint64_t kMaxInt = uint64_t(std::numeric_limits<int>::max());
  if (size > uint64_t(LZ4_MAX_INPUT_SIZE) || compressed.size() > kMaxInt)
    throw_bad_input(source, what + " is larger than an LZ4 block can be");
  // LZ4 expands at most 255:1, so a block too small to hold `size` bytes is
  // refused before the output is allocated.
  if (size > uint64_t(compressed.size()) * 255 + 16)
    throw_bad_input(source, what + " holds " + std::to_string(compressed.size()) + " bytes, too few to decompress to " +
                                std::to_string(size));
  std::string out(size_t(size), '\0');
  const int n = LZ4_decompress_safe(compressed.data(), out.data(), int(compressed.size()), int(size));
  if (n < 0) throw_bad_input(source, "corrupt " + what + " (LZ4)");
  if (uint64_t(n) != size)
    throw_bad_input(source, what + " holds " + std::to_string(n) + " bytes, its header says " + std::to_string(size));
  return out;
}

std::string decode_base64(std::string_view text, const std::string& source, const MappedRegion* map) {
  static const auto table = [] {
    std::array<int8_t, 256> t;
    t.fill(-1);
    const char* alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    for (int i = 0; i < 64; ++i) t[uint8_t(alphabet[i])] = int8_t(i);
    return t;
  }();
  std::string out;
  out.reserve(text.size() / 4 * 3 + 3);
  uint32_t group = 0;
  int filled = 0;   // characters of the current 4-character group
  int padding = 0;  // '=' seen in the current group
  constexpr size_t kNoteEvery = size_t(16) << 20;
  for (size_t pos = 0; pos < text.size(); ++pos) {
    if (map && pos % kNoteEvery == kNoteEvery - 1) map->note_read(kNoteEvery);
    const char c = text[pos];
    if (c == ' ' || c == '\n' || c == '\r' || c == '\t') continue;
    if (c == '=') {
      if (filled + padding < 2) throw_bad_input(source, "invalid base64: '=' at offset " + std::to_string(pos));
      ++padding;
    } else {
      const int8_t v = table[uint8_t(c)];
      if (v < 0 || padding > 0)
        throw_bad_input(source, "invalid base64 character " + quote(std::string_view(&c, 1)) + " at offset " +
                                    std::to_string(pos));
      group = group << 6 | uint32_t(v);
      ++filled;
    }
    if (filled + padding == 4) {
      // filled characters carry 6 * filled bits: 2, 3 or 4 characters give 1, 2 or 3 bytes.
      group <<= 6 * padding;
      out += char(group >> 16);
      if (filled >= 3) out += char(group >> 8 & 0xff);
      if (filled == 4) out += char(group & 0xff);
      group = 0;
      filled = padding = 0;
    }
  }
  if (padding > 0 || filled == 1) throw_bad_input(source, "invalid base64: the text ends inside a group");
  if (filled > 1) {
    group <<= 6 * (4 - filled);
    out += char(group >> 16);
    if (filled == 3) out += char(group >> 8 & 0xff);
  }
  return out;
}

uint64_t inflate_stream(std::string_view compressed, uint64_t skip, uint64_t wanted, const std::string& source,
                        const std::string& what, const std::function<void(std::string_view)>& sink,
                        const MappedRegion* map) {
  z_stream z{};
  if (inflateInit2(&z, 15 + 32) != Z_OK) throw_bad_input(source, "cannot start zlib");
  struct End {
    z_stream* z;
    ~End() { inflateEnd(z); }
  } end{&z};
  constexpr uInt kChunk = uInt(4) << 20;
  std::string out(kChunk, '\0');
  const char* in = compressed.data();
  uint64_t in_left = compressed.size(), produced = 0;  // produced counts bytes after the skip
  while (produced < wanted) {
    const uInt chunk_in = uInt(std::min<uint64_t>(in_left, kChunk));
    z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in));
    z.avail_in = chunk_in;
    z.next_out = reinterpret_cast<Bytef*>(out.data());
    z.avail_out = kChunk;
    const int status = inflate(&z, Z_NO_FLUSH);
    const uInt used = chunk_in - z.avail_in;
    in += used;
    in_left -= used;
    if (map) map->note_read(used);
    // The decoded bytes of this call, less what remains of the skip, up to `wanted`.
    std::string_view got(out.data(), kChunk - z.avail_out);
    const uint64_t dropped = std::min<uint64_t>(skip, got.size());
    skip -= dropped;
    got.remove_prefix(size_t(dropped));
    got = got.substr(0, size_t(std::min<uint64_t>(got.size(), wanted - produced)));
    if (!got.empty()) sink(got);
    produced += got.size();
    if (status == Z_STREAM_END) {
      if (in_left >= 2 && uint8_t(in[0]) == 0x1f && uint8_t(in[1]) == 0x8b) {
        inflateReset(&z);
        continue;
      }
      break;
    }
    if (status == Z_BUF_ERROR && in_left == 0) break;
    if (status != Z_OK)
      throw_bad_input(source, "corrupt " + what + " (zlib: " + quote(z.msg ? z.msg : "error " + std::to_string(status)) + ")");
    if (in_left == 0 && z.avail_out != 0) break;
  }
  return produced;
}

}  // namespace lamina::detail
