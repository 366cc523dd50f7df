// The transfer-function table (transfer/transfer_table.h) as a 1D RGBA32F
// texture: rgb colour and extinction tau, linearly filtered between entries.
#pragma once

#include <glm/vec2.hpp>
#include <optional>

#include "lamina/gl/context.h"
#include "lamina/gl/resources.h"
#include "lamina/transfer/transfer_table.h"

namespace lamina {

// True when the two functions give the same table for any volume.
bool same_transfer_function(const TransferFunction& a, const TransferFunction& b);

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

 private:
  std::optional<TransferFunction> built_for_;
  TransferTable table_;
  Texture texture_;
};

}  // namespace lamina
