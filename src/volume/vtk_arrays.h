// What the VTK readers (.vti, .pvti, legacy .vtk) share: choosing the data
// array to read and placing a point or cell sample grid.
#pragma once

#include <array>
#include <cstdint>
#include <glm/ext/vector_int3_sized.hpp>
#include <glm/mat3x3.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "lamina/volume/reader_support.h"
#include "lamina/volume/readers.h"

namespace tinyxml2 {
class XMLElement;
}

namespace lamina::detail {

// A DataArray's type attribute ("Float32", ...) as a file type.
FileType vtk_xml_type(std::string_view name, const std::string& source);

// One array as the file lists it, and where its description sits.
struct ArrayEntry {
  VolumeArray info;
  bool scalars = false;  // named by its group's Scalars attribute (the active scalars)
  size_t index = 0;      // position among the file's arrays (point data first)
};

// The array `params.array` names (point data before cell data), else the
// active scalars, else the first one-component array, else the first array;
// throws naming `source` when there is none or the name or component is not
// there. Returns the index into `arrays`.
size_t choose_array(const std::vector<ArrayEntry>& arrays, const ReadParams& params, const std::string& source);
// "name", "name (component 1)" or "name (magnitude)": what Volume::array says.
std::string array_label(const VolumeArray& array, int component);

// An extent (i0 i1 j0 j1 k0 k1 of points) and the samples it holds: a sample
// per point, or per cell (a cell at its centre; an axis of one point holds one
// cell-less layer, which stays one sample at the point).
using Extent = std::array<int64_t, 6>;
glm::i64vec3 sample_dims(const Extent& extent, bool cell);
// The index, in the file's point-index space, of sample (0, 0, 0).
glm::dvec3 first_sample_index(const Extent& extent, bool cell);

// Whitespace-separated numbers of an XML attribute or element; exactly
// `expected` of them unless it is 0. `what` names them in messages.
std::vector<double> parse_numbers(const char* text, size_t expected, const std::string& source, const char* what);

// Six integers (WholeExtent, Extent); throws unless they are.
Extent parse_extent(const char* text, const std::string& source, const char* what);

// An ImageData's (or PImageData's) Origin, Spacing and Direction.
struct Placement {
  glm::dvec3 origin{0.0};
  glm::dvec3 spacing{1.0};
  glm::dmat3 direction{1.0};  // columns: the i, j, k axes
};
Placement parse_placement(const tinyxml2::XMLElement* image, const std::string& source);
// Sets the volume's axes and box: VTK places point index p at
// Origin + Direction (p * Spacing), and sample 0 at `first_index`.
void place(Volume& volume, const Placement& placement, const glm::dvec3& first_index);

// The `array_name` children (DataArray, PDataArray) of the `point_name` and
// `cell_name` children of `parent`, point data first, and their elements.
void list_arrays(const tinyxml2::XMLElement* parent, const char* point_name, const char* cell_name,
                 const char* array_name, std::vector<ArrayEntry>& arrays,
                 std::vector<const tinyxml2::XMLElement*>& elements);

// A .vti file read, with what a .pvti needs to place it among its pieces:
// the piece's extent and whether its samples are cells.
struct VtiPiece {
  Volume volume;
  Extent extent{};
  bool cell = false;
};
// `input`: the file `bytes` maps, for a path reader (its appended raw data may
// be viewed or cached, volume/reader_support.h).
VtiPiece read_vti_piece(std::string_view bytes, const std::string& source, const ReadParams& params,
                        const MappedInput* input = nullptr);

}  // namespace lamina::detail
