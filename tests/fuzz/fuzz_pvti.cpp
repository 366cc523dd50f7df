// libFuzzer target: a .pvti and its pieces, read whole and as the region a
// rank would ask for. The input is the .pvti, then each piece file after a
// "\n--piece--\n" line, in the order of the Pieces' first mention of them.
#include <map>
#include <vector>

#include "fuzz_limits.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view input = lamina::fuzz::as_text(data, size);
  constexpr std::string_view kMarker = "\n--piece--\n";
  std::vector<std::string_view> parts;
  for (size_t start = 0;;) {
    const size_t end = input.find(kMarker, start);
    parts.push_back(input.substr(start, end == std::string_view::npos ? std::string_view::npos : end - start));
    if (end == std::string_view::npos) break;
    start = end + kMarker.size();
  }
  const auto read = [&](bool region) {
    const lamina::ReadParams params = lamina::fuzz::read_params();
    const lamina::PvtiLayout layout = lamina::read_pvti_layout(parts[0], "fuzz.pvti", params);
    std::map<std::string, size_t> index;
    for (const lamina::PvtiPiece& piece : layout.pieces) index.try_emplace(piece.path, index.size() + 1);
    const lamina::PieceReader read_piece = [&](const std::string& path) {
      const size_t n = index.at(path);
      if (n >= parts.size()) lamina::throw_bad_input(path, "no such piece in the fuzz input");
      return std::string(parts[n]);
    };
    // The region: the whole volume, or the upper half along the slowest axis with more than one sample.
    glm::ivec3 first(0), dims = layout.dims;
    for (int a = 2; region && a >= 0; --a)
      if (dims[a] > 1) {
        first[a] = dims[a] / 2;
        dims[a] -= first[a];
        break;
      }
    return lamina::read_pvti_region(layout, first, dims, params, read_piece);
  };
  lamina::fuzz::run([&] { return read(false); }, "fuzz.pvti: ");
  return lamina::fuzz::run([&] { return read(true); }, "fuzz.pvti: ");
}
