// lamina serve VOLUME... : the volumes to a web browser (src/serve, docs/serve.md).
#include <pthread.h>

#include <csignal>
#include <iostream>

#include "lamina/cli/commands.h"
#include "lamina/common/error.h"
#include "lamina/serve/server.h"

namespace lamina::cli {

int serve_command(const std::vector<std::string>& args) {
  ServeParams params;
  RawFlags raw;
  ArrayFlags array;
  std::string backend = "auto";
  FlagParser parser("lamina serve");
  parser.positional_list("VOLUME", &params.volumes.paths, true,
                         "volume files, DICOM folders or phantom:NAME; clients name them by index (0, 1, ...)");
  parser.option("port", &params.port, "TCP port (default 8080; 0: any free port, printed in the URL)");
  parser.option("bind", &params.bind, "address to listen on (default 127.0.0.1: this machine only)");
  parser.option("presets", [&](const std::string& file) { params.volumes.preset_files.push_back(file); },
                "a ParaView preset file whose presets the page offers too (repeatable)");
  parser.option("budget-ms", &params.budget.budget_ms, "a moving view's frame time (default 100)");
  parser.option("max-clients", &params.max_clients, "WebSocket clients at once (default 8)");
  parser.option("backend", &backend, "GL context: egl, osmesa or auto (default: EGL where it works, else OSMesa)");
  add_raw_flags(parser, raw);
  add_array_flags(parser, array);
  if (!parser.parse(args)) return 0;
  if (params.port < 0 || params.port > 65535) throw_usage("--port", "expected 0 .. 65535");
  if (!(params.budget.budget_ms > 0)) throw_usage("--budget-ms", "must be > 0");
  if (params.max_clients < 1 || params.max_clients > 256) throw_usage("--max-clients", "expected 1 .. 256");
  params.volumes.raw = raw_params(parser, raw);
  params.volumes.read = read_params(array, raw);
  params.backend = parse_backend(backend, "--backend");

  // SIGINT and SIGTERM are taken by sigwait below: blocked here, before any
  // thread starts, so every thread inherits the mask.
  sigset_t stop;
  sigemptyset(&stop);
  sigaddset(&stop, SIGINT);
  sigaddset(&stop, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop, nullptr);
  int signal = 0;
  {
    const Server server(params);
    std::cout << "lamina serve: open " << server.url() << std::endl;
    sigwait(&stop, &signal);
  }
  std::cerr << "lamina serve: stopped (" << (signal == SIGINT ? "SIGINT" : "SIGTERM") << ")\n";
  return 0;
}

}  // namespace lamina::cli
