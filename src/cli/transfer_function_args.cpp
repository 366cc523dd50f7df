// --tf, --opacity and --tf-absolute, shared by every command that renders
// and by the viewer.
#include "lamina/cli/commands.h"
#include "lamina/transfer/transfer_function.h"

namespace lamina::cli {

void add_transfer_function_flags(FlagParser& parser, TransferFunctionFlags& flags) {
  parser.option("tf", &flags.tf,
                "transfer function: ParaView preset JSON file, FILE:NAME (one preset of a collection, "
                "see 'lamina presets FILE'), preset name, or auto");
  parser.option("opacity", &flags.opacity,
                "opacity instead of the preset's (or, for a colour map, ParaView's default ramp over the data "
                "range): X:A,X:A,... in data values (a categorical preset: LABEL:A,...), or a preset FILE[:NAME] "
                "whose \"Points\" are used as they are");
  parser.flag("tf-absolute", &flags.absolute,
              "keep a colour map's own values instead of rescaling it to the data range as ParaView does");
}

TransferFunction resolve_transfer_function_flags(const TransferFunctionFlags& flags, const Volume& volume) {
  PlacementParams params;
  params.absolute = flags.absolute;
  params.opacity = resolve_opacity(flags.opacity, "--opacity");
  return resolve_transfer_function(flags.tf, volume, params);
}

}  // namespace lamina::cli
