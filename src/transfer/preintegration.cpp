#include "lamina/transfer/preintegration.h"

#include <algorithm>
#include <cmath>

#include "lamina/common/parallel.h"

namespace lamina {

namespace {

// The table's functions as the GPU filters them: linear between entries, in
// fractional entry index u.
glm::dvec4 lerp_entry(const TransferTable& table, double u) {
  const int last = table.size() - 1;
  u = std::clamp(u, 0.0, double(last));
  const int e = std::min(int(u), std::max(last - 1, 0));
  const double f = u - e;
  const glm::dvec4 a(table.entries[size_t(e)]);
  const glm::dvec4 b(table.entries[size_t(std::min(e + 1, last))]);
  return a + f * (b - a);
}

PreintegrationTable empty_table(const TransferTable& table, double distance) {
  PreintegrationTable pre;
  pre.range = table.range;
  pre.distance = distance;
  pre.size = table.size();
  pre.entries.assign(size_t(pre.size) * size_t(pre.size), glm::vec4(0.0f));
  return pre;
}

}  // namespace

PreintegrationTable make_preintegration_table(const TransferTable& table, double distance) {
  PreintegrationTable pre = empty_table(table, distance);
  const int size = pre.size;
  if (size == 0) return pre;
  // Integrals over entry index from entry 0 to entry e, exact for the
  // piecewise-linear table: per cell, tau is linear (trapezoid) and c tau is
  // quadratic, int_0^1 (c0 + dc u)(t0 + dt u) du = c0 t0 + (c0 dt + t0 dc) / 2 + dc dt / 3.
  std::vector<double> tau_sum(size_t(size), 0.0);
  std::vector<glm::dvec3> color_sum(size_t(size), glm::dvec3(0.0));
  for (int e = 1; e < size; e++) {
    const glm::dvec4 a(table.entries[size_t(e - 1)]), b(table.entries[size_t(e)]);
    const glm::dvec3 c0(a), dc = glm::dvec3(b) - c0;
    const double t0 = a.w, dt = b.w - a.w;
    tau_sum[size_t(e)] = tau_sum[size_t(e - 1)] + 0.5 * (a.w + b.w);
    color_sum[size_t(e)] = color_sum[size_t(e - 1)] + c0 * t0 + 0.5 * (c0 * dt + t0 * dc) + dc * dt / 3.0;
  }
  // The segment as a homogeneous one with its mean extinction and its
  // extinction-weighted mean colour:
  //   A = 1 - exp(-d mean tau),  C = (int c tau / int tau) A,
  // exact for a constant segment and for its total absorption; it leaves
  // out only where in the segment the colour sits (Engel et al.'s approximation
  // of self-attenuation).
  parallel_for(0, size, [&](int64_t back) {
    for (int front = 0; front < size; front++) {
      double mean_tau;
      glm::dvec3 tau_color;
      if (front == int(back)) {
        const glm::dvec4 entry(table.entries[size_t(front)]);
        mean_tau = entry.w;
        tau_color = glm::dvec3(entry) * entry.w;
      } else {
        const double cells = double(int(back) - front);
        mean_tau = (tau_sum[size_t(back)] - tau_sum[size_t(front)]) / cells;
        tau_color = (color_sum[size_t(back)] - color_sum[size_t(front)]) / cells;
      }
      const double alpha = -std::expm1(-mean_tau * distance);
      const glm::dvec3 color = mean_tau > 0 ? tau_color / mean_tau * alpha : glm::dvec3(0.0);
      pre.entries[size_t(back) * size_t(size) + size_t(front)] =
          glm::vec4(glm::vec3(glm::clamp(color, 0.0, 1.0)), float(std::clamp(alpha, 0.0, 1.0)));
    }
  }, 0, 8);
  return pre;
}

PreintegrationTable make_preintegration_table_exact(const TransferTable& table, double distance, int substeps) {
  PreintegrationTable pre = empty_table(table, distance);
  const int size = pre.size;
  substeps = std::max(substeps, 1);
  const double dt = distance / substeps;
  // Front to back through the segment, s going linearly from front to back:
  // each substep is a thin homogeneous piece sampled at its middle,
  // composited over what lies in front of it.
  parallel_for(0, size, [&](int64_t back) {
    for (int front = 0; front < size; front++) {
      glm::dvec3 color(0.0);
      double transmittance = 1.0;
      for (int i = 0; i < substeps; i++) {
        const double u = front + (double(back) - front) * (i + 0.5) / substeps;
        const glm::dvec4 sample = lerp_entry(table, u);
        const double alpha = -std::expm1(-sample.w * dt);
        color += transmittance * alpha * glm::dvec3(sample);
        transmittance *= 1.0 - alpha;
      }
      pre.entries[size_t(back) * size_t(size) + size_t(front)] =
          glm::vec4(glm::vec3(glm::clamp(color, 0.0, 1.0)), float(1.0 - transmittance));
    }
  }, 0, 4);
  return pre;
}

}  // namespace lamina
