// libFuzzer target: OBJ text with OpenSubdiv's `t` tags (lisse::io::parseObj); what it reads is
// written (formatObj) and read back as the same data.
#include "fuzz_mesh_common.hpp"
#include "lisse/mesh/io.hpp"

namespace {
lisse::MeshData parse(std::string_view text) {
  std::vector<std::string> warnings;
  return lisse::io::parseObj(std::string(text), "fuzz.obj", &warnings);
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return lisse::fuzz::runMeshTarget(data, size, parse, [](const lisse::MeshData& d) {
    lisse::fuzz::exactRoundTrip(d, lisse::io::detail::formatObjTo, parse, "OBJ");
  });
}
