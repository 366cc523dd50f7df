// `lamina-mpi serve`: every rank draws its box of each view, IceT composites
// the boxes to rank 0, whose Server encodes the frame and sends it.
//
//   rank 0:  Server(params with renderer = RankRenderer)   the page, clients, budget
//   ranks 1..N-1: serve_worker(...)                       until rank 0 says stop
//
// Rank 0's render thread sends each worker one request per frame (the view,
// its rung of the interaction budget and the transfer function as ParaView
// JSON; indices, never paths); then every rank, rank 0 included, draws the
// same request (RankFrames::draw): its box of the k-d decomposition
// (distributed/decomposition.h) with the whole volume's camera, plane
// lattice and brick ranges, composited front to back (or by maximum for
// MIP) as `lamina-mpi render` does. So the frame is `lamina render`'s within
// early termination's 1/4096, and the interaction budget, timing the whole
// distributed frame on rank 0, reduces it as one: rank 0 picks the rung,
// every rank draws that one. A transfer function is parsed once per change
// on every rank (the request carries its text; a rank compares it with the
// last one's).
//
// A worker reads a volume the first time a request names it (the file as
// `lamina serve` reads it: memory-mapped where the format allows), keeps
// its box and its ghost voxels and drops the rest. Rank 0 holds the whole
// volume in its VolumeStore (the histogram and the slice views need it).
// The decomposition balances bricks by volume, not by the transfer
// function, so it stays the same when the transfer function is edited.
//
// The budget's coarse rungs are drawn from the coarse level (paging/
// coarse_level.h, the factor `lamina serve` gives it: served_coarse_factor),
// split among the ranks as a volume of its own: its bricks decomposed, each
// rank holding the coarse samples of its box and their ghost voxels, which it
// averages from the fine samples under them alone (make_coarse_region: of a
// memory-mapped file, only those pages are read) or cuts from the
// file's pyramid level where there is one. Every rank computes the same
// factor from the same file, so every rank has the coarse level or none.
//
// Errors: each step is agreed on (agreement.h), so a failing rank gives the
// client an error frame ("rank R: ...") and every rank goes on serving.
// Workers wait for requests polling (MPI_Iprobe and a short sleep), never
// spinning in a collective while the server is idle.
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "lamina/distributed/mpi/agreement.h"
#include "lamina/distributed/mpi/compositor.h"
#include "lamina/serve/server.h"

namespace lamina {

// What every rank needs to read and draw the volumes (the same command line on every rank).
struct RankServeParams {
  VolumeStoreParams volumes;          // paths, raw and read parameters (presets: rank 0 only)
  std::optional<Backend> backend;
  int texture_budget_mb = 0;          // each rank's textures; a box beyond it pages
};

// The coarse level's factor of `volume` under `volumes.coarse_factor` (0:
// by size, coarse_level_factor; 1: none), as every rank computes it.
int served_coarse_factor(const VolumeStoreParams& volumes, const Volume& volume);

// One rank's share of every frame.
class RankFrames {
 public:
  RankFrames(const RankServeParams& params, const Ranks& ranks);
  ~RankFrames();

  // Draws request `text` (serve_request's JSON) with the other ranks and
  // composites; on rank 0 returns the frame, elsewhere an empty one.
  // `whole`: rank 0's loaded volume of the request (workers read their own).
  // Throws, on every rank, the first failing rank's error.
  Frame draw(const std::string& text, const std::shared_ptr<const Volume>& whole);

  struct Level;
  struct Part;

 private:
  Part& part(int index, const std::shared_ptr<const Volume>& whole);

  RankServeParams params_;
  Ranks ranks_;
  Agreement agreement_;
  std::unique_ptr<Context> context_;
  std::unique_ptr<IcetCompositor> compositor_;
  std::map<int, std::unique_ptr<Part>> parts_;
  std::string tf_json_;                  // the last request's transfer function, as rank 0 sent it
  std::optional<TransferFunction> tf_;   // ... parsed
};

// Rank 0's FrameRenderer: sends each frame's request to the workers, then draws its own share.
class RankRenderer final : public FrameRenderer {
 public:
  RankRenderer(const RankServeParams& params, const Ranks& ranks);
  Frame render(const ViewState& state, const FrameQuality& quality, const std::shared_ptr<const Volume>& volume,
               const TransferFunction& tf) override;
  std::vector<std::string> modes() const override { return {"slice3d"}; }
  int coarse_factor(int index, const Volume& volume) const override;
  // Tells the workers to return (once the server has stopped).
  void stop();

 private:
  RankServeParams params_;
  Ranks ranks_;
  RankFrames frames_;
};

// Ranks 1..N-1: draws rank 0's requests until it says stop.
void serve_worker(const RankServeParams& params, const Ranks& ranks);

}  // namespace lamina
