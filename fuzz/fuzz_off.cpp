// libFuzzer target: OFF text (lisse::io::detail::parseOff).
#include "fuzz_mesh_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return lisse::fuzz::runMeshTarget(data, size, [](std::string_view text) {
    return lisse::io::detail::parseOff(text, "fuzz.off");
  });
}
