// libFuzzer target: OFF text (lisse::io::detail::parseOff); what it reads is written
// (formatOff) and read back as the same data.
#include "fuzz_mesh_common.hpp"

namespace {
lisse::MeshData parse(std::string_view text) { return lisse::io::detail::parseOff(text, "fuzz.off"); }
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return lisse::fuzz::runMeshTarget(data, size, parse, [](const lisse::MeshData& d) {
    lisse::fuzz::exactRoundTrip(d, lisse::io::detail::formatOff, parse, "OFF");
  });
}
