#include "lamina/transfer/auto_classify.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace lamina {

namespace {

// Materials differ in voxel count by orders of magnitude (air against bone),
// so peaks are looked for in ln(1 + count), where a small material's peak is
// as tall relative to its surroundings as a big one's.
std::vector<double> smoothed_log_counts(const std::vector<uint64_t>& counts, double sigma) {
  const int n = int(counts.size());
  const int radius = int(std::ceil(3.0 * sigma));
  std::vector<double> kernel(size_t(2 * radius + 1));
  for (int k = -radius; k <= radius; k++) kernel[size_t(k + radius)] = std::exp(-0.5 * (k / sigma) * (k / sigma));
  std::vector<double> log_counts(counts.size());
  for (int b = 0; b < n; b++) log_counts[size_t(b)] = std::log1p(double(counts[size_t(b)]));
  // Edge bins repeat outwards, so a peak at the end of the range stays a peak.
  std::vector<double> smoothed(counts.size());
  for (int b = 0; b < n; b++) {
    double sum = 0, weight = 0;
    for (int k = -radius; k <= radius; k++) {
      const double w = kernel[size_t(k + radius)];
      sum += w * log_counts[size_t(std::clamp(b + k, 0, n - 1))];
      weight += w;
    }
    smoothed[size_t(b)] = sum / weight;
  }
  return smoothed;
}

// Local maxima, the two end bins included; a flat top counts once (its first bin).
std::vector<int> local_maxima(const std::vector<double>& h) {
  const int n = int(h.size());
  std::vector<int> peaks;
  for (int b = 0; b < n; b++) {
    const bool above_left = b == 0 || h[size_t(b)] > h[size_t(b - 1)];
    const bool above_right = b == n - 1 || h[size_t(b)] >= h[size_t(b + 1)];
    if (above_left && above_right) peaks.push_back(b);
  }
  return peaks;
}

std::vector<int> troughs_between(const std::vector<double>& h, const std::vector<int>& peaks) {
  std::vector<int> troughs;
  for (size_t k = 1; k < peaks.size(); k++) {
    const auto first = h.begin() + peaks[k - 1];
    troughs.push_back(int(std::min_element(first, h.begin() + peaks[k] + 1) - h.begin()));
  }
  return troughs;
}

// The bins between troughs that belong to peak k.
std::pair<int, int> peak_span(const std::vector<int>& troughs, size_t k, int bins) {
  return {k == 0 ? 0 : troughs[k - 1], k == troughs.size() ? bins - 1 : troughs[k]};
}

uint64_t mass(const std::vector<uint64_t>& counts, int first, int last) {
  return std::accumulate(counts.begin() + first, counts.begin() + last + 1, uint64_t(0));
}

// Drops peaks, least prominent first, until every one left stands
// min_prominence above the troughs on both sides, holds min_peak_fraction of
// the voxels, is at least min_peak_separation from a more prominent
// neighbour, and there are at most `max_peaks`.
std::vector<int> prominent_peaks(const std::vector<double>& h, const std::vector<uint64_t>& counts,
                                 const AutoClassifyParams& params, int max_peaks, uint64_t total) {
  std::vector<int> peaks = local_maxima(h);
  const int bins = int(h.size());
  const double separation = params.min_peak_separation * bins;
  while (peaks.size() > 1) {
    const std::vector<int> troughs = troughs_between(h, peaks);
    std::vector<double> prominence(peaks.size(), INFINITY);
    for (size_t k = 0; k < peaks.size(); k++) {
      const double height = h[size_t(peaks[k])];
      if (k > 0) prominence[k] = std::min(prominence[k], height - h[size_t(troughs[k - 1])]);
      if (k < troughs.size()) prominence[k] = std::min(prominence[k], height - h[size_t(troughs[k])]);
    }
    auto crowded = [&](size_t k, size_t other) {
      return peaks[std::max(k, other)] - peaks[std::min(k, other)] < separation && prominence[k] <= prominence[other];
    };
    size_t worst = 0;
    bool worst_fails = false;
    for (size_t k = 0; k < peaks.size(); k++) {
      const auto [first, last] = peak_span(troughs, k, bins);
      const bool fails = prominence[k] < params.min_prominence ||
                         double(mass(counts, first, last)) < params.min_peak_fraction * double(total) ||
                         (k > 0 && crowded(k, k - 1)) || (k + 1 < peaks.size() && crowded(k, k + 1));
      // Failing peaks go before merely surplus ones, the least prominent first.
      if ((fails && !worst_fails) || (fails == worst_fails && prominence[k] < prominence[worst])) {
        worst = k;
        worst_fails = fails;
      }
    }
    if (!worst_fails && int(peaks.size()) <= max_peaks) break;
    peaks.erase(peaks.begin() + ptrdiff_t(worst));
  }
  return peaks;
}

// Colours of the materials above air, in value order: skin, ivory, then
// clearly separated hues.
const glm::dvec3 kPalette[] = {
    {0.90, 0.62, 0.48}, {1.00, 0.96, 0.88}, {0.85, 0.25, 0.20}, {0.30, 0.50, 0.90}, {0.40, 0.80, 0.40},
    {0.80, 0.50, 0.90}, {0.95, 0.80, 0.25},
};

// The densest material is nearly opaque; each one below it six times more
// transparent, so the inner, denser structures show through the outer ones.
constexpr double kTopOpacity = 0.85;
constexpr double kOpacityFalloff = 6.0;

TransferFunction make_classified_tf(const std::vector<Material>& materials, const ValueRange& range) {
  TransferFunction tf;
  tf.name = "auto";
  const int count = int(materials.size());
  if (count < 2) {
    // Nothing but background: a plain ramp, so the volume is still visible.
    tf.colors = {{range.min, glm::dvec3(1.0)}, {range.max, glm::dvec3(1.0)}};
    tf.opacities = {{range.min, 0.0}, {range.max, 0.5}};
    return tf;
  }
  auto color = [&](int m) { return kPalette[size_t(std::max(m, 1) - 1) % std::size(kPalette)]; };
  auto alpha = [&](int m) { return m == 0 ? 0.0 : kTopOpacity * std::pow(kOpacityFalloff, -(count - 1 - m)); };
  auto add = [&](double x, int m) {
    tf.colors.push_back({x, color(m)});
    tf.opacities.push_back({x, alpha(m)});
  };
  add(range.min, 0);
  for (int m = 0; m + 1 < count; m++) {
    // A ramp centred on the boundary, half as wide as the nearer peak is far.
    const double boundary = materials[size_t(m)].high;
    const double half = 0.5 * std::min(boundary - materials[size_t(m)].peak, materials[size_t(m + 1)].peak - boundary);
    add(boundary - std::max(half, 0.0), m);
    add(boundary + std::max(half, 0.0), m + 1);
  }
  add(range.max, count - 1);
  return tf;
}

}  // namespace

Classification classify_automatically(const Histogram& histogram, const AutoClassifyParams& params) {
  Classification result;
  const ValueRange range = histogram.range;
  const std::vector<uint64_t>& counts = histogram.counts;
  const int bins = int(counts.size());
  const uint64_t total = std::accumulate(counts.begin(), counts.end(), uint64_t(0));
  if (bins == 0 || total == 0) {
    result.materials = {{range.min, range.min, range.max}};
    result.transfer_function = make_classified_tf(result.materials, range);
    return result;
  }
  // 1024 bins: sigma 8 bins, wide enough to flatten the counting noise of a
  // 64^3 volume, narrow enough to keep peaks 1/30 of the range apart.
  const double sigma = params.smoothing_bins > 0 ? double(params.smoothing_bins) : std::max(1.0, bins / 128.0);
  const std::vector<double> h = smoothed_log_counts(counts, sigma);
  const int max_materials = std::max(params.max_materials, 1);
  std::vector<int> peaks = prominent_peaks(h, counts, params, max_materials, total);

  std::vector<int> boundaries = troughs_between(h, peaks);

  // The tail: where the last peak's upper flank, past its steepest descent,
  // flattens to a tenth of that slope, a spread-out material (bone) begins.
  int tail_start = -1;
  if (int(peaks.size()) < max_materials) {
    std::vector<double> slope(size_t(bins), 0.0);
    for (int b = 0; b < bins; b++) {
      slope[size_t(b)] = 0.5 * (h[size_t(std::min(b + 1, bins - 1))] - h[size_t(std::max(b - 1, 0))]);
    }
    const int steepest = int(std::min_element(slope.begin() + peaks.back(), slope.end()) - slope.begin());
    if (slope[size_t(steepest)] < 0) {
      for (int b = steepest; b < bins; b++) {
        if (slope[size_t(b)] >= 0.1 * slope[size_t(steepest)]) {
          tail_start = b;
          break;
        }
      }
    }
    if (tail_start >= 0 && double(mass(counts, tail_start, bins - 1)) < params.min_tail_fraction * double(total)) {
      tail_start = -1;
    }
  }

  auto value = [&](int b) { return histogram.bin_center(size_t(b)); };
  for (size_t k = 0; k < peaks.size(); k++) {
    Material m;
    m.peak = value(peaks[k]);
    m.low = k == 0 ? range.min : value(boundaries[k - 1]);
    m.high = k < boundaries.size() ? value(boundaries[k]) : range.max;
    result.materials.push_back(m);
  }
  if (tail_start >= 0) {
    // The tail has no peak: its voxel median stands in for one.
    const uint64_t tail = mass(counts, tail_start, bins - 1);
    int median = tail_start;
    for (uint64_t seen = 0; median < bins; median++) {
      seen += counts[size_t(median)];
      if (2 * seen >= tail) break;
    }
    const double knee = histogram.range.min + tail_start * histogram.bin_width();
    result.materials.back().high = knee;
    result.materials.push_back({value(std::min(median, bins - 1)), knee, range.max});
  }
  for (size_t k = 1; k < result.materials.size(); k++) result.boundaries.push_back(result.materials[k].low);
  result.transfer_function = make_classified_tf(result.materials, range);
  return result;
}

}  // namespace lamina
