// The transfer table classified for one stretch of ray (GL-free): each entry
// the premultiplied colour and opacity (c alpha, alpha), alpha = 1 -
// exp(-tau L), of a stretch L of constant value. slice3d's interior samples
// of an orthographic frame all stand for the same stretch L = d, so reading
// this table replaces the per-sample exp of opacity correction.
//
// The table lies between the transfer table's entries as well (refine
// entries per table step, from the table's own linear interpolation of
// colour and extinction), since interpolating alpha linearly is not
// interpolating tau: between two entries whose tau differs by dtau, the
// linear alpha is off by at most (dtau L / refine)^2 / 8. Read without
// filtering, an entry stands for values up to half a refined step away.
#pragma once

#include <glm/vec4.hpp>
#include <vector>

#include "lamina/transfer/transfer_table.h"

namespace lamina {

struct CorrectedTable {
  ValueRange range;                // data values of the first and last entry, as the transfer table's
  double length = 0;               // the stretch L the opacities are for
  int refine = 1;                  // entries per step of the transfer table
  std::vector<glm::vec4> entries;  // premultiplied rgb, a = opacity
  int size() const { return int(entries.size()); }
};

struct CorrectedTableParams {
  double length = 1;  // L, world units
  int refine = 8;     // entries per step of the transfer table (1 for a categorical table, read nearest)
  int max_size = 16384;  // at most this many entries (the GL texture limit): refine shrinks to fit
};

CorrectedTable make_corrected_table(const TransferTable& table, const CorrectedTableParams& params);

}  // namespace lamina
