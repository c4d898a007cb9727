// libFuzzer target: STL, ASCII and binary, welded on read (lisse::io::detail::parseStl).
#include "fuzz_mesh_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return lisse::fuzz::runMeshTarget(data, size, [](std::string_view text) {
    std::vector<std::string> warnings;
    lisse::io::detail::Warnings warn(&warnings);
    return lisse::io::detail::parseStl(text, "fuzz.stl", warn);
  });
}
