// VTK's parallel ImageData (.pvti): the whole image's geometry and arrays,
// and the .vti piece files that hold its parts.
#include <algorithm>
#include <cstring>
#include <filesystem>
#include <glm/geometric.hpp>
#include <tinyxml2.h>

#include "lamina/common/error.h"
#include "lamina/volume/reader_support.h"
#include "lamina/volume/readers.h"
#include "lamina/volume/vtk_arrays.h"

namespace lamina {

using namespace detail;

namespace {

// Throws unless the boxes [lo, hi) cover [first, first + dims): checked on
// the grid of the boxes' own corners, so the cost follows the pieces, not the samples.
template <typename Overlap>
void check_coverage(const std::vector<Overlap>& boxes, const glm::ivec3& first, const glm::ivec3& dims,
                    const std::string& source) {
  std::vector<int> cuts[3];
  for (int a = 0; a < 3; ++a) {
    cuts[a] = {first[a], first[a] + dims[a]};
    for (const Overlap& b : boxes) {
      cuts[a].push_back(b.lo[a]);
      cuts[a].push_back(b.hi[a]);
    }
    std::sort(cuts[a].begin(), cuts[a].end());
    cuts[a].erase(std::unique(cuts[a].begin(), cuts[a].end()), cuts[a].end());
  }
  const size_t nx = cuts[0].size() - 1, ny = cuts[1].size() - 1, nz = cuts[2].size() - 1;
  if (double(nx) * double(ny) * double(nz) > double(1 << 26))
    throw_bad_input(source, "too many pieces (" + std::to_string(boxes.size()) + ") to place");
  std::vector<uint8_t> covered(nx * ny * nz, 0);
  const auto at = [&](int a, int v) { return size_t(std::lower_bound(cuts[a].begin(), cuts[a].end(), v) - cuts[a].begin()); };
  for (const Overlap& b : boxes)
    for (size_t k = at(2, b.lo.z); k < at(2, b.hi.z); ++k)
      for (size_t j = at(1, b.lo.y); j < at(1, b.hi.y); ++j)
        std::fill_n(covered.begin() + std::ptrdiff_t((k * ny + j) * nx + at(0, b.lo.x)), at(0, b.hi.x) - at(0, b.lo.x), 1);
  if (std::find(covered.begin(), covered.end(), 0) != covered.end())
    throw_bad_input(source, "the pieces do not cover the whole extent");
}

}  // namespace

PvtiLayout read_pvti_layout(std::string_view bytes, const std::string& source, const ReadParams& params) {
  tinyxml2::XMLDocument doc;
  const std::string text(bytes);
  if (doc.Parse(text.c_str(), text.size()) != tinyxml2::XML_SUCCESS)
    throw_bad_input(source, "malformed XML (" + quote(doc.ErrorName()) + " on line " + std::to_string(doc.ErrorLineNum()) + ")");
  const tinyxml2::XMLElement* root = doc.RootElement();
  if (!root || std::string_view(root->Name()) != "VTKFile") throw_bad_input(source, "no <VTKFile> root element");
  if (const char* type = root->Attribute("type"); !type || std::string_view(type) != "PImageData")
    throw_bad_input(source, "VTKFile type " + quote(type ? type : "") + " is not PImageData");
  const tinyxml2::XMLElement* image = root->FirstChildElement("PImageData");
  if (!image) throw_bad_input(source, "no <PImageData> element");

  PvtiLayout layout;
  layout.source = source;
  const Extent whole = parse_extent(image->Attribute("WholeExtent"), source, "WholeExtent");
  const Placement placement = parse_placement(image, source);
  layout.origin = placement.origin;
  layout.spacing = placement.spacing;
  layout.direction = placement.direction;
  layout.has_direction = image->Attribute("Direction") != nullptr;
  layout.whole_extent = whole;

  std::vector<ArrayEntry> arrays;
  std::vector<const tinyxml2::XMLElement*> elements;
  list_arrays(image, "PPointData", "PCellData", "PDataArray", arrays, elements);
  const size_t chosen = choose_array(arrays, params, source);
  const VolumeArray& info = arrays[chosen].info;
  const FileType type = vtk_xml_type(info.type, source);
  layout.cell = info.centering == "cell";
  for (const ArrayEntry& a : arrays) layout.arrays.push_back(a.info);
  layout.array = array_label(info, params.component);
  const glm::i64vec3 dims = sample_dims(whole, layout.cell);
  check_geometry(source, dims, placement.spacing, type.f64 ? VoxelType::f32 : type.type,
                 params.max_bytes / uint64_t(info.components));
  layout.dims = glm::ivec3(dims);

  const std::filesystem::path folder = std::filesystem::path(source).parent_path();
  for (const tinyxml2::XMLElement* e = image->FirstChildElement("Piece"); e; e = e->NextSiblingElement("Piece")) {
    PvtiPiece piece;
    piece.extent = parse_extent(e->Attribute("Extent"), source, "Piece Extent");
    for (int a = 0; a < 3; ++a)
      if (piece.extent[2 * a] < whole[2 * a] || piece.extent[2 * a + 1] > whole[2 * a + 1] ||
          piece.extent[2 * a + 1] < piece.extent[2 * a])
        throw_bad_input(source, "Piece Extent is empty or not inside WholeExtent");
    const char* file = e->Attribute("Source");
    if (!file || !*file) throw_bad_input(source, "a Piece has no Source file");
    const std::filesystem::path path(file);
    piece.path = (path.is_relative() ? folder / path : path).string();
    const glm::i64vec3 piece_dims = sample_dims(piece.extent, layout.cell);
    for (int a = 0; a < 3; ++a) piece.first[a] = int(piece.extent[2 * a] - whole[2 * a]);
    piece.dims = glm::ivec3(piece_dims);
    layout.pieces.push_back(piece);
  }
  if (layout.pieces.empty()) throw_bad_input(source, "no Piece element");
  return layout;
}

Volume read_pvti_region(const PvtiLayout& layout, const glm::ivec3& first, const glm::ivec3& dims,
                        const ReadParams& params, const PieceReader& read_piece) {
  const std::string& source = layout.source;
  for (int a = 0; a < 3; ++a)
    if (first[a] < 0 || dims[a] < 1 || int64_t(first[a]) + dims[a] > layout.dims[a])
      throw_bad_input(source, "the region asked for is not inside the volume's samples");
  if (!read_piece && !params.allow_data_files) throw_bad_input(source, "piece files are not read here");

  // The overlap of each piece with the region; together they must cover it.
  struct Overlap {
    const PvtiPiece* piece;
    glm::ivec3 lo, hi;  // in whole-volume samples, half-open
  };
  std::vector<Overlap> overlaps;
  for (const PvtiPiece& piece : layout.pieces) {
    Overlap o{&piece, glm::max(first, piece.first), glm::min(first + dims, piece.first + piece.dims)};
    if (o.hi.x <= o.lo.x || o.hi.y <= o.lo.y || o.hi.z <= o.lo.z) continue;
    overlaps.push_back(o);
  }
  check_coverage(overlaps, first, dims, source);
  const uint64_t region_count = uint64_t(dims.x) * uint64_t(dims.y) * uint64_t(dims.z);
  Volume volume;
  volume.source = source;
  volume.dims = dims;
  place(volume, Placement{layout.origin, layout.spacing, layout.direction},
        first_sample_index(layout.whole_extent, layout.cell) + glm::dvec3(first));
  volume.arrays = layout.arrays;
  volume.array = layout.array;

  // Every piece must read the array the .pvti chose, as the .pvti describes it.
  ReadParams piece_params = params;
  VolumeArray chosen;
  for (const VolumeArray& a : layout.arrays)
    if (array_label(a, params.component) == layout.array) chosen = a;
  piece_params.array = chosen.name;
  bool allocated = false;
  for (const Overlap& o : overlaps) {
    const PvtiPiece& piece = *o.piece;
    VtiPiece read;
    try {
      read = read_vti_piece(read_piece ? read_piece(piece.path) : read_file_bytes(piece.path), piece.path, piece_params);
    } catch (const Error& e) {
      throw_bad_input(source, std::string("in piece ") + e.what());
    }
    const Volume& part = read.volume;
    const std::string where = "piece " + quote(piece.path);
    // Without a Direction in the .pvti, the pieces' own is the image's.
    if (!layout.has_direction && !allocated)
      place(volume, Placement{layout.origin, layout.spacing, part.direction},
            first_sample_index(layout.whole_extent, layout.cell) + glm::dvec3(first));
    if (read.extent != piece.extent) throw_bad_input(source, where + " holds another Extent than the .pvti gives");
    if (read.cell != layout.cell) throw_bad_input(source, where + " holds its array as other data (point or cell)");
    for (const VolumeArray& a : part.arrays)
      if (a.name == chosen.name && a.centering == chosen.centering &&
          (a.type != chosen.type || a.components != chosen.components))
        throw_bad_input(source, where + " holds " + quote(a.name) + " as " + quote(a.type) + " with " +
                                    std::to_string(a.components) + " components, the .pvti says " + quote(chosen.type) +
                                    " with " + std::to_string(chosen.components));
    // Its geometry must be the whole's: the same axes, and its sample 0 where the whole puts it.
    const glm::dvec3 expected = layout.origin + volume.direction * (first_sample_index(piece.extent, layout.cell) *
                                                                    volume.spacing);
    const glm::dvec3 actual = volume_to_world(part, 0.5 * part.spacing);
    const double scale = glm::length(glm::dvec3(layout.dims) * volume.spacing) + glm::length(layout.origin);
    if (glm::length(part.spacing - volume.spacing) > 1e-9 * glm::length(volume.spacing) ||
        glm::length(actual - expected) > 1e-9 * scale)
      throw_bad_input(source, where + " has another Origin, Spacing or Direction than the .pvti");
    if (!allocated) {
      volume.type = part.type;
      volume.voxels.assign(size_t(region_count) * voxel_size(part.type), 0);
      allocated = true;
    } else if (part.type != volume.type) {
      throw_bad_input(source, where + " holds another type than the pieces before it");
    }
    for (const std::string& note : part.notes)
      if (std::find(volume.notes.begin(), volume.notes.end(), note) == volume.notes.end()) volume.notes.push_back(note);
    const size_t size = voxel_size(volume.type);
    const size_t row = size_t(o.hi.x - o.lo.x);
    for (int k = o.lo.z; k < o.hi.z; ++k)
      for (int j = o.lo.y; j < o.hi.y; ++j) {
        const size_t to = volume.index(o.lo.x - first.x, j - first.y, k - first.z);
        const size_t from = part.index(o.lo.x - piece.first.x, j - piece.first.y, k - piece.first.z);
        std::memcpy(volume.voxels.data() + to * size, part.voxels.data() + from * size, row * size);
      }
  }
  update_stored_range(volume);
  return volume;
}

Volume read_pvti(const std::string& path, const ReadParams& params) {
  const PvtiLayout layout = read_pvti_layout(read_file_bytes(path), path, params);
  return read_pvti_region(layout, glm::ivec3(0), layout.dims, params);
}

}  // namespace lamina
