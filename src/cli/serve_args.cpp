#include "lamina/cli/serve_args.h"

#include <pthread.h>

#include <csignal>

#include "lamina/cli/commands.h"
#include "lamina/common/error.h"

namespace lamina::cli {

std::optional<ServeParams> parse_serve_flags(const std::vector<std::string>& args, const std::string& program) {
  ServeParams params;
  RawFlags raw;
  ArrayFlags array;
  std::string backend = "auto";
  FlagParser parser(program);
  parser.positional_list("VOLUME", &params.volumes.paths, true,
                         "volume files, DICOM folders or phantom:NAME; clients name them by index (0, 1, ...)");
  parser.option("port", &params.port, "TCP port (default 8080; 0: any free port, printed in the URL)");
  parser.option("bind", &params.bind, "address to listen on (default 127.0.0.1: this machine only)");
  parser.option("presets", [&](const std::string& file) { params.volumes.preset_files.push_back(file); },
                "a ParaView preset file whose presets the page offers too (repeatable)");
  parser.option("budget-ms", &params.budget.budget_ms, "a moving view's frame time (default 100)");
  parser.option("max-clients", &params.max_clients, "WebSocket clients at once (default 8)");
  parser.option("gpu-memory", &params.texture_budget_mb,
                "texture memory in MB a volume may take, as for lamina render (default: the GL limit); a volume "
                "beyond it is drawn through the page pool");
  std::string coarse = "auto";
  parser.option("coarse", &coarse,
                "the coarse level drawn while a view moves: auto (volumes above 256^3, by size), off, 2, 4, 8 or 16");
  parser.option("backend", &backend, "GL context: egl, osmesa or auto (default: EGL where it works, else OSMesa)");
  add_raw_flags(parser, raw);
  add_array_flags(parser, array);
  if (!parser.parse(args)) return std::nullopt;
  if (params.port < 0 || params.port > 65535) throw_usage("--port", "expected 0 .. 65535");
  if (!(params.budget.budget_ms > 0)) throw_usage("--budget-ms", "must be > 0");
  if (params.max_clients < 1 || params.max_clients > 256) throw_usage("--max-clients", "expected 1 .. 256");
  if (params.texture_budget_mb < 0) throw_usage("--gpu-memory", "must be >= 0");
  if (coarse == "auto") params.volumes.coarse_factor = 0;
  else if (coarse == "off") params.volumes.coarse_factor = 1;
  else if (coarse == "2" || coarse == "4" || coarse == "8" || coarse == "16") params.volumes.coarse_factor = std::stoi(coarse);
  else throw_usage("--coarse", "expected auto, off, 2, 4, 8 or 16, got " + quote(coarse));
  params.volumes.raw = raw_params(parser, raw);
  params.volumes.read = read_params(array, raw);
  params.backend = parse_backend(backend, "--backend");
  return params;
}

namespace {
sigset_t stop_signals() {
  sigset_t stop;
  sigemptyset(&stop);
  sigaddset(&stop, SIGINT);
  sigaddset(&stop, SIGTERM);
  return stop;
}
}  // namespace

void block_stop_signals() {
  const sigset_t stop = stop_signals();
  pthread_sigmask(SIG_BLOCK, &stop, nullptr);
}

int wait_for_stop_signal() {
  const sigset_t stop = stop_signals();
  int signal = 0;
  sigwait(&stop, &signal);
  return signal;
}

const char* stop_signal_name(int signal) { return signal == SIGINT ? "SIGINT" : "SIGTERM"; }

}  // namespace lamina::cli
