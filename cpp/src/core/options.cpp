#include "lisse/core/options.hpp"

#include <stdexcept>

namespace lisse {
namespace {

// One table per enum: the words in enum order, so parse and print cannot disagree.
template <typename Enum, size_t N>
Enum parseWord(const std::string& word, const std::string& what, const char* const (&words)[N]) {
  for (size_t i = 0; i < N; ++i)
    if (word == words[i]) return static_cast<Enum>(i);
  std::string accepted;
  for (size_t i = 0; i < N; ++i) accepted += (i ? ", '" : "'") + std::string(words[i]) + "'";
  throw std::invalid_argument(what + ": unknown value '" + word + "'; accepted: " + accepted);
}

const char* const kBoundary[] = {"none", "edge-only", "edge-and-corner"};
const char* const kCrease[] = {"uniform", "chaikin"};
const char* const kTriangle[] = {"catmull-clark", "smooth"};
const char* const kFVar[] = {"none", "corners-only", "corners-plus1", "corners-plus2", "boundaries",
                             "all"};
const char* const kSchemeTag[] = {"catmull-clark", "loop", "bilinear", "none"};

}  // namespace

Boundary parseBoundary(const std::string& w, const std::string& what) {
  return parseWord<Boundary>(w, what, kBoundary);
}
CreaseMethod parseCreaseMethod(const std::string& w, const std::string& what) {
  return parseWord<CreaseMethod>(w, what, kCrease);
}
TriangleRule parseTriangleRule(const std::string& w, const std::string& what) {
  return parseWord<TriangleRule>(w, what, kTriangle);
}
FVarLinear parseFVarLinear(const std::string& w, const std::string& what) {
  return parseWord<FVarLinear>(w, what, kFVar);
}
std::string parseSchemeTag(const std::string& w, const std::string& what) {
  return kSchemeTag[parseWord<int>(w, what, kSchemeTag)];
}
std::string toString(Boundary v) { return kBoundary[static_cast<int>(v)]; }
std::string toString(CreaseMethod v) { return kCrease[static_cast<int>(v)]; }
std::string toString(TriangleRule v) { return kTriangle[static_cast<int>(v)]; }
std::string toString(FVarLinear v) { return kFVar[static_cast<int>(v)]; }

}  // namespace lisse
