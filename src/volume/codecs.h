// The codecs the readers decode with (zlib, gzip, xz, bzip2, LZ4, base64):
// each throws a bad-input error naming the file and the piece of it on
// corrupt data, and reports "decompressing" to the read progress.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>

#include "lamina/volume/mapped_file.h"

namespace lamina::detail {

// The first `wanted` bytes of a zlib or gzip stream (auto-detected;
// concatenated gzip members continue the stream). Returns fewer when the
// stream ends early, so the caller can report what the header promised.
// Throws on corrupt data, naming `what` ("gzip data", "zlib block 3").
std::string inflate_prefix(std::string_view compressed, uint64_t wanted, const std::string& source,
                           const std::string& what);

// Inflates `compressed` (zlib or gzip, as inflate_prefix) in pieces of a few
// MiB, drops the first `skip` bytes and gives the next `wanted` to `sink`;
// returns how many it gave (fewer when the stream ends early: the caller
// reports what the header promised). Compressed bytes read from `map`
// are counted against its release window.
uint64_t inflate_stream(std::string_view compressed, uint64_t skip, uint64_t wanted, const std::string& source,
                        const std::string& what, const std::function<void(std::string_view)>& sink,
                        const MappedRegion* map = nullptr);

// The same for an xz stream (what vtkLZMADataCompressor writes) and a bzip2
// stream (NRRD's bzip2 encoding; concatenated streams continue).
std::string unxz_prefix(std::string_view compressed, uint64_t wanted, const std::string& source,
                        const std::string& what);
std::string bunzip2_prefix(std::string_view compressed, uint64_t wanted, const std::string& source,
                           const std::string& what);
// One LZ4 block (vtkLZ4DataCompressor: raw blocks, no frame) that must
// decompress to exactly `size` bytes.
std::string lz4_block(std::string_view compressed, uint64_t size, const std::string& source, const std::string& what);

// Base64 with whitespace skipped; '=' padding may close any 4-character
// group, since VTK encodes an array's header and its data separately. Text
// read from `map` is counted against its release window.
std::string decode_base64(std::string_view text, const std::string& source, const MappedRegion* map = nullptr);

}  // namespace lamina::detail
