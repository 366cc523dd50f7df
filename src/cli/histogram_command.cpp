// lamina histogram VOLUME --out FILE.png: the histogram (log scale) with the
// transfer function's colour and opacity over it, and the material
// boundaries that automatic classification finds. Plotted with gnuplot.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "lamina/cli/commands.h"
#include "lamina/common/error.h"
#include "lamina/transfer/auto_classify.h"
#include "lamina/transfer/transfer_function.h"
#include "lamina/volume/histogram.h"

namespace lamina::cli {

namespace {

std::string hex_colour(const glm::dvec3& rgb) {
  char text[16];
  auto byte = [](double v) { return int(std::lround(std::clamp(v, 0.0, 1.0) * 255.0)); };
  std::snprintf(text, sizeof text, "0x%02x%02x%02x", byte(rgb.x), byte(rgb.y), byte(rgb.z));
  return text;
}

// gnuplot reads this script on stdin; inline data blocks keep it one file.
std::string plot_script(const Volume& volume, const Histogram& histogram, const TransferFunction& tf,
                        const Classification& classes, const std::string& out) {
  std::ostringstream s;
  s.precision(10);
  s << "set terminal pngcairo size 1000,500 font 'sans,10'\n";
  s << "set output '" << out << "'\n";
  s << "$hist << EOD\n";
  for (size_t b = 0; b < histogram.counts.size(); ++b)
    s << histogram.bin_center(b) << " " << std::max<double>(double(histogram.counts[b]), 0.5) << "\n";
  s << "EOD\n$tf << EOD\n";
  const ValueRange r = histogram.range;
  const int samples = 512;
  for (int i = 0; i < samples; ++i) {
    const double x = r.min + (r.width() * (i + 0.5)) / samples;
    const glm::dvec3 c = color_at(tf, x);
    s << x << " " << opacity_at(tf, x) << " " << hex_colour(c) << "\n";
  }
  s << "EOD\n";
  s << "set title \"" << std::filesystem::path(volume.source).filename().string() << ": histogram and transfer function '"
    << tf.name << "'\" noenhanced\n";
  s << "set xlabel 'data value (dashed red lines: material boundaries found by --tf auto)'\nset ylabel 'voxels (log)'\nset y2label 'opacity'\n";
  s << "set logscale y\nset yrange [0.5:*]\nset y2range [-0.08:1.05]\nset ytics nomirror\nset y2tics 0,0.25,1\n";
  s << "set xrange [" << r.min << ":" << r.max << "]\n";
  s << "set style fill solid 1.0 noborder\nset key top right\n";
  for (double boundary : classes.boundaries)
    s << "set arrow from " << boundary << ", graph 0 to " << boundary
      << ", graph 1 nohead dt 2 lw 1.5 lc rgb '#cc3333'\n";
  const double bar_width = r.width() / samples;
  s << "plot $hist using 1:2 with boxes lc rgb '#9a9a9a' title 'histogram', \\\n"
    << "     $tf using 1:(-0.04):(" << bar_width << "):(0.07):3 axes x1y2 with boxxyerror fs solid 1.0 lc rgb variable"
    << " notitle, \\\n"
    << "     $tf using 1:2 axes x1y2 with lines lw 2.5 lc rgb '#1f4fbf' title 'opacity'\n";
  return s.str();
}

}  // namespace

int histogram_command(const std::vector<std::string>& args) {
  std::string path, out = "lamina-histogram.png";
  TransferFunctionFlags tf_flags;
  int bins = 256;
  RawFlags raw;
  ArrayFlags array;
  FlagParser parser("lamina histogram");
  parser.positional("VOLUME", &path, true, "volume file or phantom:NAME");
  add_transfer_function_flags(parser, tf_flags);
  parser.option("bins", &bins, "histogram bins (default 256)");
  parser.option("out", &out, "output PNG (default lamina-histogram.png)");
  add_raw_flags(parser, raw);
  add_array_flags(parser, array);
  if (!parser.parse(args)) return 0;
  if (bins < 2 || bins > 65536) throw_usage("--bins", "expected 2..65536");

  const Volume volume = load_volume_argument(path, raw_params(parser, raw), read_params(array, raw));
  const TransferFunction tf = resolve_transfer_function_flags(tf_flags, volume);
  const Histogram histogram = make_histogram(volume, {.bins = bins});
  const Classification classes = classify_automatically(make_histogram(volume));

  const std::string script = plot_script(volume, histogram, tf, classes, out);
  FILE* gnuplot = popen("gnuplot", "w");
  if (!gnuplot) throw_bad_input("gnuplot", "cannot start gnuplot (install gnuplot-nox)");
  std::fwrite(script.data(), 1, script.size(), gnuplot);
  const int status = pclose(gnuplot);
  if (status != 0) throw_bad_input(out, "gnuplot failed to plot the histogram");
  std::cout << out << "\n";
  return 0;
}

}  // namespace lamina::cli
