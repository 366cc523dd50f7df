#include "lamina/transfer/opacity_correction.h"

#include <algorithm>
#include <cmath>

namespace lamina {

CorrectedTable make_corrected_table(const TransferTable& table, const CorrectedTableParams& params) {
  CorrectedTable corrected;
  corrected.range = table.range;
  corrected.length = params.length;
  const int n = table.size();
  if (n < 1) return corrected;
  const int steps = n - 1;
  int refine = std::max(params.refine, 1);
  if (steps > 0) refine = std::max(1, std::min(refine, (params.max_size - 1) / steps));
  corrected.refine = refine;
  const int size = steps * refine + 1;
  corrected.entries.resize(size_t(size));
  for (int e = 0; e < size; ++e) {
    const int step = std::min(e / refine, std::max(steps - 1, 0));
    const double f = double(e - step * refine) / refine;
    const glm::dvec4 a(table.entries[size_t(step)]), b(table.entries[size_t(std::min(step + 1, n - 1))]);
    const glm::dvec4 entry = a + (b - a) * f;
    const double alpha = -std::expm1(-entry.w * params.length);
    corrected.entries[size_t(e)] = glm::vec4(glm::dvec3(entry) * alpha, alpha);
  }
  return corrected;
}

}  // namespace lamina
