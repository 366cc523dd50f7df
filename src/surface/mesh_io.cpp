#include "lamina/surface/mesh_io.h"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>
#include <sstream>

#include "lamina/common/error.h"

namespace lamina {

namespace {

// Every writer assumes a little-endian machine (PLY says so in its header;
// STL and glTF are little-endian by definition).
template <typename T>
void put(std::ostream& out, const T& value) {
  out.write(reinterpret_cast<const char*>(&value), sizeof(T));
}

void write_ply(std::ostream& out, const surface_mesh& mesh) {
  out << "ply\nformat binary_little_endian 1.0\ncomment lamina isosurface\n"
      << "element vertex " << mesh.positions.size() << "\n"
      << "property float x\nproperty float y\nproperty float z\n"
      << "property float nx\nproperty float ny\nproperty float nz\n"
      << "element face " << mesh.triangles.size() << "\n"
      << "property list uchar uint vertex_indices\nend_header\n";
  for (size_t v = 0; v < mesh.positions.size(); ++v) {
    put(out, mesh.positions[v]);
    put(out, mesh.normals[v]);
  }
  for (const auto& t : mesh.triangles) {
    put(out, uint8_t(3));
    put(out, t);
  }
}

void write_stl(std::ostream& out, const surface_mesh& mesh) {
  char header[80] = "lamina isosurface (binary STL)";
  out.write(header, sizeof header);
  put(out, uint32_t(mesh.triangles.size()));
  for (const auto& t : mesh.triangles) {
    const glm::vec3 a = mesh.positions[t[0]], b = mesh.positions[t[1]], c = mesh.positions[t[2]];
    const glm::vec3 n = glm::normalize(glm::cross(b - a, c - a));
    put(out, n);
    put(out, a);
    put(out, b);
    put(out, c);
    put(out, uint16_t(0));
  }
}

void write_obj(std::ostream& out, const surface_mesh& mesh) {
  out << "# lamina isosurface\n";
  char line[96];
  for (const glm::vec3& p : mesh.positions) {
    std::snprintf(line, sizeof line, "v %.9g %.9g %.9g\n", p.x, p.y, p.z);
    out << line;
  }
  for (const glm::vec3& n : mesh.normals) {
    std::snprintf(line, sizeof line, "vn %.9g %.9g %.9g\n", n.x, n.y, n.z);
    out << line;
  }
  for (const auto& t : mesh.triangles) {
    std::snprintf(line, sizeof line, "f %u//%u %u//%u %u//%u\n", t[0] + 1, t[0] + 1, t[1] + 1, t[1] + 1, t[2] + 1,
                  t[2] + 1);
    out << line;
  }
}

// glTF 2.0 binary: a JSON chunk, then one buffer of positions, normals and
// 32-bit indices (one mesh, one triangle primitive).
void write_glb(std::ostream& out, const surface_mesh& mesh) {
  const size_t vertex_bytes = mesh.positions.size() * sizeof(glm::vec3);
  const size_t index_bytes = mesh.triangles.size() * 3 * sizeof(uint32_t);
  glm::vec3 lo(0.0f), hi(0.0f);
  if (!mesh.positions.empty()) {
    lo = hi = mesh.positions[0];
    for (const glm::vec3& p : mesh.positions) {
      lo = glm::min(lo, p);
      hi = glm::max(hi, p);
    }
  }
  using nlohmann::json;
  json gltf = {
      {"asset", {{"version", "2.0"}, {"generator", "lamina"}}},
      {"scene", 0},
      {"scenes", json::array({{{"nodes", {0}}}})},
      {"nodes", json::array({{{"mesh", 0}}})},
      {"meshes", json::array({{{"primitives", json::array({{{"attributes", {{"POSITION", 0}, {"NORMAL", 1}}},
                                                              {"indices", 2},
                                                              {"mode", 4}}})}}})},
      {"buffers", json::array({{{"byteLength", 2 * vertex_bytes + index_bytes}}})},
      {"bufferViews", json::array({{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", vertex_bytes}, {"target", 34962}},
                                   {{"buffer", 0}, {"byteOffset", vertex_bytes}, {"byteLength", vertex_bytes},
                                    {"target", 34962}},
                                   {{"buffer", 0}, {"byteOffset", 2 * vertex_bytes}, {"byteLength", index_bytes},
                                    {"target", 34963}}})},
      {"accessors", json::array({{{"bufferView", 0}, {"componentType", 5126}, {"count", mesh.positions.size()},
                                  {"type", "VEC3"}, {"min", {lo.x, lo.y, lo.z}}, {"max", {hi.x, hi.y, hi.z}}},
                                 {{"bufferView", 1}, {"componentType", 5126}, {"count", mesh.normals.size()},
                                  {"type", "VEC3"}},
                                 {{"bufferView", 2}, {"componentType", 5125}, {"count", mesh.triangles.size() * 3},
                                  {"type", "SCALAR"}}})},
  };
  std::string text = gltf.dump();
  text.resize((text.size() + 3) / 4 * 4, ' ');  // chunks are 4-byte aligned
  const uint32_t bin_length = uint32_t(2 * vertex_bytes + index_bytes);
  put(out, uint32_t(0x46546C67));  // "glTF"
  put(out, uint32_t(2));
  put(out, uint32_t(12 + 8 + text.size() + 8 + bin_length));
  put(out, uint32_t(text.size()));
  put(out, uint32_t(0x4E4F534A));  // "JSON"
  out.write(text.data(), std::streamsize(text.size()));
  put(out, bin_length);
  put(out, uint32_t(0x004E4942));  // "BIN\0"
  out.write(reinterpret_cast<const char*>(mesh.positions.data()), std::streamsize(vertex_bytes));
  out.write(reinterpret_cast<const char*>(mesh.normals.data()), std::streamsize(vertex_bytes));
  out.write(reinterpret_cast<const char*>(mesh.triangles.data()), std::streamsize(index_bytes));
}

}  // namespace

mesh_format mesh_format_of(const std::string& path, const std::string& flag) {
  const size_t dot = path.rfind('.');
  std::string ext = dot == std::string::npos ? "" : path.substr(dot + 1);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  if (ext == "ply") return mesh_format::ply;
  if (ext == "stl") return mesh_format::stl;
  if (ext == "obj") return mesh_format::obj;
  if (ext == "glb") return mesh_format::glb;
  throw_usage(flag, "'" + path + "': unknown mesh format (use .ply, .stl, .obj or .glb)");
}

void write_mesh(const std::string& path, const surface_mesh& mesh) {
  const mesh_format format = mesh_format_of(path);
  std::ofstream out(path, std::ios::binary);
  if (!out) throw_bad_input(path, std::string("cannot write the mesh: ") + std::strerror(errno));
  switch (format) {
    case mesh_format::ply: write_ply(out, mesh); break;
    case mesh_format::stl: write_stl(out, mesh); break;
    case mesh_format::obj: write_obj(out, mesh); break;
    case mesh_format::glb: write_glb(out, mesh); break;
  }
  out.close();
  if (!out) throw_bad_input(path, "writing the mesh failed (disk full?)");
}

}  // namespace lamina
