// lamina serve's flags, shared by `lamina serve` and `lamina-mpi serve`, and
// the wait for the signal that stops a server.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "lamina/serve/server.h"

namespace lamina::cli {

// The server `args` describe (VOLUME... and the flags of docs/serve.md), or
// nullopt after --help. Throws a usage error naming the flag.
std::optional<ServeParams> parse_serve_flags(const std::vector<std::string>& args, const std::string& program);

// Blocks SIGINT and SIGTERM in the calling thread and in every thread it
// starts afterwards (so call it before any thread starts: MPI's and
// civetweb's included), so that only wait_for_stop_signal takes them.
void block_stop_signals();
// Waits for SIGINT or SIGTERM (blocked by block_stop_signals) and returns it.
int wait_for_stop_signal();
// "SIGINT" or "SIGTERM".
const char* stop_signal_name(int signal);

}  // namespace lamina::cli
