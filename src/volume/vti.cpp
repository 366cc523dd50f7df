// VTK XML ImageData (.vti), one piece, point data.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <tinyxml2.h>
#include <type_traits>
#include <vector>

#include "common/error.h"
#include "volume/reader_support.h"
#include "volume/readers.h"

namespace lamina {

using namespace detail;

namespace {

FileType vtk_type(std::string_view name, const std::string& source) {
  if (name == "Int8") return {VoxelType::i8};
  if (name == "UInt8") return {VoxelType::u8};
  if (name == "Int16") return {VoxelType::i16};
  if (name == "UInt16") return {VoxelType::u16};
  if (name == "Int32") return {VoxelType::i32};
  if (name == "UInt32") return {VoxelType::u32};
  if (name == "Float32") return {VoxelType::f32};
  if (name == "Float64") return {VoxelType::f32, true};
  throw_bad_input(source, "unsupported DataArray type " + quote(name));
}

std::vector<double> parse_numbers(const char* text, size_t expected, const std::string& source, const char* what) {
  std::vector<double> values;
  std::string_view rest = text ? text : "";
  while (true) {
    const size_t start = rest.find_first_not_of(" \t\r\n");
    if (start == std::string_view::npos) break;
    size_t end = rest.find_first_of(" \t\r\n", start);
    if (end == std::string_view::npos) end = rest.size();
    const std::optional<double> v = parse_double(rest.substr(start, end - start));
    if (!v) throw_bad_input(source, std::string(what) + ": bad number " + quote(rest.substr(start, end - start)));
    if (values.size() == expected && expected != 0) throw_bad_input(source, std::string(what) + ": too many values");
    values.push_back(*v);
    rest = rest.substr(end);
  }
  if (expected != 0 && values.size() != expected)
    throw_bad_input(source, std::string(what) + ": expected " + std::to_string(expected) + " values, got " +
                                std::to_string(values.size()));
  return values;
}

// The file-wide settings of the VTKFile element.
struct Layout {
  size_t header_size = 4;  // UInt32 or UInt64 block headers
  bool big_endian = false;
  bool compressed = false;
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

// An array's bytes in binary form (header + data, raw or zlib blocks):
// returns exactly `need` bytes of data or throws.
std::string decode_binary(std::string_view bytes, uint64_t need, const Layout& layout, const std::string& source) {
  const size_t h = layout.header_size;
  const auto too_short = [&](uint64_t wanted) {
    throw_bad_input(source, "DataArray holds " + std::to_string(bytes.size()) + " bytes, its header needs " +
                                std::to_string(wanted));
  };
  if (!layout.compressed) {
    if (bytes.size() < h) too_short(h);
    const uint64_t n = header_word(bytes, 0, layout);
    if (n != need)
      throw_bad_input(source, "DataArray header says " + std::to_string(n) + " bytes, WholeExtent needs " +
                                  std::to_string(need));
    if (bytes.size() - h < need) too_short(h + need);
    return std::string(bytes.substr(h, size_t(need)));
  }
  // vtkZLibDataCompressor: [nblocks, blocksize, lastblocksize, csize_0 .. csize_{n-1}], then the blocks.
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
                                ") does not give the " + std::to_string(need) + " bytes WholeExtent needs");
  // Deflate expands at most about 1032:1, so blocks too small to hold `need`
  // bytes are refused before the output is allocated.
  uint64_t compressed_total = 0;
  for (uint64_t b = 0; b < blocks; ++b) compressed_total += std::min<uint64_t>(header_word(bytes, size_t((3 + b) * h), layout), bytes.size());
  if (need / 1032 > compressed_total + 64)
    throw_bad_input(source, "compressed DataArray holds " + std::to_string(compressed_total) +
                                " bytes, too few to inflate to " + std::to_string(need));
  std::string out(size_t(need), '\0');
  uint64_t in_offset = (3 + blocks) * h;
  for (uint64_t b = 0; b < blocks; ++b) {
    const uint64_t csize = header_word(bytes, size_t((3 + b) * h), layout);
    if (csize > bytes.size() - in_offset) too_short(in_offset + csize);
    const uint64_t size = b + 1 == blocks ? last : block_size;
    const std::string block = inflate_prefix(bytes.substr(size_t(in_offset), size_t(csize)), size, source,
                                             "zlib block " + std::to_string(b));
    if (block.size() != size)
      throw_bad_input(source, "zlib block " + std::to_string(b) + " holds " + std::to_string(block.size()) +
                                  " bytes, its header says " + std::to_string(size));
    std::memcpy(out.data() + b * block_size, block.data(), block.size());
    in_offset += csize;
  }
  return out;
}

// Ascii values written as the file's type, in native byte order.
std::string encode_ascii(const char* text, size_t count, FileType type, const std::string& source) {
  const std::vector<double> values = parse_numbers(text, count, source, "ascii DataArray");
  std::string out(count * type.size(), '\0');
  for (size_t i = 0; i < count; ++i) {
    const double v = values[i];
    const auto put = [&](auto x, double lo, double hi) {
      if (!(v >= lo && v <= hi) || (std::is_integral_v<decltype(x)> && v != std::floor(v)))
        throw_bad_input(source, "ascii value " + std::to_string(v) + " does not fit " + std::string(to_string(type.type)));
      x = decltype(x)(v);
      std::memcpy(out.data() + i * sizeof(x), &x, sizeof(x));
    };
    switch (type.f64 ? VoxelType::f32 : type.type) {
      case VoxelType::u8: put(uint8_t(), 0, 255); break;
      case VoxelType::i8: put(int8_t(), -128, 127); break;
      case VoxelType::u16: put(uint16_t(), 0, 65535); break;
      case VoxelType::i16: put(int16_t(), -32768, 32767); break;
      case VoxelType::u32: put(uint32_t(), 0, 4294967295.0); break;
      case VoxelType::i32: put(int32_t(), -2147483648.0, 2147483647.0); break;
      case VoxelType::f32:
        // Non-finite values pass here and are rejected by the NaN policy when stored.
        if (type.f64) {
          std::memcpy(out.data() + i * 8, &v, 8);
        } else {
          if (std::isfinite(v) && std::abs(v) > double(std::numeric_limits<float>::max()))
            throw_bad_input(source, "ascii value " + std::to_string(v) + " does not fit f32");
          const float f = float(v);
          std::memcpy(out.data() + i * 4, &f, 4);
        }
        break;
    }
  }
  return out;
}

const tinyxml2::XMLElement* child(const tinyxml2::XMLElement* parent, const char* name, const std::string& source) {
  const tinyxml2::XMLElement* e = parent->FirstChildElement(name);
  if (!e) throw_bad_input(source, "no <" + std::string(name) + "> element");
  return e;
}

}  // namespace

Volume read_vti_memory(std::string_view bytes, const std::string& source, const ReadParams& params) {
  // Appended raw data is binary, which no XML parser accepts: parse the XML
  // up to <AppendedData>, and find the data after its '_' marker ourselves.
  std::string xml_text(bytes);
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
  if (!compressor.empty() && compressor != "vtkZLibDataCompressor")
    throw_bad_input(source, "compressor " + quote(compressor) + " is not supported (only vtkZLibDataCompressor)");
  layout.compressed = !compressor.empty();

  const tinyxml2::XMLElement* image = child(root, "ImageData", source);
  const std::vector<double> extent = parse_numbers(image->Attribute("WholeExtent"), 6, source, "WholeExtent");
  glm::i64vec3 dims(0);
  for (int a = 0; a < 3; ++a) {
    if (std::abs(extent[2 * a]) > 1e15 || std::abs(extent[2 * a + 1]) > 1e15 || extent[2 * a] != std::floor(extent[2 * a]) ||
        extent[2 * a + 1] != std::floor(extent[2 * a + 1]))
      throw_bad_input(source, "WholeExtent must hold integers");
    dims[a] = int64_t(extent[2 * a + 1]) - int64_t(extent[2 * a]) + 1;
  }
  glm::dvec3 spacing(1.0), origin(0.0);
  if (image->Attribute("Spacing")) {
    const std::vector<double> s = parse_numbers(image->Attribute("Spacing"), 3, source, "Spacing");
    spacing = {s[0], s[1], s[2]};
  }
  if (image->Attribute("Origin")) {
    const std::vector<double> o = parse_numbers(image->Attribute("Origin"), 3, source, "Origin");
    origin = {o[0], o[1], o[2]};
  }
  // Direction is row-major: element (r, c) at 3 r + c; its columns are the axes.
  glm::dmat3 direction(1.0);
  if (image->Attribute("Direction")) {
    const std::vector<double> d = parse_numbers(image->Attribute("Direction"), 9, source, "Direction");
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) direction[c][r] = d[3 * r + c];
  }

  const tinyxml2::XMLElement* piece = child(image, "Piece", source);
  if (piece->NextSiblingElement("Piece")) throw_bad_input(source, "more than one Piece is not supported");
  if (const char* piece_extent = piece->Attribute("Extent")) {
    if (parse_numbers(piece_extent, 6, source, "Piece Extent") != extent)
      throw_bad_input(source, "Piece Extent differs from WholeExtent (partial pieces are not supported)");
  }
  const tinyxml2::XMLElement* point_data = piece->FirstChildElement("PointData");
  if (!point_data || !point_data->FirstChildElement("DataArray")) throw_bad_input(source, "no PointData DataArray");
  // The array named by the Scalars attribute, else the first one-component array.
  const tinyxml2::XMLElement* array = nullptr;
  const char* scalars = point_data->Attribute("Scalars");
  for (const tinyxml2::XMLElement* e = point_data->FirstChildElement("DataArray"); e && !array;
       e = e->NextSiblingElement("DataArray")) {
    const char* name = e->Attribute("Name");
    if (scalars ? (name && std::string_view(name) == scalars) : e->IntAttribute("NumberOfComponents", 1) == 1) array = e;
  }
  if (!array) throw_bad_input(source, scalars ? "no DataArray named " + quote(scalars) : "no one-component DataArray");
  if (const int components = array->IntAttribute("NumberOfComponents", 1); components != 1)
    throw_bad_input(source, "DataArray has " + std::to_string(components) + " components; lamina needs 1");
  const FileType type = vtk_type(array->Attribute("type") ? array->Attribute("type") : "", source);

  Volume volume;
  volume.source = source;
  check_geometry(source, dims, spacing, type.f64 ? VoxelType::f32 : type.type, params.max_bytes);
  volume.dims = glm::ivec3(dims);
  set_axes(volume, glm::dmat3(direction[0] * spacing.x, direction[1] * spacing.y, direction[2] * spacing.z));
  // VTK places point (i, j, k) of the extent at Origin + D (ijk * Spacing), so
  // sample 0 sits at the extent's first index.
  const glm::dvec3 first_index(extent[0], extent[2], extent[4]);
  set_first_sample(volume, origin + volume.direction * (first_index * volume.spacing));

  const size_t count = size_t(volume.voxel_count());
  const uint64_t need = uint64_t(count) * type.size();
  const std::string_view format = array->Attribute("format") ? array->Attribute("format") : "";
  std::string data;
  bool big_endian = layout.big_endian;
  if (format == "ascii") {
    data = encode_ascii(array->GetText(), count, type, source);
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
  store_voxels(volume, data, type, big_endian);
  return volume;
}

Volume read_vti(const std::string& path) { return read_vti_memory(read_file_bytes(path), path); }

}  // namespace lamina
