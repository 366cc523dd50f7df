// Errors across the ranks of lamina-mpi: a rank that fails reports to the
// others at the next agreement point, so no rank waits in a collective for
// one that has gone.
#pragma once

#include <mpi.h>

#include <exception>
#include <optional>
#include <string>

#include "lamina/common/error.h"

namespace lamina {

struct Ranks {
  int rank = 0;
  int size = 1;
};

// The first failure among the ranks, agreed on by all of them: every rank
// calls agree() at the same points; a rank that caught an error passes it.
class Agreement {
 public:
  explicit Agreement(const Ranks& ranks) : ranks_(ranks) {}
  // Returns normally when no rank failed; otherwise throws, on every rank,
  // the failing rank's error prefixed with "rank R: ".
  void agree(const std::optional<Error>& local) {
    const int mine = local ? ranks_.rank : ranks_.size;
    int first = ranks_.size;
    MPI_Allreduce(&mine, &first, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
    if (first == ranks_.size) return;
    int kind = local && first == ranks_.rank ? int(local->kind) : 0;
    std::string message = local && first == ranks_.rank ? local->what() : "";
    int length = int(message.size());
    MPI_Bcast(&kind, 1, MPI_INT, first, MPI_COMM_WORLD);
    MPI_Bcast(&length, 1, MPI_INT, first, MPI_COMM_WORLD);
    message.resize(size_t(length));
    MPI_Bcast(message.data(), length, MPI_CHAR, first, MPI_COMM_WORLD);
    throw Error(ErrorKind(kind), "rank " + std::to_string(first) + ": " + message);
  }

 private:
  Ranks ranks_;
};

// Runs `step` and agrees on its failure: its result on every rank, or the
// first failing rank's error thrown on all of them.
template <typename Step>
auto agreed(Agreement& agreement, Step step) {
  std::optional<Error> failure;
  decltype(step()) result{};
  try {
    result = step();
  } catch (const Error& e) {
    failure = e;
  } catch (const std::exception& e) {
    failure = Error(ErrorKind::gl, e.what());
  }
  agreement.agree(failure);
  return result;
}

}  // namespace lamina
