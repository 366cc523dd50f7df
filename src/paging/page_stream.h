// Streaming a frame through a pool too small for it (GL-free).
//
// slice3d draws boxes (rows of bricks, each inside one page) in visibility
// order, and compositing is associative, so a frame may be drawn as
// consecutive runs of boxes, one after the other, each run needing no more
// pages than the pool holds: upload a run's pages, draw it, go on, the pool's
// slots recycled between runs. When every page fits, the frame is one run.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace lamina {

// The runs of `box_pages` (each box's page, in drawing order) such that no
// run needs more than `capacity` (>= 1) distinct pages: the index of each
// run's first box, then box_pages.size(). Runs are as long as they can be.
std::vector<size_t> cut_page_runs(const std::vector<int64_t>& box_pages, int64_t capacity);

}  // namespace lamina
