// The lamina subcommands. Each takes its arguments (after the command name)
// and returns the process exit code; errors are thrown as lamina::Error and
// turned into "lamina: MESSAGE" plus the error's exit code by main().
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "lamina/cli/args.h"
#include "lamina/transfer/transfer_function.h"
#include "lamina/volume/readers.h"

namespace lamina::cli {

int render_command(const std::vector<std::string>& args);
int info_command(const std::vector<std::string>& args);
int convert_command(const std::vector<std::string>& args);
int compare_command(const std::vector<std::string>& args);
int histogram_command(const std::vector<std::string>& args);
int mesh_command(const std::vector<std::string>& args);
int bench_command(const std::vector<std::string>& args);
int bench_large_command(const std::vector<std::string>& args);  // bench --large
int bench_iso_command(const std::vector<std::string>& args);    // bench --iso
int presets_command(const std::vector<std::string>& args);
int serve_command(const std::vector<std::string>& args);

// --tf, --opacity and --tf-absolute (transfer_function_args.cpp).
struct TransferFunctionFlags {
  std::string tf;
  std::string opacity;
  bool absolute = false;
};
void add_transfer_function_flags(FlagParser& parser, TransferFunctionFlags& flags);
TransferFunction resolve_transfer_function_flags(const TransferFunctionFlags& flags, const Volume& volume);

// --raw-dims / --raw-type / --raw-spacing / --raw-endian, shared by every
// command that reads a volume, and --series for a DICOM folder.
struct RawFlags {
  glm::ivec3 dims{0};
  std::string type;
  glm::dvec3 spacing{1.0};
  std::string endian = "little";
  std::string series;
};
void add_raw_flags(FlagParser& parser, RawFlags& raw);
std::optional<RawParams> raw_params(const FlagParser& parser, const RawFlags& raw);

// --array NAME / --component N|magnitude: which array of a VTK file to read.
struct ArrayFlags {
  std::string array;
  std::string component;
  int level = 0;     // OME-Zarr: the multiscale level
  int channel = -1;  // OME-Zarr: the c index (-1: none given)
  int time = -1;     // OME-Zarr: the t index (-1: none given)
};
void add_array_flags(FlagParser& parser, ArrayFlags& flags);
// The reader parameters the flags choose: the array and component, the
// OME-Zarr level, channel and time point, and the DICOM series (--series,
// declared with the raw flags).
ReadParams read_params(const ArrayFlags& flags, const RawFlags& raw);

// The volume named on the command line, or the built-in phantom for an empty
// path or "phantom:NAME".
Volume load_volume_argument(const std::string& path, const std::optional<RawParams>& raw,
                            const ReadParams& params = {});

}  // namespace lamina::cli
