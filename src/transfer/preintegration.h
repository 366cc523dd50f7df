// Pre-integrated transfer functions (Engel, Kraus, Ertl 2001).
//
// For a ray segment of length `distance` whose scalar goes linearly from s_f
// (front) to s_b (back), the table holds the segment's premultiplied colour and
// opacity, self-attenuation included:
//   C = int_0^d c(s(t)) tau(s(t)) exp(-int_0^t tau) dt,   A = 1 - exp(-int_0^d tau).
// Indexed entries[back * size + front] over the same value axis as the TransferTable.
#pragma once

#include <glm/vec4.hpp>
#include <vector>

#include "lamina/transfer/transfer_table.h"

namespace lamina {

struct PreintegrationTable {
  ValueRange range;
  double distance = 1;               // segment length it was built for (world units)
  int size = 0;
  std::vector<glm::vec4> entries;    // premultiplied rgb, alpha; size * size
};

// Fast build: prefix sums of tau and of c*tau along the value axis, O(size^2)
// (the self-attenuation inside a segment is approximated as in Engel et al.).
PreintegrationTable make_preintegration_table(const TransferTable& table, double distance);
// Brute-force numerical integration of every segment with `substeps` steps; the
// accuracy yardstick for the fast table.
PreintegrationTable make_preintegration_table_exact(const TransferTable& table, double distance, int substeps = 256);

}  // namespace lamina
