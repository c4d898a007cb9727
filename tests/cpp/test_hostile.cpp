// Hostile input against the core: counts that overflow or exceed the file, nesting deeper than
// any stack, pow with negative bases, and the one memory limit. Each case once crashed, hung,
// allocated gigabytes or answered wrongly (issue 13).
#include <gtest/gtest.h>
#include <pthread.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "../../cpp/src/mesh/io_common.hpp"
#include "lisse/core/errors.hpp"
#include "lisse/core/interrupt.hpp"
#include "lisse/core/memory.hpp"
#include "lisse/core/progress.hpp"
#include "lisse/implicit/eval.hpp"
#include "lisse/implicit/tape.hpp"
#include "lisse/mesh/io.hpp"
#include "lisse/schemes/schemes.hpp"
#include "lisse/subdiv/plan.hpp"
#include "lisse/subdiv/subdivide.hpp"
#include "test_meshes.hpp"

namespace {

using lisse::IoError;
using lisse::test::cube;
namespace core = lisse::core;
namespace io = lisse::io;

std::string ioMessage(const std::function<void()>& f) {
  try {
    f();
  } catch (const IoError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no IoError";
  return "";
}

TEST(HostileFiles, ObjTagCountsThatWrapAreRefused) {
  // The sum of the three counts wrapped to the number of words, then indexed past them.
  const std::string text =
      "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nt x 2/9223372036854775807/9223372036854775807\n";
  const std::string msg = ioMessage([&] { io::parseObj(text, "t.obj"); });
  EXPECT_NE(msg.find("t.obj:5: tag 'x'"), std::string::npos) << msg;
  EXPECT_THROW(io::parseObj("v 0 0 0\nt crease 9223372036854775807/1/0 0 1 2\n", "t.obj"),
               IoError);
}

TEST(HostileFiles, PlyCountsAreCheckedAgainstTheBody) {
  for (const char* count : {"100000000", "2147483647"}) {
    const std::string text = std::string("ply\nformat ascii 1.0\nelement vertex ") + count +
                             "\nproperty float x\nproperty float y\nproperty float z\n"
                             "element face 0\nproperty list uchar int vertex_indices\n"
                             "end_header\n0 0 0\n";
    lisse::io::detail::Warnings warn(nullptr);
    const std::string msg = ioMessage([&] { io::detail::parsePly(text, "h.ply", warn); });
    EXPECT_NE(msg.find("h.ply: the header declares"), std::string::npos) << msg;
  }
  // Binary: 12 bytes per vertex; 2 vertices declared, 1 present.
  std::string bin = "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\n"
                    "property float y\nproperty float z\nend_header\n";
  bin += std::string(12, '\0');
  lisse::io::detail::Warnings warn(nullptr);
  EXPECT_NE(ioMessage([&] { io::detail::parsePly(bin, "b.ply", warn); }).find("body has 12"),
            std::string::npos);
  // An element without properties is not read however large its count.
  const std::string empty = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                            "property float y\nproperty float z\nelement nothing 2000000000\n"
                            "end_header\n0 0 0\n1 0 0\n0 1 0\n";
  EXPECT_EQ(io::detail::parsePly(empty, "e.ply", warn).points.size(), 9u);
}

TEST(HostileFiles, OffAndStlCountsAreCheckedAgainstTheFile) {
  // (nothing is reserved beyond what the bytes can hold; reading stops at the end of the file)
  const std::string msg = ioMessage([] { io::detail::parseOff("OFF\n100000000 1 0\n0 0 0\n", "c.off"); });
  EXPECT_NE(msg.find("c.off:3: unexpected end of file: expected 100000000 vertices, found 1"),
            std::string::npos) << msg;
  std::string stl(84, '\0');
  stl[80] = '\xff';
  stl[81] = '\xff';
  stl[82] = '\xff';
  stl[83] = '\x7f';  // 2^31 - 1 triangles in an 84-byte file
  lisse::io::detail::Warnings warn(nullptr);
  EXPECT_NE(ioMessage([&] { io::detail::parseStl(stl, "c.stl", warn); }).find("truncated"),
            std::string::npos);
}

// Runs f on a thread with a stack of `bytes`.
void onSmallStack(size_t bytes, void (*f)()) {
  pthread_attr_t attr;
  pthread_attr_init(&attr);
  pthread_attr_setstacksize(&attr, bytes);
  pthread_t t;
  ASSERT_EQ(pthread_create(&t, &attr, [](void* p) -> void* {
              reinterpret_cast<void (*)()>(p)();
              return nullptr;
            }, reinterpret_cast<void*>(f)), 0);
  pthread_join(t, nullptr);
  pthread_attr_destroy(&attr);
}

bool deepNestingRefused = false;

void compileDeepNesting() {
  for (const char* open : {"(", "-", "sqrt("}) {
    std::string text;
    for (int i = 0; i < 10000; ++i) text += open;
    text += "x";
    if (open[0] != '-')
      for (int i = 0; i < 10000; ++i) text += ")";
    try {
      lisse::implicit::compile(text, "xy");
      return;
    } catch (const std::invalid_argument& e) {
      if (std::string(e.what()).find("nested too deeply") == std::string::npos) return;
    }
  }
  deepNestingRefused = true;
}

TEST(HostileExpressions, NestingIsBoundedOnAnyStack) {
  deepNestingRefused = false;
  compileDeepNesting();  // the main thread's stack
  EXPECT_TRUE(deepNestingRefused);
  for (size_t stack : {size_t(256) << 10, size_t(128) << 10}) {
    deepNestingRefused = false;
    onSmallStack(stack, compileDeepNesting);
    EXPECT_TRUE(deepNestingRefused) << stack;
  }
  // Moderate nesting still compiles, powers chain to the right.
  std::string ok;
  for (int i = 0; i < 300; ++i) ok += "(";
  ok += "x";
  for (int i = 0; i < 300; ++i) ok += ")";
  EXPECT_NO_THROW(lisse::implicit::compile(ok + " + x^y^x^y", "xy"));
}

TEST(HostileExpressions, PowEnclosesNegativeBasesWithIntegerExponents) {
  auto tape = lisse::implicit::compile("x^y", "xy");
  const double lo[2] = {-2, -2}, hi[2] = {2, 2};
  double l, h;
  uint8_t flag = 0;
  lisse::implicit::evalIntervals(*tape, lo, hi, 1, &l, &h, &flag);
  EXPECT_EQ(flag, 1);  // undefined for non-integer exponents of negative bases
  // every value pow gives at an integer exponent: (-2)^1 = -2, (-2)^2 = 4, (-0.5)^-1 = -2 ...
  for (double x : {-2.0, -1.0, -0.5, -0.25, 0.0, 0.5, 2.0})
    for (double y : {-2.0, -1.0, 0.0, 1.0, 2.0}) {
      const double v = std::pow(x, y);
      if (std::isfinite(v)) {
        EXPECT_LE(l, v) << x << "^" << y;
        EXPECT_GE(h, v) << x << "^" << y;
      }
    }
  // A negative base with only non-integer exponents has no values: anything goes, flagged NaN
  const double lo2[2] = {-3, 0.25}, hi2[2] = {-1, 0.75};
  flag = 0;
  lisse::implicit::evalIntervals(*tape, lo2, hi2, 1, &l, &h, &flag);
  EXPECT_EQ(flag, lisse::implicit::kUndefined | lisse::implicit::kNowhere);  // NaN throughout
  // Entirely negative base, exponents [2, 3]: values 1..27 (even) and -27..-1 (odd).
  const double lo3[2] = {-3, 2}, hi3[2] = {-1, 3};
  lisse::implicit::evalIntervals(*tape, lo3, hi3, 1, &l, &h, &flag);
  EXPECT_LE(l, -27);
  EXPECT_GE(h, 9);
  EXPECT_TRUE(std::isfinite(l) && std::isfinite(h));
}

TEST(HostileExpressions, ZeroTimesOverflowIsFlagged) {
  auto tape = lisse::implicit::compile("0*exp(x) + y", "xy");
  const double lo[2] = {700, 0}, hi[2] = {720, 0};
  double l, h;
  uint8_t flag = 0;
  lisse::implicit::evalIntervals(*tape, lo, hi, 1, &l, &h, &flag);
  const double p[2] = {715, 0};
  double v;
  lisse::implicit::evalPoints(*tape, p, 1, &v);
  EXPECT_TRUE(std::isnan(v));  // 0 * inf in doubles
  EXPECT_EQ(flag, 1);          // so the box is not claimed defined
  EXPECT_LE(l, 0);
  EXPECT_GE(h, 0);
}

TEST(MemoryLimit, OneLimitSetOnceNamesEstimateAndLimit) {
  const int64_t before = core::memoryLimit();
  EXPECT_GT(before, 0);
  core::setMemoryLimit(1 << 20);
  EXPECT_EQ(core::memoryLimit(), 1 << 20);
  try {
    core::checkMemory(int64_t(3) << 30, "a grid", "; use fewer cells");
    ADD_FAILURE() << "no refusal";
  } catch (const core::MemoryLimitError& e) {
    EXPECT_STREQ(e.what(), "a grid needs about 3.00 GiB, more than the memory limit of 1.0 MiB; "
                           "use fewer cells");
    EXPECT_EQ(e.estimate(), int64_t(3) << 30);
    EXPECT_EQ(e.limit(), 1 << 20);
  }
  // Readers: the file's size is a request too.
  core::setMemoryLimit(0);
  EXPECT_EQ(core::memoryLimit(), before);
  EXPECT_THROW(core::setMemoryLimit(-1), std::invalid_argument);
  EXPECT_EQ(core::parseMemoryLimit("512M"), int64_t(512) << 20);
  EXPECT_EQ(core::parseMemoryLimit("2g"), int64_t(2) << 30);
  EXPECT_EQ(core::parseMemoryLimit("123"), 123);
  EXPECT_GT(core::parseMemoryLimit("50%"), 0);
  for (const char* bad : {"", "-5", "5X", "0", "101%", "99999999999999999999"})
    EXPECT_THROW(core::parseMemoryLimit(bad), std::invalid_argument) << bad;
  EXPECT_EQ(core::saturatingMul(int64_t(1) << 40, int64_t(1) << 40), INT64_MAX);
}

TEST(Interrupt, AStopRequestEndsTheKernels) {
  using lisse::subdiv::Options;
  Options o;
  core::requestInterrupt();
  EXPECT_THROW(lisse::subdiv::subdivide(cube(), o, 2), core::Interrupted);
  EXPECT_THROW(lisse::subdiv::Plan(cube(), o, 2), core::Interrupted);
  EXPECT_THROW(lisse::schemes::subdivide(cube(), lisse::schemes::Scheme::DooSabin, 2, {}),
               core::Interrupted);
  core::clearInterrupt();
  EXPECT_EQ(lisse::subdiv::subdivide(cube(), o, 2).numFaces(), 96);
}

TEST(Progress, ReportsOnlyOnTheOwnerMonotoneEndingAtTotal) {
  std::vector<std::pair<int64_t, int64_t>> seen;
  const std::thread::id owner = std::this_thread::get_id();
  bool elsewhere = false;
  core::Progress p(
      [&](int64_t done, int64_t total) {
        elsewhere |= std::this_thread::get_id() != owner;
        seen.emplace_back(done, total);
      },
      std::chrono::milliseconds(0));
  p.addTotal(4000);
  std::vector<std::thread> workers;
  for (int t = 0; t < 3; ++t)
    workers.emplace_back([&] {
      for (int i = 0; i < 1000; ++i) p.advance(1);  // workers only count
    });
  for (int i = 0; i < 1000; ++i) p.advance(1);  // the owner counts and reports
  for (auto& w : workers) w.join();
  p.finish();
  EXPECT_FALSE(elsewhere);
  ASSERT_FALSE(seen.empty());
  for (size_t i = 0; i < seen.size(); ++i) {
    EXPECT_LE(seen[i].first, seen[i].second);
    if (i) EXPECT_LE(seen[i - 1].first, seen[i].first);
  }
  EXPECT_EQ(seen.back(), std::make_pair(int64_t(4000), int64_t(4000)));
}

TEST(Progress, KernelsTickTheCurrentProgress) {
  int64_t last = 0, reports = 0;
  core::Progress p([&](int64_t done, int64_t) { last = done, ++reports; },
                   std::chrono::milliseconds(0));
  {
    core::ProgressScope scope(&p);
    lisse::subdiv::Options o;
    lisse::subdiv::subdivide(cube(), o, 3);
  }
  EXPECT_EQ(core::currentProgress(), nullptr);
  EXPECT_GT(p.total(), 0);
  EXPECT_EQ(p.done(), p.total());
  EXPECT_EQ(p.total(), 4 + 16 + 64);  // each level weighs four times its parent
  p.finish();
  EXPECT_EQ(last, p.total());
}

}  // namespace

namespace {

TEST(HostileExpressions, DivisionOfInfiniteBoundsKeepsItsInfiniteSide) {
  // Found by fuzz_expression: [490000*222, inf] / [-inf, -1.0000125] lost -inf (inf/inf = NaN
  // dropped by min), so f(700, -1) = -1.146e8 fell below the enclosure's -1.088e8.
  const std::string text = "x*x^x^ x^ y^y^ -08*222/- x^  x^y";
  auto tape = lisse::implicit::compile(text, "xy");
  const double lo[2] = {700, -2}, hi[2] = {720, 2}, p[2] = {700, -1};
  double l, h, v;
  lisse::implicit::evalIntervals(*tape, lo, hi, 1, &l, &h);
  lisse::implicit::evalPoints(*tape, p, 1, &v);
  EXPECT_NEAR(v, -114613557.27985072, 1.0);
  EXPECT_LE(l, v);
  EXPECT_GE(h, v);
  // the bare division, every sign of infinite corners
  auto q = lisse::implicit::compile("(exp(x) + 1e8) / (-exp(y) - 1)", "xy");
  const double qlo[2] = {700, 700}, qhi[2] = {720, 720}, qp[2] = {709, 700};
  lisse::implicit::evalIntervals(*q, qlo, qhi, 1, &l, &h);
  lisse::implicit::evalPoints(*q, qp, 1, &v);
  EXPECT_TRUE(std::isfinite(v));
  EXPECT_LE(l, v);
  EXPECT_GE(h, v);
}

}  // namespace
