// slice3d's shader variants as defines (render/slice3d/shader_variant.h), no GL.
#include <gtest/gtest.h>

#include "lamina/render/slice3d/shader_variant.h"

namespace lamina {
namespace {

using Defines = std::vector<std::string>;

TEST(Slice3dShaderVariant, TheDefaultIsThePlainShader) { EXPECT_EQ(slice3d_shader_defines({}), Defines{}); }

TEST(Slice3dShaderVariant, EveryOptionIsOneDefineInTheTablesOrder) {
  Slice3dShaderVariant all;
  all.mip = all.shading = all.preintegrated = all.count_samples = all.quantise = all.part = all.terminate = true;
  all.fetch_termination = all.corrected_table = all.trim_empty = all.trim_cells = all.ray_end = all.table_jumps =
      all.shader_filtering = true;
  EXPECT_EQ(slice3d_shader_defines(all),
            (Defines{"MIP", "SHADING", "PREINTEGRATED", "COUNT_SAMPLES", "QUANTISE", "PART", "TERMINATE",
                     "FETCH_TERMINATION", "CORRECTED_TABLE", "TRIM_EMPTY", "TRIM_CELLS", "RAY_END", "TABLE_JUMPS",
                     "SHADER_FILTERING"}));
  Slice3dShaderVariant shaded;
  shaded.shading = shaded.terminate = true;
  EXPECT_EQ(slice3d_shader_defines(shaded), (Defines{"SHADING", "TERMINATE"}));
}

TEST(Slice3dShaderVariant, TexelAxesNameTheVolumeAxesInTexelOrder) {
  Slice3dShaderVariant v;
  v.texel_axes = {2, 0, 1};
  EXPECT_EQ(slice3d_shader_defines(v), Defines{"TEXEL_AXES zxy"});
  v.texel_axes = {0, 1, 2};
  EXPECT_EQ(slice3d_shader_defines(v), Defines{});
}

}  // namespace
}  // namespace lamina
