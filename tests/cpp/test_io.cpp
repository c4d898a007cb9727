// Mesh file I/O and soup welding: round trips, malformed input, atomic writes.
#include <dirent.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "lisse/core/errors.hpp"
#include "lisse/mesh/io.hpp"
#include "lisse/mesh/weld.hpp"
#include "test_corpus.hpp"

using lisse::IoError;
using lisse::MeshData;
namespace io = lisse::io;

namespace {

using lisse::test::corpusDir;
using lisse::test::corpusFiles;

std::vector<std::string> listDir(const std::string& dir) {
  std::vector<std::string> names;
  if (DIR* d = opendir(dir.c_str())) {
    while (dirent* e = readdir(d))
      if (std::strcmp(e->d_name, ".") && std::strcmp(e->d_name, "..")) names.push_back(e->d_name);
    closedir(d);
  }
  return names;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void spit(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

void expectSameData(const MeshData& a, const MeshData& b, const std::string& what) {
  SCOPED_TRACE(what);
  EXPECT_EQ(a.points, b.points);
  EXPECT_EQ(a.faceSizes, b.faceSizes);
  EXPECT_EQ(a.faceVertices, b.faceVertices);
  EXPECT_EQ(a.creaseVertices, b.creaseVertices);
  EXPECT_EQ(a.creaseSharpness, b.creaseSharpness);
  EXPECT_EQ(a.cornerVertices, b.cornerVertices);
  EXPECT_EQ(a.cornerSharpness, b.cornerSharpness);
  EXPECT_EQ(a.holeFaces, b.holeFaces);
  EXPECT_EQ(a.tags.boundary, b.tags.boundary);
  EXPECT_EQ(a.tags.fvarBoundary, b.tags.fvarBoundary);
  EXPECT_EQ(a.tags.creaseMethod, b.tags.creaseMethod);
  EXPECT_EQ(a.tags.triangleRule, b.tags.triangleRule);
  EXPECT_EQ(a.tags.unknown, b.tags.unknown);
  EXPECT_EQ(a.uvWidth, b.uvWidth);
  EXPECT_EQ(a.uvValues, b.uvValues);
  EXPECT_EQ(a.uvIndices, b.uvIndices);
}

// Same geometry and faces: positions and face corner positions (formats that carry no tags).
void expectSameGeometry(const MeshData& a, const MeshData& b) {
  EXPECT_EQ(a.points, b.points);
  EXPECT_EQ(a.faceSizes, b.faceSizes);
  EXPECT_EQ(a.faceVertices, b.faceVertices);
}

MeshData cube() {
  MeshData d;
  d.points = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1};
  d.faceSizes = {4, 4, 4, 4, 4, 4};
  d.faceVertices = {0, 3, 2, 1, 4, 5, 6, 7, 0, 1, 5, 4, 1, 2, 6, 5, 2, 3, 7, 6, 3, 0, 4, 7};
  return d;
}

// Expects an IoError whose message contains `part`.
void expectIoError(const std::function<void()>& f, const std::string& part) {
  try {
    f();
    ADD_FAILURE() << "no IoError; expected a message containing '" << part << "'";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find(part), std::string::npos)
        << "message: " << e.what() << "\nexpected to contain: " << part;
  }
}

void expectObjError(const std::string& text, const std::string& part) {
  SCOPED_TRACE(text);
  expectIoError([&] { io::parseObj(text, "m.obj"); }, part);
}

class TempDir : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/lisse_test_io_XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override {
    for (const std::string& n : listDir(dir_)) {
      std::string p = dir_ + "/" + n;
      if (std::remove(p.c_str()) != 0) rmdir(p.c_str());
    }
    rmdir(dir_.c_str());
  }
  std::string path(const std::string& name) const { return dir_ + "/" + name; }
  std::string dir_;
};

using IoFiles = TempDir;

}  // namespace

// ---------------------------------------------------------------- OBJ

TEST(Obj, ParsesCornerFormsNegativeIndicesAndUvs) {
  const std::string text =
      "# a comment\r\n"
      "v 0 0 0\r\nv 1 0 0 1.0\nv 1 1 0\nv 0 1 +0.5e0\n"
      "vt 0 0\nvt 1 0 0\nvt 1 1\nvt 0 1\n"
      "vn 0 0 1\n"
      "f 1/1/1 2/2/1 3/3/1\n"
      "f -4/-4 -2/-2 \\\n -1/-1\n";
  MeshData d = io::parseObj(text, "m.obj");
  EXPECT_EQ(d.points, (std::vector<double>{0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0.5}));
  EXPECT_EQ(d.faceSizes, (std::vector<int32_t>{3, 3}));
  EXPECT_EQ(d.faceVertices, (std::vector<int32_t>{0, 1, 2, 0, 2, 3}));
  EXPECT_EQ(d.uvWidth, 2);
  EXPECT_EQ(d.uvValues, (std::vector<double>{0, 0, 1, 0, 1, 1, 0, 1}));
  EXPECT_EQ(d.uvIndices, (std::vector<int32_t>{0, 1, 2, 0, 2, 3}));
  EXPECT_EQ(d.source, "m.obj");
}

TEST(Obj, VertexNormalFormHasNoUvs) {
  MeshData d = io::parseObj("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1//1 2//1 3//1\n", "m.obj");
  EXPECT_TRUE(d.uvIndices.empty());
  EXPECT_EQ(d.uvValues.size(), 2u);
  EXPECT_EQ(d.faceVertices, (std::vector<int32_t>{0, 1, 2}));
}

TEST(Obj, TagsAndWarnings) {
  const std::string text =
      "mtllib a.mtl\ng one\ng two\ns 1\nl 1 2\n"
      "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
      "f 1 2 3 4\nf 4 3 2 1\n"
      "t crease 2/1/0 0 1 2.5\n"
      "t crease 4/1/0 1 2 2 3 10\n"  // disjoint pairs, one sharpness for both
      "t crease 4/2/0 0 3 3 2 1 2\n"
      "t corner 2/1/0 0 2 3\n"
      "t corner 2/2/0 1 3 0.5 0.25\n"
      "t hole 1/0/0 1\n"
      "t interpolateboundary 1/0/0 1\n"
      "t facevaryinginterpolateboundary 1/0/0 4\n"
      "t creasemethod 0/0/1 chaikin\n"
      "t smoothtriangles 0/0/1 smooth\n"
      "t vertexedit 1/1/3 0 1.5 add P value\n"
      "t vertexedit  1/0/0 2\n"
      "t faceedit 0/0/0\n";
  std::vector<std::string> warnings;
  MeshData d = io::parseObj(text, "m.obj", &warnings);
  EXPECT_EQ(d.creaseVertices, (std::vector<int32_t>{0, 1, 1, 2, 2, 3, 0, 3, 3, 2}));
  EXPECT_EQ(d.creaseSharpness, (std::vector<double>{2.5, 10, 10, 1, 2}));
  EXPECT_EQ(d.cornerVertices, (std::vector<int32_t>{0, 2, 1, 3}));
  EXPECT_EQ(d.cornerSharpness, (std::vector<double>{3, 3, 0.5, 0.25}));
  EXPECT_EQ(d.holeFaces, (std::vector<int32_t>{1}));
  EXPECT_EQ(d.tags.boundary, lisse::Boundary::EdgeAndCorner);
  EXPECT_EQ(d.tags.fvarBoundary, lisse::FVarLinear::Boundaries);
  EXPECT_EQ(d.tags.creaseMethod, lisse::CreaseMethod::Chaikin);
  EXPECT_EQ(d.tags.triangleRule, lisse::TriangleRule::Smooth);
  EXPECT_EQ(d.tags.unknown,
            (std::vector<std::string>{"t vertexedit 1/1/3 0 1.5 add P value",
                                      "t vertexedit  1/0/0 2", "t faceedit 0/0/0"}));
  // One warning per kind of dropped content: l, vertexedit, faceedit (groups, smoothing groups
  // and materials carry no geometry and pass silently).
  EXPECT_EQ(warnings.size(), 3u);
  for (const std::string& w : warnings) EXPECT_EQ(w.rfind("m.obj:", 0), 0u) << w;

  // Options map both ways.
  for (int k = 0; k <= 2; ++k) {
    MeshData b = io::parseObj(
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nt interpolateboundary 1/0/0 " + std::to_string(k),
        "b.obj");
    lisse::Boundary want[] = {lisse::Boundary::None, lisse::Boundary::EdgeAndCorner,
                              lisse::Boundary::EdgeOnly};
    EXPECT_EQ(b.tags.boundary, want[k]);
    expectSameData(io::parseObj(io::formatObj(b), "c.obj"), b, "boundary option");
  }
}

TEST(Obj, CorpusShapesRoundTripExactly) {
  std::vector<std::string> files = corpusFiles();
  ASSERT_GE(files.size(), 100u) << "corpus not found at " << corpusDir();
  size_t withTags = 0, withUv = 0;
  for (const std::string& f : files) {
    MeshData a = io::readMesh(f);
    ASSERT_FALSE(a.points.empty()) << f;
    withTags += !a.creaseSharpness.empty() || !a.cornerSharpness.empty() || a.tags.boundary;
    withUv += !a.uvIndices.empty();
    MeshData b = io::parseObj(io::formatObj(a), f + " (written)");
    expectSameData(a, b, f);
  }
  EXPECT_GT(withTags, 50u);
  EXPECT_GT(withUv, 50u);
}

TEST(Obj, CorpusTagsMatchTheFiles) {
  MeshData d = io::readMesh(corpusDir() + "/catmark_chaikin1.obj");
  ASSERT_GE(d.creaseSharpness.size(), 2u);
  EXPECT_EQ(d.creaseVertices[0], 0);
  EXPECT_EQ(d.creaseVertices[1], 1);
  EXPECT_EQ(d.creaseSharpness[0], 5.0);
  EXPECT_EQ(d.tags.creaseMethod, lisse::CreaseMethod::Chaikin);
  MeshData h = io::readMesh(corpusDir() + "/catmark_square_hedit0.obj");
  EXPECT_FALSE(h.tags.unknown.empty());
}

TEST(Obj, MalformedInputNamesFileAndLine) {
  const std::string tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  expectObjError("", "m.obj:1: no vertices");
  expectObjError("# only a comment\n\n", "m.obj:2: no vertices");
  expectObjError("v 1 2\n", "m.obj:1: 'v' needs 3 coordinates");
  expectObjError("v 0 0 0\nv 1 x 0\n", "m.obj:2: bad vertex coordinate 'x'");
  expectObjError("v 0 0 0\nv 1 2e 0\n", "m.obj:2: bad vertex coordinate");
  expectObjError("v nan 0 0\n", "m.obj:1: vertex coordinate 'nan' is not finite");
  expectObjError("v 0 inf 0\n", "m.obj:1: vertex coordinate 'inf' is not finite");
  expectObjError("v 0 0 1e999\n", "m.obj:1:");
  expectObjError(tri + "f 1 2\n", "m.obj:4: face with 2 vertices");
  expectObjError(tri + "f 1 2 9\n", "m.obj:4: vertex index 9 out of range");
  expectObjError(tri + "f 0 1 2\n", "m.obj:4: vertex index 0");
  expectObjError(tri + "f -4 1 2\n", "m.obj:4: vertex index -4 out of range");
  expectObjError(tri + "f 1 2 3.5\n", "m.obj:4: bad vertex index");
  expectObjError(tri + "f 1/ 2 3\n", "m.obj:4: bad face corner");
  expectObjError(tri + "vt 0 0\nf 1/1 2 3\n", "m.obj:5: face mixes");
  expectObjError(tri + "vt 0 0\nf 1/1 2/1 3/1\nf 1 2 3\n", "m.obj:6: face has no texture");
  expectObjError(tri + "vt 0 0\nf 1 2 3\nf 1/1 2/1 3/1\n", "m.obj:6: face has texture");
  expectObjError(tri + "vt 0 0\nf 1/1 2/2 3/1\n", "m.obj:5: texture index 2 out of range");
  expectObjError(tri + "f 1 2 3\nt crease 2/1/0 0 1\n", "m.obj:5: tag 'crease' declares 2/1/0");
  expectObjError(tri + "f 1 2 3\nt crease 2/1/0 0 1 2 3\n", "m.obj:5: tag 'crease' declares");
  expectObjError(tri + "f 1 2 3\nt crease 1/1/0 0 2\n", "m.obj:5: tag 'crease' expects");
  expectObjError(tri + "f 1 2 3\nt crease 4/3/0 0 1 1 2 1 2 3\n", "m.obj:5: tag 'crease'");
  expectObjError(tri + "f 1 2 3\nt crease 2/1/0 0 -1 1\n", "m.obj:5: tag 'crease': vertex -1");
  expectObjError(tri + "f 1 2 3\nt crease 2/1/0 0 x 1\n", "m.obj:5: bad tag integer 'x'");
  expectObjError(tri + "f 1 2 3\nt crease 2/1/0 0 1 nan\n", "m.obj:5: tag float 'nan'");
  expectObjError(tri + "f 1 2 3\nt crease 2/1 0 1 1\n", "m.obj:5: tag 'crease': bad counts");
  expectObjError(tri + "f 1 2 3\nt crease\n", "m.obj:5: tag needs");
  expectObjError(tri + "f 1 2 3\nt crease 2/1/0 0 7 1\n", "m.obj:5: crease vertex 7 out of range");
  expectObjError(tri + "f 1 2 3\nt corner 1/1/0 3 1\n", "m.obj:5: corner vertex 3 out of range");
  expectObjError(tri + "f 1 2 3\nt hole 1/0/0 1\n", "m.obj:5: hole face 1 out of range");
  expectObjError(tri + "f 1 2 3\nt interpolateboundary 1/0/0 7\n",
                 "m.obj:5: interpolateboundary 7");
  expectObjError(tri + "f 1 2 3\nt creasemethod 0/0/1 foo\n", "m.obj:5: creasemethod 'foo'");
  expectObjError(tri + "f 1 2 3\nt smoothtriangles 1/0/0 1\n", "m.obj:5: tag 'smoothtriangles'");
  // Repeated vertices are the Mesh's business (TopologyError there), not the reader's.
  EXPECT_NO_THROW(io::parseObj(tri + "f 1 2 2\n", "m.obj"));
}

TEST(Obj, WriterRejectsInconsistentData) {
  MeshData d = cube();
  d.faceVertices.pop_back();
  EXPECT_THROW(io::formatObj(d), std::invalid_argument);
  d = cube();
  d.creaseVertices = {0, 1};
  EXPECT_THROW(io::formatObj(d), std::invalid_argument);
  d = cube();
  d.points[0] = NAN;
  EXPECT_THROW(io::formatObj(d), std::invalid_argument);
  d = cube();
  d.uvValues = {0, 0};
  d.uvIndices = {0};
  EXPECT_THROW(io::formatObj(d), std::invalid_argument);
}

// ---------------------------------------------------------------- files, all formats

TEST_F(IoFiles, RoundTripEveryFormat) {
  MeshData shapes[2] = {cube(), io::readMesh(corpusDir() + "/catmark_pawn.obj")};
  for (MeshData& s : shapes) {
    // Non-representable doubles check that text writers keep full precision.
    s.points[0] = 0.1;
    s.points[1] = 1.0 / 3.0;
  }
  for (const MeshData& s : shapes) {
    for (const char* ext : {".obj", ".OFF", ".ply"}) {
      for (bool binary : {false, true}) {
        std::string p = path(std::string("m") + ext);
        std::vector<std::string> warnings;
        io::writeMesh(p, s, binary, &warnings);
        MeshData r = io::readMesh(p);
        SCOPED_TRACE(std::string(ext) + (binary ? " binary" : " ascii"));
        EXPECT_EQ(r.source, p);
        if (std::string(ext) == ".obj") expectSameData(r, s, p);
        else expectSameGeometry(r, s);
      }
    }
  }
  EXPECT_EQ(listDir(dir_).size(), 3u);  // no temporary files left behind
}

TEST_F(IoFiles, StlRoundTripWeldsAndTriangulates) {
  MeshData c = cube();
  for (bool binary : {false, true}) {
    SCOPED_TRACE(binary ? "binary" : "ascii");
    std::string p = path("c.stl");
    std::vector<std::string> warnings;
    io::writeMesh(p, c, binary, &warnings);
    ASSERT_EQ(warnings.size(), 1u);  // fan triangulation
    EXPECT_NE(warnings[0].find("fan-triangulated"), std::string::npos);
    MeshData r = io::readMesh(p);
    EXPECT_EQ(r.points.size(), 24u);  // welded back to 8 vertices
    ASSERT_EQ(r.faceSizes, std::vector<int32_t>(12, 3));
    // Corner positions equal the fan triangulation of the input.
    size_t c0 = 0, t = 0;
    for (int32_t n : c.faceSizes) {
      for (int32_t k = 1; k + 1 < n; ++k, ++t)
        for (int j : {0, k, k + 1})
          for (int a = 0; a < 3; ++a) {
            size_t corner = 3 * t + (j == 0 ? 0 : j == k ? 1 : 2);
            EXPECT_EQ(r.points[3 * r.faceVertices[corner] + a],
                      c.points[3 * c.faceVertices[c0 + j] + a]);
          }
      c0 += n;
    }
    if (binary) {
      EXPECT_EQ(slurp(p).size(), 84u + 50u * 12u);
    }
  }
}

std::string binaryStl(const std::string& header, const std::vector<float>& tris, size_t cut = 0) {
  std::string b = header;
  b.resize(80, ' ');
  uint32_t n = static_cast<uint32_t>(tris.size() / 9);
  b.append(reinterpret_cast<const char*>(&n), 4);  // test host is little endian
  for (size_t t = 0; t < n; ++t) {
    float nrm[3] = {0, 0, 1};
    b.append(reinterpret_cast<const char*>(nrm), 12);
    b.append(reinterpret_cast<const char*>(&tris[9 * t]), 36);
    b.append(2, '\0');
  }
  return b.substr(0, b.size() - cut);
}

TEST_F(IoFiles, StlBinaryStartingWithSolidAndMalformed) {
  std::vector<float> tris = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
  spit(path("a.stl"), binaryStl("solid but binary", tris));
  MeshData d = io::readMesh(path("a.stl"));
  EXPECT_EQ(d.points.size(), 12u);
  EXPECT_EQ(d.faceVertices, (std::vector<int32_t>{0, 1, 2, 1, 3, 2}));

  spit(path("t.stl"), binaryStl("binary", tris, 7));
  expectIoError([&] { io::readMesh(path("t.stl")); }, path("t.stl") + ": truncated binary STL");
  spit(path("t.stl"), binaryStl("solid x", tris, 7));
  expectIoError([&] { io::readMesh(path("t.stl")); }, "truncated binary STL");
  spit(path("t.stl"), "xyz");
  expectIoError([&] { io::readMesh(path("t.stl")); }, "truncated binary STL");
  spit(path("t.stl"), "");
  expectIoError([&] { io::readMesh(path("t.stl")); }, path("t.stl") + ":1: empty file");
  tris[4] = NAN;
  spit(path("t.stl"), binaryStl("binary", tris));
  expectIoError([&] { io::readMesh(path("t.stl")); }, "(triangle 0): vertex coordinate is not");

  const std::string ascii =
      "solid s\nfacet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex 1 0 0\n"
      "  vertex 0 1 0\n endloop\nendfacet\n";
  spit(path("a.stl"), ascii + "endsolid s\n");
  EXPECT_EQ(io::readMesh(path("a.stl")).faceSizes, std::vector<int32_t>{3});
  spit(path("a.stl"), ascii);
  expectIoError([&] { io::readMesh(path("a.stl")); }, ":8: unexpected end of file");
  spit(path("a.stl"), "solid s\nfacet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex 1 x 0\n");
  expectIoError([&] { io::readMesh(path("a.stl")); }, ":5: bad vertex coordinate 'x'");
  spit(path("a.stl"), "solid s\nfacet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex 1 0 0\n"
                      " endloop\nendfacet\nendsolid\n");
  expectIoError([&] { io::readMesh(path("a.stl")); }, ":6: facet with 2 vertices");
  // A facet collapsed by welding is dropped with a warning.
  spit(path("a.stl"), ascii + "facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 0 0 0\n"
                              "vertex 1 0 0\nendloop\nendfacet\nendsolid s\n");
  std::vector<std::string> warnings;
  EXPECT_EQ(io::readMesh(path("a.stl"), &warnings).faceSizes, std::vector<int32_t>{3});
  EXPECT_EQ(warnings.size(), 1u);
}

TEST_F(IoFiles, OffVariantsAndMalformed) {
  spit(path("a.off"), "# comment\nCOFF\n4 2 0\n0 0 0 255 0 0\n1 0 0 1 2 3\n1 1 0 0 0 0\n"
                      "0 1 0 0 0 0\n3 0 1 2 255 0 0\n3 0 2 3\n");
  MeshData d = io::readMesh(path("a.off"));
  EXPECT_EQ(d.points, (std::vector<double>{0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0}));
  EXPECT_EQ(d.faceVertices, (std::vector<int32_t>{0, 1, 2, 0, 2, 3}));
  spit(path("a.off"), "OFF 3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  EXPECT_EQ(io::readMesh(path("a.off")).faceSizes, std::vector<int32_t>{3});

  auto bad = [&](const std::string& text, const std::string& part) {
    SCOPED_TRACE(text);
    spit(path("b.off"), text);
    expectIoError([&] { io::readMesh(path("b.off")); }, path("b.off") + part);
  };
  bad("", ":1: empty file");
  bad("PLY\n", ":1: expected an 'OFF' header");
  bad("OFF\n3 1 0\n0 0 0\n1 0 0\n", ":4: unexpected end of file: expected 3 vertices");
  bad("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n", ":5: unexpected end of file: expected 1 faces");
  bad("OFF\n3 1 0\n0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n", ":4: vertex coordinate 'nan'");
  bad("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n", ":6: face with 2 vertices");
  bad("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n", ":6: vertex index 3 out of range");
  bad("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n4 0 1 2\n", ":6: face declares 4 vertices");
  bad("OFF\nx 1 0\n", ":2: bad vertex count 'x'");
}

TEST_F(IoFiles, PlyForeignLayoutsAndMalformed) {
  // float xyz among other properties, a list property on vertices, an extra element, int counts.
  const std::string header =
      "ply\r\nformat ascii 1.0\r\ncomment hi\r\nelement vertex 3\r\nproperty uchar red\r\n"
      "property float x\r\nproperty list uchar int junk\r\nproperty double y\r\n"
      "property short z\r\nelement edge 1\r\nproperty int a\r\nproperty int b\r\n"
      "element face 1\r\nproperty list int uint vertex_index\r\nend_header\r\n";
  spit(path("a.ply"), header + "1 0.5 2 7 7 0 0\n2 1 0 0 0\n3 0 1 1 1 1\n0 1\n3 0 1 2\n");
  MeshData d = io::readMesh(path("a.ply"));
  EXPECT_EQ(d.points, (std::vector<double>{0.5, 0, 0, 1, 0, 0, 0, 1, 1}));
  EXPECT_EQ(d.faceVertices, (std::vector<int32_t>{0, 1, 2}));
  spit(path("a.ply"), header + "1 0.5 2 7 7 0 0\n2 1 0 0 0\n3 0 1 1 1 1\n0 1\n3 0 1\n");
  expectIoError([&] { io::readMesh(path("a.ply")); }, ":20: unexpected end of file (face 0 of 1)");
  spit(path("a.ply"), header + "1 0.5 2 7 7 0 0\n2 1 0 0 0\n3 0 1 1 1 1\n0 1\n3 0 1 3\n");
  expectIoError([&] { io::readMesh(path("a.ply")); }, ":20: vertex index 3");
  spit(path("a.ply"), header + "1 0.5 2 7 7 0 0\n2 1 0 abc 0\n3 0 1 1 1 1\n0 1\n3 0 1 2\n");
  expectIoError([&] { io::readMesh(path("a.ply")); }, ":17: bad number 'abc'");
  spit(path("a.ply"), header + "1 0.5 2 7 7 0 0\n2 nan 0 0 0\n3 0 1 1 1 1\n0 1\n3 0 1 2\n");
  expectIoError([&] { io::readMesh(path("a.ply")); }, ":17: vertex coordinate is not finite");
  spit(path("a.ply"), "ply\nformat ascii 1.0\nelement vertex 3\n");
  expectIoError([&] { io::readMesh(path("a.ply")); }, ":3: unexpected end of file in the header");
  spit(path("a.ply"), "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n1\n");
  expectIoError([&] { io::readMesh(path("a.ply")); }, "lacks one of the properties x, y, z");

  // Big-endian binary with float coordinates and a 2-vertex face.
  std::string be =
      "ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  const size_t bodyStart = be.size();
  auto f32 = [&](float f) {
    uint32_t u;
    std::memcpy(&u, &f, 4);
    for (int i = 3; i >= 0; --i) be.push_back(static_cast<char>((u >> (8 * i)) & 0xff));
  };
  auto i32 = [&](int32_t v) {
    for (int i = 3; i >= 0; --i) be.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
  };
  for (float x : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.5f, 0.f}) f32(x);
  be.push_back(3);
  i32(0), i32(1), i32(2);
  spit(path("b.ply"), be);
  d = io::readMesh(path("b.ply"));
  EXPECT_EQ(d.points, (std::vector<double>{0, 0, 0, 1, 0, 0, 0, 1.5, 0}));
  EXPECT_EQ(d.faceVertices, (std::vector<int32_t>{0, 1, 2}));
  spit(path("b.ply"), be.substr(0, be.size() - 2));
  expectIoError([&] { io::readMesh(path("b.ply")); },
                "byte offset " + std::to_string(bodyStart + 36 + 1 + 8) +
                    ": truncated binary data (face 0 of 1)");
  be[bodyStart + 36] = 2;
  spit(path("b.ply"), be);
  expectIoError([&] { io::readMesh(path("b.ply")); },
                "face with 2 vertices (at least 3 needed) (face 0 of 1)");
}

TEST_F(IoFiles, OpenErrorsAndExtensions) {
  expectIoError([&] { io::readMesh(path("missing.obj")); },
                "cannot open '" + path("missing.obj") + "': No such file or directory");
  expectIoError([&] { io::readMesh(path("m.xyz")); }, "accepted: .obj, .off, .ply, .stl");
  expectIoError([&] { io::writeMesh(path("m"), cube()); }, "accepted: .obj, .off, .ply, .stl");
  mkdir(path("d.obj").c_str(), 0700);
  expectIoError([&] { io::readMesh(path("d.obj")); }, "cannot read");
  rmdir(path("d.obj").c_str());
}

TEST_F(IoFiles, WritesAreAtomic) {
  // Into a folder that does not exist: an error, and nothing is created.
  std::string missing = path("no/such/dir/m.obj");
  expectIoError([&] { io::writeMesh(missing, cube()); }, "cannot open");
  EXPECT_TRUE(listDir(dir_).empty());

  // Inconsistent data: rejected before anything is written; the old file is untouched.
  std::string target = path("m.obj");
  spit(target, "old content");
  MeshData bad = cube();
  bad.faceSizes[0] = 5;
  EXPECT_THROW(io::writeMesh(target, bad), std::invalid_argument);
  EXPECT_EQ(slurp(target), "old content");

  // The final rename fails (the target is a non-empty folder): the temp file is removed.
  std::string folder = path("f.obj");
  mkdir(folder.c_str(), 0700);
  spit(folder + "/keep", "x");
  expectIoError([&] { io::writeMesh(folder, cube()); }, "cannot rename");
  EXPECT_EQ(listDir(dir_).size(), 2u);  // m.obj and f.obj only
  std::remove((folder + "/keep").c_str());

  // Tags dropped by formats that cannot hold them are reported.
  MeshData tagged = cube();
  tagged.creaseVertices = {0, 1};
  tagged.creaseSharpness = {2};
  std::vector<std::string> warnings;
  io::writeMesh(path("t.off"), tagged, false, &warnings);
  EXPECT_EQ(warnings.size(), 1u);
}

// ---------------------------------------------------------------- weld

TEST(Weld, ExactMergesIdenticalPointsOnly) {
  std::vector<double> c = {0, 0, 0, 1, 0, 0, 0, 0, 0, 1e-12, 0, 0, -0.0, 0, 0, 1, 0, 0};
  lisse::WeldResult r = lisse::weldCorners(c, 0.0);
  EXPECT_EQ(r.faceVertices, (std::vector<int32_t>{0, 1, 0, 2, 0, 1}));
  EXPECT_EQ(r.points, (std::vector<double>{0, 0, 0, 1, 0, 0, 1e-12, 0, 0}));
}

TEST(Weld, ToleranceMergesNearPointsIntoTheFirstComer) {
  const double tol = 1e-3;
  std::vector<double> c = {
      5, 5, 5,                  // 0: kept
      5 + 0.9e-3, 5, 5,         // joins 0
      5 + 1.8e-3, 5, 5,         // 1.8e-3 from 0 and 0.9e-3 from a non-representative: new
      5 + 2e-3, 5, 5,           // 0.2e-3 from the previous new point: joins it
      -7, 2, 1e6,               // far away: new
      5, 5 + 0.5e-3, 5 - 0.5e-3 // within 0.71e-3 of 0: joins 0
  };
  lisse::WeldResult r = lisse::weldCorners(c, tol);
  EXPECT_EQ(r.faceVertices, (std::vector<int32_t>{0, 0, 1, 1, 2, 0}));
  EXPECT_EQ(r.points, (std::vector<double>{5, 5, 5, 5 + 1.8e-3, 5, 5, -7, 2, 1e6}));
  // Points straddling cell boundaries at many scales still merge.
  std::vector<double> g;
  for (int i = 0; i < 1000; ++i) {
    double x = i * 0.37, y = -i * 1.3, z = i * 1e5;
    g.insert(g.end(), {x, y, z, x + 0.6 * tol, y - 0.6 * tol, z + 0.4 * tol});
  }
  lisse::WeldResult w = lisse::weldCorners(g, tol);
  EXPECT_EQ(w.points.size(), 3000u);
  for (int i = 0; i < 1000; ++i) EXPECT_EQ(w.faceVertices[2 * i], w.faceVertices[2 * i + 1]);
  EXPECT_THROW(lisse::weldCorners({0, 0}, 0), std::invalid_argument);
  EXPECT_THROW(lisse::weldCorners({0, 0, 0}, -1), std::invalid_argument);
  EXPECT_THROW(lisse::weldCorners({0, NAN, 0}, 0), std::invalid_argument);
}
