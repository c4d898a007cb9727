// libFuzzer target: STL, ASCII and binary, welded on read (lisse::io::detail::parseStl); what it
// reads is written as ASCII STL and read back as the same triangles (STL is a soup: compared
// corner by corner, as welding may renumber and drops facets that collapse).
#include "fuzz_mesh_common.hpp"

namespace {
lisse::MeshData parse(std::string_view text) {
  std::vector<std::string> warnings;
  lisse::io::detail::Warnings warn(&warnings);
  return lisse::io::detail::parseStl(text, "fuzz.stl", warn);
}

// Corner coordinates face by face.
std::vector<double> soup(const lisse::MeshData& d) {
  std::vector<double> s;
  for (int32_t v : d.faceVertices) s.insert(s.end(), &d.points[3 * v], &d.points[3 * v] + 3);
  return s;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return lisse::fuzz::runMeshTarget(data, size, parse, [](const lisse::MeshData& d) {
    for (int32_t n : d.faceSizes)
      if (n != 3) return;  // written fan-triangulated: another soup
    std::vector<std::string> warnings;
    lisse::io::detail::Warnings warn(&warnings);
    std::string out;
    lisse::io::detail::formatStl(d, false, out, warn, "fuzz.stl");
    const lisse::MeshData back = parse(out);
    if (back.faceSizes != d.faceSizes || soup(back) != soup(d))
      lisse::fuzz::violated("STL: the triangles read back differ from the triangles written");
  });
}
