// lamina-mpi serve VOLUME... : `lamina serve` with every frame drawn across
// the ranks (serve_ranks.h): rank 0 runs the server, the others draw their
// boxes of its views until it stops.
//
//   mpirun -np 4 lamina-mpi serve head.nrrd --port 8080
#include <iostream>

#include "lamina/cli/serve_args.h"
#include "lamina/distributed/mpi/serve_ranks.h"

namespace lamina {

int serve_mpi(const std::vector<std::string>& args, const Ranks& ranks) {
  // The same command line on every rank: the same parameters, or the same usage error.
  std::optional<ServeParams> params = cli::parse_serve_flags(args, "lamina-mpi serve");
  if (!params) return 0;
  const RankServeParams shared{params->volumes, params->backend, params->texture_budget_mb};
  if (ranks.rank != 0) {
    serve_worker(shared, ranks);
    return 0;
  }
  auto renderer = std::make_shared<RankRenderer>(shared, ranks);
  params->renderer = renderer;
  int signal = 0;
  try {
    const Server server(*params);
    std::cout << "lamina-mpi serve: " << ranks.size << " ranks; open " << server.url() << std::endl;
    signal = cli::wait_for_stop_signal();
  } catch (...) {
    renderer->stop();
    throw;
  }
  // The server's render thread has ended: no frame is in flight among the ranks.
  renderer->stop();
  std::cerr << "lamina-mpi serve: stopped (" << cli::stop_signal_name(signal) << ")\n";
  return 0;
}

}  // namespace lamina
