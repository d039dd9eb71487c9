// `anamorph new`, `anamorph status`, `anamorph report` and `anamorph demo`:
// piece folders and the whole workshop loop.
#include <fstream>
#include <iostream>

#include <nlohmann/json.hpp>

#include "anamorph/mesh/error.h"

#include "anamorph/piece/demo.h"
#include "anamorph/piece/new_piece.h"
#include "anamorph/piece/report.h"
#include "anamorph/piece/status.h"
#include "command.h"

namespace anamorph::apps {
namespace {

piece::PieceLayout ExistingPiece(const std::string& folder) {
  if (!piece::PieceLayout::IsPiece(folder)) {
    throw Error("'" + folder + "' is not a piece folder (no installation.json in it); create one with `anamorph new NAME`");
  }
  return piece::PieceLayout(folder);
}

const bool registered_new = RegisterCommand(
    "new", "Create a piece folder: installation, press configuration, material and a folder per step",
    [](CLI::App& cmd, CommonFlags& flags, int& exit_code) {
      static std::string name;
      cmd.add_option("NAME", name, "Folder of the new piece")->required();
      AddCommonFlags(cmd, flags);
      cmd.footer("Example: anamorph new my-piece && anamorph press run my-piece && anamorph scan my-piece");
      cmd.callback([&] {
        const piece::PieceLayout p = piece::CreatePiece(name);
        if (!flags.quiet) {
          std::cout << "created " << p.root().string() << ": installation.json, press.json, material.json, scans/ and a "
                    << "folder per step\nnext: anamorph press run " << name << "  (or design it now: anamorph studio "
                    << name << "; its mirror is the dome predicted from press.json until scan/mirror.ply exists)\n";
        }
        exit_code = kOk;
      });
    });

const bool registered_status = RegisterCommand(
    "status", "Show which steps of a piece are up to date, stale or not run",
    [](CLI::App& cmd, CommonFlags& flags, int& exit_code) {
      static std::string folder;
      cmd.add_option("PIECE", folder, "Piece folder")->required();
      AddCommonFlags(cmd, flags);
      cmd.footer("Example: anamorph status my-piece");
      cmd.callback([&] {
        const std::vector<piece::StepStatus> steps = piece::PieceStatus(ExistingPiece(folder));
        nlohmann::json j = nlohmann::json::array();
        bool stale = false;
        for (const piece::StepStatus& s : steps) {
          j.push_back({{"step", s.step}, {"state", piece::ToString(s.state)}, {"reasons", s.reasons}});
          stale = stale || s.state == piece::StepState::kStale;
          if (flags.json) continue;
          std::cout << s.step << std::string(10 - s.step.size(), ' ') << piece::ToString(s.state);
          if (s.record) std::cout << " (" << s.record->finished_utc << ")";
          std::cout << "\n";
          for (const std::string& why : s.reasons) std::cout << "          " << why << "\n";
        }
        if (flags.json) std::cout << j.dump(2) << "\n";
        exit_code = kOk;
      });
    });

const bool registered_report = RegisterCommand(
    "report", "Write the piece report: one self-contained HTML page (and its JSON) with every step's results",
    [](CLI::App& cmd, CommonFlags& flags, int& exit_code) {
      static std::string folder;
      cmd.add_option("PIECE", folder, "Piece folder")->required();
      AddCommonFlags(cmd, flags);
      cmd.footer("Example: anamorph report my-piece   (writes my-piece/report/report.html)");
      cmd.callback([&] {
        const std::filesystem::path html = piece::WritePieceReport(ExistingPiece(folder));
        if (flags.json) std::cout << nlohmann::json::parse(std::ifstream(html.parent_path() / "report.json")).dump(2) << "\n";
        else std::cout << "report: " << html.string() << "\n";
        exit_code = kOk;
      });
    });

const bool registered_demo = RegisterCommand(
    "demo", "Run the whole loop (press, scan, sculpt, optimize, fab, report) on an embedded default, no hardware",
    [](CLI::App& cmd, CommonFlags& flags, int& exit_code) {
      static piece::DemoOptions options;
      static std::string folder = "anamorph-demo";
      cmd.add_option("--out", folder, "New piece folder for the demo")->capture_default_str();
      cmd.add_option("--points", options.points_per_scan, "Points per simulated scan")->capture_default_str();
      cmd.add_option("--budget", options.optimize_budget, "Evaluations of the optimisation (0: the piece's)");
      AddCommonFlags(cmd, flags);
      cmd.footer("Example: anamorph demo --out /tmp/demo && xdg-open /tmp/demo/report/report.html");
      cmd.callback([&] {
        options.folder = folder;
        options.quiet = flags.quiet;
        const piece::DemoSummary s = piece::RunDemo(options);
        if (flags.json) std::cout << s.json;
        else std::cout << "piece: " << folder << "\nreport: " << s.report_html.string() << "\n";
        exit_code = kOk;
      });
    });

}  // namespace
}  // namespace anamorph::apps
