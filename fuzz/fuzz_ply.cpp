// libFuzzer target: PLY, ASCII and binary of either byte order (lisse::io::detail::parsePly);
// what it reads is written as ASCII and as binary PLY and read back as the same data.
#include "fuzz_mesh_common.hpp"

namespace {
lisse::MeshData parse(std::string_view text) {
  std::vector<std::string> warnings;
  lisse::io::detail::Warnings warn(&warnings);
  return lisse::io::detail::parsePly(text, "fuzz.ply", warn);
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return lisse::fuzz::runMeshTarget(data, size, parse, [](const lisse::MeshData& d) {
    for (bool binary : {false, true})
      lisse::fuzz::exactRoundTrip(
          d, [&](const lisse::MeshData& m, std::string& out) {
            lisse::io::detail::formatPly(m, binary, out);
          },
          parse, binary ? "binary PLY" : "ASCII PLY");
  });
}
