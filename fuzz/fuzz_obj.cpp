// libFuzzer target: OBJ text with OpenSubdiv's `t` tags (lisse::io::parseObj).
#include "fuzz_mesh_common.hpp"
#include "lisse/mesh/io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return lisse::fuzz::runMeshTarget(data, size, [](std::string_view text) {
    std::vector<std::string> warnings;
    return lisse::io::parseObj(std::string(text), "fuzz.obj", &warnings);
  });
}
