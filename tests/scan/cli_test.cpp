// `anamorph scan` as a user runs it: exit codes, messages, what is written.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace {
namespace fs = std::filesystem;

struct Outcome {
  int exit_code = -1;
  std::string err;
};

// Runs the program with `arguments` (through /bin/sh), stderr captured.
Outcome Anamorph(const std::string& arguments, const fs::path& dir) {
  const fs::path err = dir / "stderr.txt";
  const std::string cmd = std::string("'") + ANAMORPH_PROGRAM + "' " + arguments + " > /dev/null 2> '" + err.string() + "'";
  const int status = std::system(cmd.c_str());
  Outcome r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(err);
  std::stringstream ss;
  ss << in.rdbuf();
  r.err = ss.str();
  fs::remove(err);
  return r;
}

fs::path TempDir(const std::string& name) {
  const fs::path d = fs::path(ANAMORPH_BINARY_DIR) / "test_out" / "scan_cli" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void WriteText(const fs::path& p, const std::string& s) { std::ofstream(p) << s; }

TEST(ScanCommand, BadInputExitsOneWithAMessageAndWritesNothing) {
  const fs::path d = TempDir("bad");
  WriteText(d / "empty.ply", "");
  WriteText(d / "scan.abc", "1 2 3\n");
  WriteText(d / "nan.xyz", "1 2 3\n4 nan 6\n");
  fs::create_directories(d / "model" / "sparse");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"scan '" + (d / "empty.ply").string() + "'", "is empty"},
      {"scan '" + (d / "scan.abc").string() + "'", "unknown format '.abc'"},
      {"scan '" + (d / "nan.xyz").string() + "'", "point 1 has a NaN"},
      {"scan photos '" + d.string() + "' --model-dir '" + (d / "model").string() + "' --marker-size 0 --die-diameter 300",
       "holds no model"},
      {"scan photos '" + d.string() + "' --matcher bogus", "photos.matcher = 'bogus': must be exhaustive, sequential or vocab_tree"},
      {"scan photos '" + d.string() + "' --camera-model PINHOLE --camera-params 1000,800,600",
       "camera model PINHOLE takes 4 comma-separated parameters, not 3"},
      {"scan photos '" + d.string() + "' --max-scale-error 0", "photos.max_scale_error = 0: must be between 0 and 1"},
      {"scan photos '" + d.string() + "' --max-features 10", "photos.max_features = 10: must be from 256 to 100000"}};
  for (const auto& [args, expected] : cases) {
    const Outcome r = Anamorph(args + " --out '" + (d / "out").string() + "'", d);
    EXPECT_EQ(r.exit_code, 1) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(expected), std::string::npos) << args << "\n" << r.err;
    EXPECT_FALSE(fs::exists(d / "out")) << args;
  }
  int entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(d)) ++entries;
  EXPECT_EQ(entries, 4);  // the three files and the model folder: no staging folder left
}

TEST(ScanCommand, SimulatedScansWithMarkersOnOneThread) {
  const fs::path d = TempDir("markers");
  // A plain ring: only the markers fix the rotation about the axis. At the
  // default 0.2 mm noise and 100k points a scan the marker-led registration
  // leaves 0.015 mm between the sectors along the normal and the model's
  // normals read 0.12 deg off the truth (slope standard error 0.127 deg): it is
  // rightly refused. At 0.1 mm noise they read 0.023 deg (0.034 deg).
  const Outcome sim = Anamorph("scan simulate --points 100000 --noise 0.1 --seed 3 --markers 30 --bolts 0 --blocks 0 -q --out '" +
                               (d / "sim").string() + "'",
                           d);
  ASSERT_EQ(sim.exit_code, 0) << sim.err;
  std::string scans, markers;
  for (int i = 0; i < 3; ++i) {
    scans += " '" + (d / "sim" / ("scan_" + std::to_string(i) + ".ply")).string() + "'";
    markers += (i ? "," : "") + (d / "sim" / ("scan_" + std::to_string(i) + ".markers.csv")).string();
  }
  const Outcome r = Anamorph("scan" + scans + " --markers '" + markers + "' --threads 1 -q --out '" + (d / "out").string() + "'", d);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"mirror.ply", "summary.json", "deviation.png"}) EXPECT_TRUE(fs::exists(d / "out" / f)) << f;
  std::ifstream in(d / "out" / "summary.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["threads"], 1);
  EXPECT_EQ(j["registration"][1]["coarse"], "markers");
  EXPECT_EQ(j["registration"][2]["coarse"], "markers");
  EXPECT_GE(j["registration_pairs"][0]["markers"].get<int>(), 3);
  // A marker file per scan is required.
  const Outcome wrong = Anamorph("scan" + scans + " --markers '" + markers.substr(0, markers.find(',')) + "' -q --out '" +
                                 (d / "out2").string() + "'",
                             d);
  EXPECT_EQ(wrong.exit_code, 1);
  EXPECT_NE(wrong.err.find("1 marker files for 3 scans"), std::string::npos) << wrong.err;
  EXPECT_FALSE(fs::exists(d / "out2"));
}

}  // namespace
