// lamina serve VOLUME... : the volumes to a web browser (src/serve, docs/serve.md).
#include <iostream>

#include "lamina/cli/commands.h"
#include "lamina/cli/serve_args.h"

namespace lamina::cli {

int serve_command(const std::vector<std::string>& args) {
  const std::optional<ServeParams> params = parse_serve_flags(args, "lamina serve");
  if (!params) return 0;
  block_stop_signals();
  int signal = 0;
  {
    const Server server(*params);
    std::cout << "lamina serve: open " << server.url() << std::endl;
    signal = wait_for_stop_signal();
  }
  std::cerr << "lamina serve: stopped (" << stop_signal_name(signal) << ")\n";
  return 0;
}

}  // namespace lamina::cli
