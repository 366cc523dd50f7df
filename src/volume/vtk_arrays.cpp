#include "lamina/volume/vtk_arrays.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <type_traits>
#include <tinyxml2.h>

#include "lamina/common/error.h"
#include "lamina/volume/reader_support.h"

namespace lamina::detail {

FileType vtk_xml_type(std::string_view name, const std::string& source) {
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

size_t choose_array(const std::vector<ArrayEntry>& arrays, const ReadParams& params, const std::string& source) {
  if (arrays.empty()) throw_bad_input(source, "no data array in PointData or CellData");
  std::optional<size_t> chosen;
  if (!params.array.empty()) {
    for (size_t n = 0; n < arrays.size() && !chosen; ++n)
      if (arrays[n].info.name == params.array) chosen = n;
    if (!chosen) {
      std::string names;
      for (const ArrayEntry& a : arrays) names += (names.empty() ? "" : ", ") + quote(a.info.name, 30);
      throw_bad_input(source, "no array named " + quote(params.array) + " (the file holds " + names + ")");
    }
  } else {
    // Point data before cell data, as ParaView colours by point scalars
    // first; never the ghost-cell flags a parallel writer adds.
    const auto candidate = [&](size_t n, const char* centering) {
      return arrays[n].info.centering == centering && arrays[n].info.name != "vtkGhostType";
    };
    for (const char* centering : {"point", "cell"}) {
      for (size_t n = 0; n < arrays.size() && !chosen; ++n)
        if (candidate(n, centering) && arrays[n].scalars) chosen = n;
      for (size_t n = 0; n < arrays.size() && !chosen; ++n)
        if (candidate(n, centering) && arrays[n].info.components == 1) chosen = n;
    }
    for (size_t n = 0; n < arrays.size() && !chosen; ++n)
      if (arrays[n].info.name != "vtkGhostType") chosen = n;
    if (!chosen) chosen = 0;
  }
  const VolumeArray& array = arrays[*chosen].info;
  if (array.components < 1) throw_bad_input(source, "array " + quote(array.name) + " has no components");
  if (params.component >= array.components)
    throw_bad_input(source, "array " + quote(array.name) + " has " + std::to_string(array.components) +
                                " component" + (array.components == 1 ? "" : "s") + ", no component " +
                                std::to_string(params.component));
  return *chosen;
}

std::string array_label(const VolumeArray& array, int component) {
  if (array.components == 1) return array.name;
  return array.name + (component < 0 ? " (magnitude)" : " (component " + std::to_string(component) + ")");
}

std::vector<double> parse_numbers(const char* text, size_t expected, const std::string& source, const char* what) {
  return parse_numbers(std::string_view(text ? text : ""), expected, source, what);
}

Extent parse_extent(const char* text, const std::string& source, const char* what) {
  const std::vector<double> values = parse_numbers(text, 6, source, what);
  Extent extent{};
  for (int n = 0; n < 6; ++n) {
    if (std::abs(values[n]) > 1e15 || values[n] != std::floor(values[n]))
      throw_bad_input(source, std::string(what) + " must hold integers");
    extent[n] = int64_t(values[n]);
  }
  return extent;
}

Placement parse_placement(const tinyxml2::XMLElement* image, const std::string& source) {
  Placement p;
  if (image->Attribute("Spacing")) {
    const std::vector<double> s = parse_numbers(image->Attribute("Spacing"), 3, source, "Spacing");
    p.spacing = {s[0], s[1], s[2]};
  }
  if (image->Attribute("Origin")) {
    const std::vector<double> o = parse_numbers(image->Attribute("Origin"), 3, source, "Origin");
    p.origin = {o[0], o[1], o[2]};
  }
  // Direction is row-major: element (r, c) at 3 r + c; its columns are the axes.
  if (image->Attribute("Direction")) {
    const std::vector<double> d = parse_numbers(image->Attribute("Direction"), 9, source, "Direction");
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) p.direction[c][r] = d[3 * r + c];
  }
  return p;
}

void place(Volume& volume, const Placement& placement, const glm::dvec3& first_index) {
  const glm::dmat3& d = placement.direction;
  set_axes(volume, glm::dmat3(d[0] * placement.spacing.x, d[1] * placement.spacing.y, d[2] * placement.spacing.z));
  set_first_sample(volume, placement.origin + volume.direction * (first_index * volume.spacing));
}

void list_arrays(const tinyxml2::XMLElement* parent, const char* point_name, const char* cell_name,
                 const char* array_name, std::vector<ArrayEntry>& arrays,
                 std::vector<const tinyxml2::XMLElement*>& elements) {
  for (const char* group_name : {point_name, cell_name}) {
    const tinyxml2::XMLElement* group = parent->FirstChildElement(group_name);
    if (!group) continue;
    const char* scalars = group->Attribute("Scalars");
    for (const tinyxml2::XMLElement* e = group->FirstChildElement(array_name); e; e = e->NextSiblingElement(array_name)) {
      ArrayEntry entry;
      entry.info.name = e->Attribute("Name") ? e->Attribute("Name") : "";
      entry.info.centering = group_name == point_name ? "point" : "cell";
      entry.info.type = e->Attribute("type") ? e->Attribute("type") : "";
      entry.info.components = e->IntAttribute("NumberOfComponents", 1);
      entry.scalars = scalars && entry.info.name == scalars;
      entry.index = arrays.size();
      arrays.push_back(entry);
      elements.push_back(e);
    }
  }
}

glm::i64vec3 sample_dims(const Extent& extent, bool cell) {
  glm::i64vec3 dims(0);
  for (int a = 0; a < 3; ++a) {
    const int64_t points = extent[2 * a + 1] - extent[2 * a] + 1;
    dims[a] = cell && points > 1 ? points - 1 : points;
  }
  return dims;
}

glm::dvec3 first_sample_index(const Extent& extent, bool cell) {
  glm::dvec3 index(0.0);
  for (int a = 0; a < 3; ++a)
    index[a] = double(extent[2 * a]) + (cell && extent[2 * a + 1] > extent[2 * a] ? 0.5 : 0.0);
  return index;
}

}  // namespace lamina::detail
