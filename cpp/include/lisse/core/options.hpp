#pragma once
/// Subdivision option words shared by files (OBJ tags), the kernels and the bindings.
/// The textual forms are the kebab-case words of the Python API.
#include <optional>
#include <string>
#include <vector>

namespace lisse {

/// How boundary vertices are interpolated (OpenSubdiv's Sdc::Options::VtxBoundaryInterpolation).
enum class Boundary { None, EdgeOnly, EdgeAndCorner };
/// How edge sharpness decays per level (Sdc::Options::CreasingMethod).
enum class CreaseMethod { Uniform, Chaikin };
/// Weights for triangles under Catmull-Clark (Sdc::Options::TriangleSubdivision).
enum class TriangleRule { CatmullClark, Smooth };
/// Face-varying linear interpolation (Sdc::Options::FVarLinearInterpolation).
enum class FVarLinear { None, CornersOnly, CornersPlus1, CornersPlus2, Boundaries, All };

/// Parse / print the option words. Parsing throws std::invalid_argument listing the accepted
/// words, prefixed by `what` (the argument's name).
Boundary parseBoundary(const std::string& word, const std::string& what = "boundary");
CreaseMethod parseCreaseMethod(const std::string& word, const std::string& what = "crease_method");
TriangleRule parseTriangleRule(const std::string& word, const std::string& what = "triangle_rule");
FVarLinear parseFVarLinear(const std::string& word, const std::string& what = "fvar_interpolation");
std::string toString(Boundary);
std::string toString(CreaseMethod);
std::string toString(TriangleRule);
std::string toString(FVarLinear);

/// The scheme words a file may state: "catmull-clark", "loop", "bilinear", "none".
std::string parseSchemeTag(const std::string& word, const std::string& what = "scheme");

/// Subdivision options read from a file's tags; an option the file does not give stays empty.
struct MeshTags {
  std::optional<Boundary> boundary;          ///< `t interpolateboundary` (0 none, 1 e&c, 2 edge)
  std::optional<FVarLinear> fvarBoundary;    ///< `t facevaryinginterpolateboundary` 0..5
  std::optional<CreaseMethod> creaseMethod;  ///< `t creasemethod` normal | chaikin
  std::optional<TriangleRule> triangleRule;  ///< `t smoothtriangles` catmark | smooth
  /// The subdivision scheme a file states (USD's subdivisionScheme; OBJ has no such tag): one of
  /// kSchemeWords. Kept as a word because "none" (plain polygons) is no subdiv::Scheme.
  std::optional<std::string> scheme;
  std::vector<std::string> unknown;          ///< other `t ...` lines, verbatim, kept for writing
};

}  // namespace lisse
