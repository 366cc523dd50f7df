#include "lamina/render/transfer_texture.h"

#include <algorithm>
#include <string>

#include "lamina/common/error.h"
#include "lamina/render/uniforms.h"

namespace lamina {

namespace {

// One column per cell: its jump, then its four values (shaders/transfer_lookup.glsl).
void upload_cells(Texture& texture, const std::vector<TableCell>& cells) {
  const size_t n = cells.size();
  std::vector<glm::vec4> texels(5 * n);
  for (size_t e = 0; e < n; e++) {
    texels[e] = glm::vec4(cells[e].jump, 0.0f, 0.0f, 0.0f);
    texels[n + e] = cells[e].start;
    texels[2 * n + e] = cells[e].before;
    texels[3 * n + e] = cells[e].after;
    texels[4 * n + e] = cells[e].end;
  }
  if (!texture) texture = create_texture();
  glBindTexture(GL_TEXTURE_2D, texture.id());
  set_texture_sampling(GL_TEXTURE_2D, GL_NEAREST);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, int(n), 5, 0, GL_RGBA, GL_FLOAT, texels.data());
  glBindTexture(GL_TEXTURE_2D, 0);
}

}  // namespace

bool TransferTexture::update(const TransferFunction& tf, const Volume& volume, const Capabilities& caps) {
  if (built_for_ && same_transfer_function(*built_for_, tf)) return false;
  TransferTable table = make_transfer_table(tf, volume);
  if (table.size() < 1) throw_bad_input(tf.name.empty() ? "transfer function" : tf.name, "gives an empty table");
  if (table.size() > caps.max_texture_size)
    throw_gl("transfer function", "table of " + std::to_string(table.size()) +
                                      " entries exceeds the GL texture limit of " +
                                      std::to_string(caps.max_texture_size));
  if (!texture_) texture_ = create_texture();
  glBindTexture(GL_TEXTURE_1D, texture_.id());
  // A categorical table holds one entry per label value: read exactly, never blended.
  set_texture_sampling(GL_TEXTURE_1D, tf.categorical ? GL_NEAREST : GL_LINEAR);
  glTexImage1D(GL_TEXTURE_1D, 0, GL_RGBA32F, table.size(), 0, GL_RGBA, GL_FLOAT, table.entries.data());
  glBindTexture(GL_TEXTURE_1D, 0);
  if (table.has_jumps()) upload_cells(cells_texture_, table.cells);
  check_gl("uploading the transfer-function table");
  table_ = std::move(table);
  built_for_ = tf;
  return true;
}

glm::dvec2 TransferTexture::coordinate_map() const {
  const double size = table_.size();
  const double width = table_.range.width();
  // e(x) = (x - min) / width * (size - 1); coordinate = (e + 0.5) / size.
  const double scale = width > 0 ? (size - 1) / (width * size) : 0.0;
  return {scale, 0.5 / size - table_.range.min * scale};
}

}  // namespace lamina

namespace lamina {

std::vector<std::string> TransferTexture::shader_defines() const {
  if (has_jumps()) return {"TABLE_JUMPS"};
  return {};
}

void TransferTexture::bind(const Program& p, int unit) const {
  set_uniform(p, "u_transfer", unit);
  glActiveTexture(GLenum(GL_TEXTURE0 + unit));
  glBindTexture(GL_TEXTURE_1D, texture_.id());
  if (!has_jumps()) return;
  set_uniform(p, "u_table_cells", kCellsUnit);
  set_uniform(p, "u_table_size", double(table_.size()));
  glActiveTexture(GLenum(GL_TEXTURE0 + kCellsUnit));
  glBindTexture(GL_TEXTURE_2D, cells_texture_.id());
  glActiveTexture(GLenum(GL_TEXTURE0 + unit));
}

}  // namespace lamina
