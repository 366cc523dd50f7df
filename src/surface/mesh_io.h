// Mesh files: binary PLY, binary STL, Wavefront OBJ and glTF 2.0 binary (.glb),
// chosen by the file's extension. Normals go where the format has them
// (PLY, OBJ and glTF per vertex; STL per facet, from the triangle).
#pragma once

#include <string>

#include "lamina/surface/isosurface.h"

namespace lamina {

enum class mesh_format { ply, stl, obj, glb };

// The format of `path`'s extension (case-insensitive); throws a usage error
// naming `flag` for any other extension.
mesh_format mesh_format_of(const std::string& path, const std::string& flag = "--out");

// Writes `mesh` to `path`; throws a bad-input error naming the file when it
// cannot be written.
void write_mesh(const std::string& path, const surface_mesh& mesh);

}  // namespace lamina
