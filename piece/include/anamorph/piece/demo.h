#pragma once
// `anamorph demo`: the whole workshop loop on an embedded default, with no
// hardware: press a 1000 mm dome against the simulator (real Modbus TCP on
// loopback, the gauge on a pseudo-terminal), scan it with the virtual
// scanner, fit the mirror, measure the polished mirror's slopes on a
// simulated deflectometry rig, deform and optimise the bundled sculpture
// against the measured mirror, make the hollow casting and the piece report.
#include <filesystem>
#include <string>

namespace anamorph::piece {

struct DemoOptions {
  std::filesystem::path folder;  // the new piece folder (must not exist, or be empty)
  int points_per_scan = 150000;  // virtual scanner
  int optimize_budget = 0;       // 0: the piece's installation (60)
  bool quiet = false;
  void Check() const;
};

struct DemoSummary {
  std::string json;  // also written as PIECE/demo.json
  std::filesystem::path report_html;
};

DemoSummary RunDemo(const DemoOptions& options);

}  // namespace anamorph::piece
