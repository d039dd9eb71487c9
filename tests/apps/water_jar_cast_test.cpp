// The refractive example a new user casts: `anamorph optimize` on the water
// jar, `anamorph sculpt` on what it writes, `anamorph fab` on the sculpture.
// Nothing is torn behind the jar, so the sculpture is closed and the foundry
// gets a valid solid without an alpha wrap.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <string>

#include "run_command.h"
#include "test_support.h"

namespace anamorph::apps {
namespace {

namespace fs = std::filesystem;
using testing::RunAnamorph;

double SecondsOf(const std::function<void()>& run) {
  const auto t0 = std::chrono::steady_clock::now();
  run();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

TEST(WaterJarCast, OptimisedSculptureCastsWithoutAlphaWrap) {
  const fs::path dir = test_support::EmptyOutputDir("water_jar_cast", "optimised");
  const fs::path optimised = dir / "optimised", sculpted = dir / "sculpted", cast = dir / "cast";
  // Small renders and budget keep it to seconds: whether it casts depends on
  // the surface, not the render size, and sculpt measures the agreement again.
  testing::CommandResult r;
  const double optimize_s = SecondsOf([&] {
    r = RunAnamorph("optimize " + test_support::ExampleInstallation("water-jar").string() + " --out " +
                    optimised.string() + " --budget 12 --size 96 --quiet");
  });
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const double sculpt_s = SecondsOf([&] {
    r = RunAnamorph("sculpt " + (optimised / "installation.json").string() + " --out " + sculpted.string() +
                    " --width 128 --height 128 --quiet");
  });
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json sculpt = test_support::ReadJsonFile(sculpted / "summary.json");
  EXPECT_GE(sculpt["verification"]["agreement"].get<double>(), 0.9) << sculpt["verification"].dump();
  EXPECT_TRUE(sculpt["faces"]["closed"].get<bool>()) << sculpt["faces"].dump();

  const double fab_s = SecondsOf([&] {
    r = RunAnamorph("fab " + (sculpted / "sculpture.ply").string() + " --out " + cast.string() +
                    " --no-images --formats stl --quiet");
  });
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json report = test_support::ReadJsonFile(cast / "report.json");
  EXPECT_TRUE(report["input"]["valid_solid"].get<bool>()) << report["input"]["problems"].dump();
  EXPECT_TRUE(report["output"]["valid_solid"].get<bool>()) << report["output"]["problems"].dump();
  EXPECT_FALSE(report["repair"]["alpha_wrapped"].get<bool>()) << report["repair"].dump();
  // The issue asks for <= 30 s of fab; timed here, not asserted (shared cores).
  std::printf("optimize %.1f s, sculpt %.1f s, fab %.1f s\n", optimize_s, sculpt_s, fab_s);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace anamorph::apps
