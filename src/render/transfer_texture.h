// The transfer-function table (transfer/transfer_table.h) as a 1D RGBA32F
// texture: rgb colour and extinction tau, linearly filtered between entries;
// a table with jumps also as a 2D RGBA32F texture of its cells, read by the
// TABLE_JUMPS variant of shaders/transfer_lookup.glsl.
#pragma once

#include <glm/vec2.hpp>
#include <optional>
#include <string>
#include <vector>

#include "lamina/gl/context.h"
#include "lamina/gl/resources.h"
#include "lamina/transfer/transfer_table.h"

namespace lamina {

class TransferTexture {
 public:
  // Rebuilds the table and texture for `volume` when `tf` differs from the
  // last one or invalidate() was called since; returns whether it rebuilt.
  bool update(const TransferFunction& tf, const Volume& volume, const Capabilities& caps);
  // The volume changed: the next update rebuilds (range and d0 follow the volume).
  void invalidate() { built_for_.reset(); }
  bool ready() const { return built_for_.has_value(); }

  const TransferTable& table() const { return table_; }
  const TransferFunction& transfer_function() const { return *built_for_; }
  GLuint texture() const { return texture_.id(); }
  // Texture coordinate of a data value x: x * map.x + map.y, which puts
  // entry e (at value range.min + e * width / (size - 1)) at (e + 0.5) / size.
  glm::dvec2 coordinate_map() const;
  bool has_jumps() const { return table_.has_jumps(); }
  // The shader variant the table needs: TABLE_JUMPS where it has jumps.
  std::vector<std::string> shader_defines() const;
  // Binds the table to texture unit `unit` as u_transfer and, with jumps,
  // its cells to unit kCellsUnit as u_table_cells, for the current program `p`.
  void bind(const Program& p, int unit) const;
  static constexpr int kCellsUnit = 7;

 private:
  std::optional<TransferFunction> built_for_;
  TransferTable table_;
  Texture texture_;
  Texture cells_texture_;
};

}  // namespace lamina
