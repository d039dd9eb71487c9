#include "anamorph/piece/demo.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "anamorph/mesh/atomic_file.h"
#include "anamorph/mesh/error.h"
#include "anamorph/piece/new_piece.h"
#include "anamorph/piece/report.h"
#include "anamorph/piece/fab_step.h"
#include "anamorph/piece/press_step.h"
#include "anamorph/piece/scan_step.h"
#include "anamorph/piece/sculpt_step.h"
#include "anamorph/press/press_config.h"
#include "anamorph/press/simulator.h"
#include "anamorph/press/simulator_for_config.h"
#include "anamorph/scan/io.h"
#include "anamorph/scan/markers.h"
#include "anamorph/scan/simulate.h"
#include "demo_deflect.h"

namespace anamorph::piece {
namespace {

using Clock = std::chrono::steady_clock;
using nlohmann::json;

class DemoLog {
 public:
  explicit DemoLog(bool quiet) : quiet_(quiet), start_(Clock::now()) {}
  void operator()(const std::string& line) const {
    if (!quiet_) std::fprintf(stderr, "[demo %5.1f s] %s\n", Seconds(), line.c_str());
  }
  double Seconds() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }
  StepProgress Progress(const std::string& step) const {
    if (quiet_) return {};
    return [this, step](const std::string& line) { (*this)(step + ": " + line); };
  }

 private:
  bool quiet_;
  Clock::time_point start_;
};

// Step 1: the press simulator on loopback, the real controller against it.
json PressDome(const PieceLayout& piece, const DemoLog& log) {
  const press::PressConfig config = press::LoadPressConfig(piece.press_config());
  press::SimulatorOptions sim_options = press::SimulatorOptionsFor(config, 1.03);  // the real sheet is a bit harder
  sim_options.tcp_url = "tcp://127.0.0.1:0";
  sim_options.gauge_pty = true;
  press::PressSimulator simulator(sim_options);
  simulator.Start();
  log("press: simulator serving Modbus on " + simulator.tcp_url() + ", gauge on " + simulator.gauge_device());
  PressStepOptions options;
  options.modbus_url = simulator.tcp_url();
  options.gauge_device = simulator.gauge_device();
  options.quiet = true;
  const press::RunSummary run = RunPressStep(piece, options, log.Progress("press"));
  simulator.Stop();
  if (run.state != "done") {
    std::string why = run.faults.empty() ? "no fault recorded" : run.faults.front().code + ": " + run.faults.front().message;
    throw Error("demo: the press run ended " + run.state + " (" + why + "); see " + (piece.press() / "summary.json").string());
  }
  log("press: dome formed to " + Str(run.final_height_mm) + " mm (target " + Str(run.target_height_mm) + " mm)");
  return {{"state", run.state}, {"target_height_mm", run.target_height_mm}, {"final_height_mm", run.final_height_mm},
          {"tolerance_mm", config.control.tolerance_mm}, {"peak_pressure_bar", run.peak_pressure_bar},
          {"die_diameter_mm", config.die_diameter_mm}};
}

// Step 2: partial scans of the formed dome (its spherical cap, a polishing
// ripple, noise, outliers, drop-outs, the fixture), then the scan pipeline.
json ScanDome(const PieceLayout& piece, const json& press, const DemoOptions& demo, const DemoLog& log) {
  const double a = press["die_diameter_mm"].get<double>() / 2, h = press["final_height_mm"].get<double>();
  scan::SimulateOptions sim;
  sim.shape = "dome";
  sim.radius_mm = (a * a + h * h) / (2 * h);
  sim.aperture_mm = 2 * a;
  sim.ring_outer_mm = 2 * a + 160;
  sim.bench_size_mm = 2 * a + 400;
  sim.ripple_amplitude_mm = 0.05;
  sim.ripple_period_mm = 150;
  sim.points_per_scan = demo.points_per_scan;
  sim.hole_radius_mm = 25;
  sim.markers = 40;  // reference stickers on the bench, located by the scanner
  const scan::SimulatedScans scans = scan::SimulateScans(sim);
  for (size_t i = 0; i < scans.scans.size(); ++i) {
    const std::string name = "scan_" + std::to_string(i);
    scan::SaveScan(piece.scans() / (name + ".ply"), scans.scans[i]);
    scan::SaveMarkers(piece.scans() / (name + ".markers.csv"), scans.scans[i].markers);
  }
  log("scan: " + std::to_string(scans.scans.size()) + " partial scans of the dome written to " + piece.scans().string());
  scan::ScanOptions options;
  options.die_diameter_mm = 2 * a;
  options.voxel_mm = 3;
  options.mesh.resolution_mm = 8;
  const scan::ScanResult result = RunScanStep(piece, options, log.Progress("scan"));
  log("scan: fit RMS " + Str(result.fit.rms_mm) + " mm, sphere radius " + Str(result.fit.sphere_radius_mm) + " mm (true " +
      Str(sim.radius_mm) + " mm)");
  return {{"scans", scans.scans.size()}, {"points_in", result.points_in}, {"fit_rms_mm", result.fit.rms_mm},
          {"sphere_radius_mm", result.fit.sphere_radius_mm}, {"true_radius_mm", sim.radius_mm},
          {"mirror_triangles", result.mirror.NumFaces()}};
}

}  // namespace

void DemoOptions::Check() const {
  if (folder.empty()) throw Error("demo: no folder given for the new piece");
  if (points_per_scan < 20000 || points_per_scan > 5000000) {
    throw Error("demo points_per_scan = " + std::to_string(points_per_scan) + ": must be in 20000..5000000");
  }
  if (optimize_budget < 0) throw Error("demo optimize_budget = " + std::to_string(optimize_budget) + ": must be >= 0");
}

DemoSummary RunDemo(const DemoOptions& demo) {
  demo.Check();
  const DemoLog log(demo.quiet);
  const PieceLayout piece = CreatePiece(demo.folder);
  log("new piece folder " + piece.root().string());
  json summary;
  json timing;
  double mark = log.Seconds();
  const auto lap = [&](const char* step) {
    timing[step] = log.Seconds() - mark;
    mark = log.Seconds();
  };

  summary["press"] = PressDome(piece, log);
  lap("press");
  summary["scan"] = ScanDome(piece, summary["press"], demo, log);
  lap("scan");
  summary["deflect"] = internal::MeasurePolishedMirror(piece, {}, log.Progress("deflect"));
  lap("deflect");

  optics::SculptOptions sculpt;
  sculpt.quiet = demo.quiet;
  const optics::SculptSummary s = RunSculptStep(piece, sculpt, log.Progress("sculpt"));
  const json sculpt_summary = json::parse(s.json);
  summary["sculpt"] = {{"agreement", s.agreement}, {"error_px_p95", s.error_px_p95}, {"mapped", s.mapped},
                       {"artifacts", sculpt_summary["artifacts"]}, {"bbox_mm", sculpt_summary["sculpture"]["bbox_mm"]}};
  log("sculpt: verification agreement " + Str(s.agreement) + ", p95 error " + Str(s.error_px_p95) + " px");
  lap("sculpt");

  optics::OptimizeOptions optimize;
  optimize.quiet = demo.quiet;
  optimize.budget = demo.optimize_budget;
  const optics::OptimizeSummary o = RunOptimizeStep(piece, optimize, log.Progress("optimize"));
  const json optimized = json::parse(std::ifstream(piece.optimize() / "summary.json"));
  summary["optimize"] = {{"E_before", o.E_before}, {"E_after", o.E_after}, {"evaluations", o.evaluations},
                         {"agreement", optimized["verification"]["agreement"]},
                         {"error_px_p95", optimized["verification"]["error_px_p95"]},
                         {"bbox_mm", optimized["sculpture"]["bbox_mm"]}};
  log("optimize: E " + Str(o.E_before) + " -> " + Str(o.E_after) + " in " + std::to_string(o.evaluations) + " evaluations");
  lap("optimize");

  fab::FabOptions fab_options;
  const fab::FabOutput f = RunFabStep(piece, fab_options, log.Progress("fab"));
  const fab::FabResult& r = f.result;
  summary["fab"] = {{"closed", r.output_check.closed}, {"manifold", r.output_check.manifold},
                    {"self_intersecting", r.output_check.self_intersecting}, {"solid", r.output_check.IsSolid()},
                    {"triangles", r.casting.NumFaces()}, {"volume_mm3", r.volume_mm3}, {"mass_g", r.mass_g},
                    {"files", {"fab/casting.stl", "fab/casting.3mf"}}};
  log("fab: casting " + std::string(r.output_check.IsSolid() ? "is a valid solid" : "is NOT a valid solid") + ", " +
      std::to_string(r.casting.NumFaces()) + " triangles, " + Str(r.mass_g / 1000) + " kg");
  lap("fab");

  const std::filesystem::path report = WritePieceReport(piece);
  lap("report");
  summary["report"] = std::filesystem::relative(report, piece.root()).string();
  summary["piece"] = std::filesystem::absolute(piece.root()).lexically_normal().string();
  summary["timing_s"] = timing;
  summary["total_s"] = log.Seconds();
  DemoSummary out;
  out.json = summary.dump(2) + "\n";
  out.report_html = report;
  WriteTextAtomically(piece.root() / "demo.json", out.json);
  log("done: open " + report.string());
  return out;
}

}  // namespace anamorph::piece
