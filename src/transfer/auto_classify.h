// Automatic classification from the histogram: smooth it, find the peaks
// (materials) and the troughs between them (boundaries), make the
// lowest-valued material (air) transparent and give each other material a
// distinct colour and a rising opacity.
//
// The densest material of a CT (bone, metal) is often a long flat tail with
// no peak of its own; the voxels above the knee where the last peak's flank
// flattens out become a material when they are min_tail_fraction of the
// volume.
#pragma once

#include <vector>

#include "lamina/transfer/transfer_function.h"
#include "lamina/volume/histogram.h"

namespace lamina {

struct AutoClassifyParams {
  int smoothing_bins = 0;      // Gaussian smoothing sigma in bins; 0: chosen from the bin count
  int max_materials = 5;       // air included
  double min_peak_fraction = 1e-4;  // peaks holding fewer voxels than this fraction are noise
  double min_prominence = 1.0;      // in ln(1 + count): a peak stands at least e times above its troughs
  double min_peak_separation = 0.04;  // fraction of the range: closer peaks are one material
  double min_tail_fraction = 0.01;  // voxels above the last peak's flank that make a material of their own
};

struct Material {
  double peak = 0;    // data value of the histogram peak
  double low = 0;     // boundary below (trough), data value
  double high = 0;    // boundary above
};

struct Classification {
  std::vector<Material> materials;  // sorted by value; materials[0] is air
  std::vector<double> boundaries;   // troughs between consecutive materials
  TransferFunction transfer_function;
};

Classification classify_automatically(const Histogram& histogram, const AutoClassifyParams& params = {});

}  // namespace lamina
