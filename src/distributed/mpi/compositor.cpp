#include "lamina/distributed/mpi/compositor.h"

#include <IceT.h>
#include <IceTMPI.h>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <string>

#include "lamina/common/error.h"

namespace lamina {
namespace {

void check_icet(const char* what) {
  const IceTEnum error = icetGetError();
  if (error != ICET_NO_ERROR)
    throw Error(ErrorKind::gl, std::string("IceT: ") + what + " failed (error 0x" + [&] {
      char hex[16];
      std::snprintf(hex, sizeof hex, "%x", unsigned(error));
      return std::string(hex);
    }() + ")");
}

// IceT, like GL, counts rows from the bottom.
std::vector<float> rows_bottom_up(const Image& image) {
  std::vector<float> out(size_t(image.width) * size_t(image.height) * 4);
  for (int y = 0; y < image.height; ++y)
    std::copy_n(&image.at(0, image.height - 1 - y).x, size_t(image.width) * 4, out.data() + size_t(y) * image.width * 4);
  return out;
}

}  // namespace

float mip_depth(float maximum) {
  const float m = std::clamp(maximum, 0.0f, std::nextafter(1.0f, 0.0f));
  // bits(m) runs over [0, bits(1) - 1]; its mirror bits(1) - 1 - bits(m)
  // over the same range, decreasing as m grows.
  return std::bit_cast<float>(std::bit_cast<uint32_t>(1.0f) - 1u - std::bit_cast<uint32_t>(m));
}

IcetCompositor::IcetCompositor(MPI_Comm comm) : comm_(comm) {
  IceTCommunicator communicator = icetCreateMPICommunicator(comm);
  communicator_ = communicator;
  context_ = icetCreateContext(communicator);
  icetDiagnostics(ICET_DIAG_ERRORS | ICET_DIAG_ALL_NODES);
  check_icet("creating the context");
}

IcetCompositor::~IcetCompositor() {
  icetDestroyContext(static_cast<IceTContext>(context_));
  icetDestroyMPICommunicator(static_cast<IceTCommunicator>(communicator_));
}

Image IcetCompositor::composite(const std::vector<float>& colour_rows_up, const std::vector<float>* depth_rows_up,
                                int width, int height, const PixelRect& covered, CompositeStats* stats) {
  const auto start = std::chrono::steady_clock::now();
  icetSetContext(static_cast<IceTContext>(context_));
  icetResetTiles();
  icetAddTile(0, 0, width, height, 0);
  icetPhysicalRenderSize(width, height);
  icetSetColorFormat(ICET_IMAGE_COLOR_RGBA_FLOAT);
  icetSetDepthFormat(depth_rows_up ? ICET_IMAGE_DEPTH_FLOAT : ICET_IMAGE_DEPTH_NONE);
  icetDisable(ICET_CORRECT_COLORED_BACKGROUND);

  // The rank's pixels as a box in normalised device coordinates under
  // identity matrices: IceT culls with it and reads only those pixels.
  const PixelRect r{std::clamp(covered.x0, 0, width), std::clamp(covered.y0, 0, height),
                    std::clamp(covered.x1, 0, width), std::clamp(covered.y1, 0, height)};
  const bool empty = r.x1 <= r.x0 || r.y1 <= r.y0;
  const IceTInt viewport[4] = {r.x0, height - (empty ? r.y0 : r.y1), empty ? 0 : r.x1 - r.x0,
                               empty ? 0 : r.y1 - r.y0};
  if (empty) {
    icetBoundingVertices(0, ICET_DOUBLE, 0, 0, nullptr);
  } else {
    icetBoundingBoxd(2.0 * r.x0 / width - 1, 2.0 * r.x1 / width - 1, 1 - 2.0 * r.y1 / height,
                     1 - 2.0 * r.y0 / height, -0.5, 0.5);
  }
  check_icet("setting up the frame");
  const IceTDouble identity[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  const IceTFloat transparent_black[4] = {0, 0, 0, 0};
  IceTImage result = icetCompositeImage(colour_rows_up.data(), depth_rows_up ? depth_rows_up->data() : nullptr,
                                        viewport, identity, identity, transparent_black);
  check_icet("compositing");

  if (stats) {
    IceTDouble seconds = 0;
    icetGetDoublev(ICET_COMPOSITE_TIME, &seconds);
    stats->composite_ms = seconds * 1e3;
    stats->total_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  }
  int rank = 0;
  MPI_Comm_rank(comm_, &rank);
  if (rank != 0) return {};
  Image out(width, height);
  const IceTFloat* pixels = icetImageGetColorcf(result);
  for (int y = 0; y < height; ++y)
    std::copy_n(pixels + size_t(height - 1 - y) * width * 4, size_t(width) * 4, &out.at(0, y).x);
  return out;
}

Image IcetCompositor::composite_blend(const Image& partial, const PixelRect& covered,
                                      const std::vector<int>& front_to_back, CompositeStats* stats) {
  icetSetContext(static_cast<IceTContext>(context_));
  icetCompositeMode(ICET_COMPOSITE_MODE_BLEND);
  icetEnable(ICET_ORDERED_COMPOSITE);
  const std::vector<IceTInt> order(front_to_back.begin(), front_to_back.end());
  icetCompositeOrder(order.data());
  // REDUCE honours the order (SPLIT and VTREE would ignore it without a word).
  icetStrategy(ICET_STRATEGY_REDUCE);
  icetSingleImageStrategy(ICET_SINGLE_IMAGE_STRATEGY_RADIXK);
  check_icet("setting the blend order");
  return composite(rows_bottom_up(partial), nullptr, partial.width, partial.height, covered, stats);
}

Image IcetCompositor::composite_maximum(const Image& colour, const Image& maximum, const PixelRect& covered,
                                        CompositeStats* stats) {
  icetSetContext(static_cast<IceTContext>(context_));
  icetCompositeMode(ICET_COMPOSITE_MODE_Z_BUFFER);
  icetDisable(ICET_ORDERED_COMPOSITE);
  icetStrategy(ICET_STRATEGY_REDUCE);
  icetSingleImageStrategy(ICET_SINGLE_IMAGE_STRATEGY_RADIXK);
  check_icet("setting up the maximum");
  std::vector<float> depth(size_t(colour.width) * size_t(colour.height));
  for (int y = 0; y < colour.height; ++y)
    for (int x = 0; x < colour.width; ++x) {
      const glm::vec4& m = maximum.at(x, y);
      depth[size_t(colour.height - 1 - y) * colour.width + x] = m.w < 0.5f ? 1.0f : mip_depth(m.x);
    }
  return composite(rows_bottom_up(colour), &depth, colour.width, colour.height, covered, stats);
}

// The pixels the box (volume frame) can cover, with a pixel of margin for
// the slab polygons' conservative growth; the whole frame when a corner is
// at or behind a perspective eye.
PixelRect covered_pixels(const Camera& camera, const Box& box) {
  const PixelRect all{0, 0, camera.width, camera.height};
  glm::dvec2 lo(INFINITY), hi(-INFINITY);
  for (int corner = 0; corner < 8; ++corner) {
    const glm::dvec3 p((corner & 1) ? box.max.x : box.min.x, (corner & 2) ? box.max.y : box.min.y,
                       (corner & 4) ? box.max.z : box.min.z);
    const glm::dvec3 v = p - (camera.perspective ? camera.eye : camera.center);
    const double depth = camera.perspective ? glm::dot(v, camera.forward) : 1.0;
    if (depth <= 1e-9) return all;
    const glm::dvec2 ndc(glm::dot(v, camera.right) / (depth * camera.half_height * camera.aspect()),
                         glm::dot(v, camera.up) / (depth * camera.half_height));
    const glm::dvec2 pixel((ndc.x + 1) / 2 * camera.width, (1 - ndc.y) / 2 * camera.height);
    lo = glm::min(lo, pixel);
    hi = glm::max(hi, pixel);
  }
  return {int(std::floor(lo.x)) - 1, int(std::floor(lo.y)) - 1, int(std::ceil(hi.x)) + 1, int(std::ceil(hi.y)) + 1};
}


}  // namespace lamina
