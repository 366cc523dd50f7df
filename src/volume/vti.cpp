// VTK XML ImageData (.vti), one piece: point or cell data, any compressor VTK writes.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <memory>
#include <tinyxml2.h>
#include <type_traits>
#include <vector>

#include "lamina/common/error.h"
#include "lamina/volume/reader_support.h"
#include "lamina/volume/readers.h"
#include "lamina/volume/voxel_cache.h"
#include "lamina/volume/vtk_arrays.h"

namespace lamina {

using namespace detail;

namespace {

enum class Compressor { none, zlib, lz4, lzma };

// The file-wide settings of the VTKFile element.
struct Layout {
  size_t header_size = 4;  // UInt32 or UInt64 block headers
  bool big_endian = false;
  Compressor compressor = Compressor::none;
};

// Reads one header integer at `offset` of `bytes`.
uint64_t header_word(std::string_view bytes, size_t offset, const Layout& layout) {
  uint8_t raw[8] = {};
  std::memcpy(raw, bytes.data() + offset, layout.header_size);
  if (layout.big_endian) std::reverse(raw, raw + layout.header_size);
  uint64_t v = 0;
  for (size_t i = 0; i < layout.header_size; ++i) v |= uint64_t(raw[i]) << (8 * i);
  return v;
}

// An array's bytes in binary form (header + data, raw or compressed blocks):
// gives exactly `need` bytes of data to `sink`, a block at a time, or throws.
// Compressed bytes read from `map` are counted against its release window.
void decode_blocks(std::string_view bytes, uint64_t need, const Layout& layout, const std::string& source,
                   const std::function<void(std::string_view)>& sink, const MappedRegion* map = nullptr) {
  const size_t h = layout.header_size;
  const auto too_short = [&](uint64_t wanted) {
    throw_bad_input(source, "DataArray holds " + std::to_string(bytes.size()) + " bytes, its header needs " +
                                std::to_string(wanted));
  };
  if (layout.compressor == Compressor::none) {
    if (bytes.size() < h) too_short(h);
    const uint64_t n = header_word(bytes, 0, layout);
    if (n != need)
      throw_bad_input(source, "DataArray header says " + std::to_string(n) + " bytes, the array needs " +
                                  std::to_string(need));
    if (bytes.size() - h < need) too_short(h + need);
    sink(bytes.substr(h, size_t(need)));
    return;
  }
  // Every vtk*DataCompressor: [nblocks, blocksize, lastblocksize, csize_0 .. csize_{n-1}], then the blocks.
  if (bytes.size() < 3 * h) too_short(3 * h);
  const uint64_t blocks = header_word(bytes, 0, layout);
  const uint64_t block_size = header_word(bytes, h, layout);
  const uint64_t last_size = header_word(bytes, 2 * h, layout);
  if (blocks > (bytes.size() - 3 * h) / h)
    throw_bad_input(source, "compressed DataArray header lists " + std::to_string(blocks) + " blocks, more than its " +
                                std::to_string(bytes.size()) + " bytes can hold");
  // The uncompressed total: (blocks - 1) full blocks and a last block (0: a full one).
  const uint64_t last = last_size == 0 ? block_size : last_size;
  if (blocks == 0 || last > block_size || (blocks - 1) > (need / std::max<uint64_t>(block_size, 1)) ||
      (blocks - 1) * block_size + last != need)
    throw_bad_input(source, "compressed DataArray header (" + std::to_string(blocks) + " blocks of " +
                                std::to_string(block_size) + ", last " + std::to_string(last_size) +
                                ") does not give the " + std::to_string(need) + " bytes the array needs");
  // Deflate expands at most about 1032:1 and LZ4 255:1, so blocks too small
  // to hold `need` bytes are refused before the output is allocated; xz
  // blocks grow the output only as they decode.
  uint64_t compressed_total = 0;
  for (uint64_t b = 0; b < blocks; ++b) compressed_total += std::min<uint64_t>(header_word(bytes, size_t((3 + b) * h), layout), bytes.size());
  const uint64_t ratio = layout.compressor == Compressor::zlib ? 1032 : 255;
  if (layout.compressor != Compressor::lzma && need / ratio > compressed_total + 64)
    throw_bad_input(source, "compressed DataArray holds " + std::to_string(compressed_total) +
                                " bytes, too few to decompress to " + std::to_string(need));
  const char* name = layout.compressor == Compressor::zlib ? "zlib" : layout.compressor == Compressor::lz4 ? "LZ4" : "xz";
  uint64_t in_offset = (3 + blocks) * h;
  for (uint64_t b = 0; b < blocks; ++b) {
    const uint64_t csize = header_word(bytes, size_t((3 + b) * h), layout);
    if (csize > bytes.size() - in_offset) too_short(in_offset + csize);
    const uint64_t size = b + 1 == blocks ? last : block_size;
    const std::string what = std::string(name) + " block " + std::to_string(b);
    const std::string_view in = bytes.substr(size_t(in_offset), size_t(csize));
    const std::string block = layout.compressor == Compressor::zlib ? inflate_prefix(in, size, source, what)
                              : layout.compressor == Compressor::lz4 ? lz4_block(in, size, source, what)
                                                                     : unxz_prefix(in, size, source, what);
    if (block.size() != size)
      throw_bad_input(source, what + " holds " + std::to_string(block.size()) + " bytes, its header says " +
                                  std::to_string(size));
    sink(block);
    if (map) map->note_read(csize);
    in_offset += csize;
  }
}

// decode_blocks into one string.
std::string decode_binary(std::string_view bytes, uint64_t need, const Layout& layout, const std::string& source) {
  std::string out;
  if (layout.compressor != Compressor::lzma) out.reserve(size_t(need));
  decode_blocks(bytes, need, layout, source, [&](std::string_view block) { out += block; });
  return out;
}

const tinyxml2::XMLElement* child(const tinyxml2::XMLElement* parent, const char* name, const std::string& source) {
  const tinyxml2::XMLElement* e = parent->FirstChildElement(name);
  if (!e) throw_bad_input(source, "no <" + std::string(name) + "> element");
  return e;
}

}  // namespace

VtiPiece detail::read_vti_piece(std::string_view bytes, const std::string& source, const ReadParams& params,
                                const MappedInput* input) {
  // Appended raw data is binary, which no XML parser accepts: parse the XML
  // up to <AppendedData>, and find the data after its '_' marker ourselves
  // (the XML alone is copied, never the data).
  std::string xml_text;
  std::string_view appended;
  bool appended_base64 = false;
  bool has_appended = false;
  if (const size_t tag = bytes.find("<AppendedData"); tag != std::string_view::npos) {
    const size_t tag_end = bytes.find('>', tag);
    if (tag_end == std::string_view::npos) throw_bad_input(source, "unterminated <AppendedData> tag");
    const std::string start_tag(bytes.substr(tag, tag_end + 1 - tag));
    tinyxml2::XMLDocument tag_doc;
    const std::string tag_xml = start_tag.ends_with("/>") ? start_tag : start_tag + "</AppendedData>";
    if (tag_doc.Parse(tag_xml.c_str(), tag_xml.size()) != tinyxml2::XML_SUCCESS)
      throw_bad_input(source, "malformed <AppendedData> tag");
    const char* encoding = tag_doc.RootElement()->Attribute("encoding");
    const std::string_view enc = encoding ? encoding : "";
    if (enc != "raw" && enc != "base64") throw_bad_input(source, "AppendedData encoding " + quote(enc) + " is not raw or base64");
    appended_base64 = enc == "base64";
    const size_t marker = bytes.find('_', tag_end);
    if (marker == std::string_view::npos) throw_bad_input(source, "AppendedData has no '_' marker");
    appended = bytes.substr(marker + 1);
    // The data ends before the closing tag (raw data could hold '<', so the last one).
    appended = appended_base64 ? appended.substr(0, appended.find('<'))
                               : appended.substr(0, appended.rfind("</AppendedData>"));
    has_appended = true;
    xml_text = std::string(bytes.substr(0, tag)) + "</VTKFile>";
  } else {
    xml_text = std::string(bytes);
  }

  tinyxml2::XMLDocument doc;
  if (doc.Parse(xml_text.c_str(), xml_text.size()) != tinyxml2::XML_SUCCESS)
    throw_bad_input(source, "malformed XML (" + quote(doc.ErrorName()) + " on line " + std::to_string(doc.ErrorLineNum()) + ")");
  const tinyxml2::XMLElement* root = doc.RootElement();
  if (!root || std::string_view(root->Name()) != "VTKFile") throw_bad_input(source, "no <VTKFile> root element");
  if (const char* type = root->Attribute("type"); !type || std::string_view(type) != "ImageData")
    throw_bad_input(source, "VTKFile type " + quote(type ? type : "") + " is not ImageData");

  Layout layout;
  const std::string_view byte_order = root->Attribute("byte_order") ? root->Attribute("byte_order") : "LittleEndian";
  if (byte_order != "LittleEndian" && byte_order != "BigEndian")
    throw_bad_input(source, "byte_order " + quote(byte_order) + " is not LittleEndian or BigEndian");
  layout.big_endian = byte_order == "BigEndian";
  const std::string_view header_type = root->Attribute("header_type") ? root->Attribute("header_type") : "UInt32";
  if (header_type != "UInt32" && header_type != "UInt64")
    throw_bad_input(source, "header_type " + quote(header_type) + " is not UInt32 or UInt64");
  layout.header_size = header_type == "UInt64" ? 8 : 4;
  const std::string_view compressor = root->Attribute("compressor") ? root->Attribute("compressor") : "";
  if (compressor == "vtkZLibDataCompressor") layout.compressor = Compressor::zlib;
  else if (compressor == "vtkLZ4DataCompressor") layout.compressor = Compressor::lz4;
  else if (compressor == "vtkLZMADataCompressor") layout.compressor = Compressor::lzma;
  else if (!compressor.empty())
    throw_bad_input(source, "compressor " + quote(compressor) +
                                " is not supported (vtkZLibDataCompressor, vtkLZ4DataCompressor or vtkLZMADataCompressor)");

  const tinyxml2::XMLElement* image = child(root, "ImageData", source);
  const Extent whole = parse_extent(image->Attribute("WholeExtent"), source, "WholeExtent");
  const Placement placement = parse_placement(image, source);

  const tinyxml2::XMLElement* piece = child(image, "Piece", source);
  if (piece->NextSiblingElement("Piece")) throw_bad_input(source, "more than one Piece is not supported");
  // The piece's extent is the data the file holds: all of WholeExtent for a
  // whole image, a part of it in a .pvti's piece file.
  const Extent extent = piece->Attribute("Extent") ? parse_extent(piece->Attribute("Extent"), source, "Piece Extent") : whole;
  for (int a = 0; a < 3; ++a)
    if (extent[2 * a] < whole[2 * a] || extent[2 * a + 1] > whole[2 * a + 1])
      throw_bad_input(source, "Piece Extent is not inside WholeExtent");

  std::vector<ArrayEntry> arrays;
  std::vector<const tinyxml2::XMLElement*> elements;
  list_arrays(piece, "PointData", "CellData", "DataArray", arrays, elements);
  const size_t chosen = choose_array(arrays, params, source);
  const tinyxml2::XMLElement* array = elements[chosen];
  const VolumeArray info = arrays[chosen].info;
  const bool cell = info.centering == "cell";
  const FileType type = vtk_xml_type(info.type, source);

  VtiPiece out;
  out.extent = extent;
  out.cell = cell;
  Volume& volume = out.volume;
  volume.source = source;
  check_geometry(source, sample_dims(extent, cell), placement.spacing, type.f64 ? VoxelType::f32 : type.type,
                 geometry_cap(params, input) / uint64_t(info.components));
  volume.dims = glm::ivec3(sample_dims(extent, cell));
  place(volume, placement, first_sample_index(extent, cell));
  for (const ArrayEntry& a : arrays) volume.arrays.push_back(a.info);
  volume.array = array_label(info, params.component);

  const size_t count = size_t(volume.voxel_count()) * size_t(info.components);
  const uint64_t need = uint64_t(count) * type.size();
  const std::string_view format = array->Attribute("format") ? array->Attribute("format") : "";
  const bool magnitude = info.components > 1 && params.component < 0;
  const uint64_t decoded = uint64_t(volume.voxel_count()) * (type.f64 || magnitude ? 4 : type.size());
  const std::string reader = "vti " + info.centering + " " + info.name + " " + std::to_string(params.component);
  if (format == "appended" && has_appended && !appended_base64) {
    const int64_t offset = array->Int64Attribute("offset", -1);
    if (offset < 0 || uint64_t(offset) > appended.size())
      throw_bad_input(source, "DataArray offset " + std::to_string(offset) + " is outside the " +
                                  std::to_string(appended.size()) + " bytes of AppendedData");
    const std::string_view start = appended.substr(size_t(offset));
    if (layout.compressor == Compressor::none) {
      // The header word and the length are checked before a byte of data is read.
      std::string_view data;
      decode_blocks(start, need, layout, source, [&](std::string_view d) { data = d; });
      store_file_voxels(volume, data, type, layout.big_endian, info.components, params.component, params, input, reader);
      return out;
    }
    if (input && wants_cache(decoded, params) &&
        read_through_cache(volume, input->path, reader, type, layout.big_endian, info.components, params.component,
                           params, [&](const ByteSink& sink) {
                             decode_blocks(start, need, layout, source, sink, input->map.get());
                           }))
      return out;
  }
  check_in_core(source, decoded, params);
  if (format == "appended" && has_appended && appended_base64 && layout.compressor == Compressor::none &&
      info.components == 1 && !type.f64 &&
      (type.size() == 1 || layout.big_endian == (std::endian::native == std::endian::big))) {
    // Base64 of voxels usable as they are (VTK's default appended encoding):
    // the volume keeps the decoded bytes themselves, the one copy of its
    // voxels, and the mapped text is dropped from memory as it is decoded.
    const int64_t offset = array->Int64Attribute("offset", -1);
    if (offset < 0 || uint64_t(offset) > appended.size())
      throw_bad_input(source, "DataArray offset " + std::to_string(offset) + " is outside the " +
                                  std::to_string(appended.size()) + " bytes of AppendedData");
    const auto bytes_decoded = std::make_shared<const std::string>(
        decode_base64(appended.substr(size_t(offset)), source, input && input->map ? input->map.get() : nullptr));
    if (input && input->map) input->map->release();
    std::string_view data;
    decode_blocks(*bytes_decoded, need, layout, source, [&](std::string_view d) { data = d; });
    volume.type = type.type;
    volume.voxels = VoxelBuffer::view(reinterpret_cast<const uint8_t*>(data.data()), data.size(), bytes_decoded);
    update_stored_range(volume);
    return out;
  }
  std::string data;
  bool big_endian = layout.big_endian;
  if (format == "ascii") {
    data = encode_ascii(array->GetText() ? array->GetText() : "", count, type, source);
    big_endian = std::endian::native == std::endian::big;
  } else if (format == "binary") {
    data = decode_binary(decode_base64(array->GetText() ? array->GetText() : "", source), need, layout, source);
  } else if (format == "appended") {
    if (!has_appended) throw_bad_input(source, "DataArray format is appended, but the file has no AppendedData");
    const int64_t offset = array->Int64Attribute("offset", -1);
    if (offset < 0 || uint64_t(offset) > appended.size())
      throw_bad_input(source, "DataArray offset " + std::to_string(offset) + " is outside the " +
                                  std::to_string(appended.size()) + " bytes of AppendedData");
    const std::string_view start = appended.substr(size_t(offset));
    data = appended_base64 ? decode_binary(decode_base64(start, source), need, layout, source)
                           : decode_binary(start, need, layout, source);
  } else {
    throw_bad_input(source, "DataArray format " + quote(format) + " is not ascii, binary or appended");
  }
  store_tuples(volume, data, type, big_endian, info.components, params.component);
  return out;
}

Volume read_vti_memory(std::string_view bytes, const std::string& source, const ReadParams& params) {
  return read_vti_piece(bytes, source, params).volume;
}

Volume read_vti(const std::string& path, const ReadParams& params) {
  const MappedInput input = map_input(path, params);
  return read_vti_piece(input.bytes(), path, params, &input).volume;
}

}  // namespace lamina
