#include "lamina/render/slice3d/shader_variant.h"

namespace lamina {

std::vector<std::string> slice3d_shader_defines(const Slice3dShaderVariant& v) {
  std::vector<std::string> defines;
  const std::pair<bool, const char*> flags[] = {
      {v.mip, "MIP"},
      {v.shading, "SHADING"},
      {v.preintegrated, "PREINTEGRATED"},
      {v.count_samples, "COUNT_SAMPLES"},
      {v.quantise, "QUANTISE"},
      {v.part, "PART"},
      {v.terminate, "TERMINATE"},
      {v.fetch_termination, "FETCH_TERMINATION"},
      {v.corrected_table, "CORRECTED_TABLE"},
      {v.trim_empty, "TRIM_EMPTY"},
      {v.trim_cells, "TRIM_CELLS"},
      {v.ray_end, "RAY_END"},
      {v.table_jumps, "TABLE_JUMPS"},
      {v.shader_filtering, "SHADER_FILTERING"},
  };
  for (const auto& [on, name] : flags)
    if (on) defines.push_back(name);
  if (v.texel_axes != glm::ivec3(0, 1, 2)) {
    const char* letters = "xyz";
    defines.push_back(std::string("TEXEL_AXES ") + letters[v.texel_axes[0]] + letters[v.texel_axes[1]] +
                      letters[v.texel_axes[2]]);
  }
  return defines;
}

}  // namespace lamina
