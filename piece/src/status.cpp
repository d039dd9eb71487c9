#include "anamorph/piece/status.h"

#include <map>

#include "anamorph/mesh/error.h"

namespace anamorph::piece {

namespace fs = std::filesystem;

const char* ToString(StepState state) {
  switch (state) {
    case StepState::kNotRun: return "not run";
    case StepState::kUpToDate: return "up to date";
    case StepState::kStale: return "stale";
  }
  return "?";
}

const std::vector<std::string>& StepNames() {
  static const std::vector<std::string> names = {"press", "scan", "deflect", "sculpt", "optimize", "fab", "report"};
  return names;
}

const std::vector<std::string>& Upstream(const std::string& step) {
  static const std::map<std::string, std::vector<std::string>> upstream = {
      {"press", {}},
      {"scan", {"press"}},
      {"deflect", {"scan"}},
      {"sculpt", {"scan", "deflect"}},
      {"optimize", {"scan", "deflect"}},
      {"fab", {"sculpt", "optimize"}},
      {"report", {"press", "scan", "deflect", "sculpt", "optimize", "fab"}}};
  const auto found = upstream.find(step);
  if (found == upstream.end()) throw Error("unknown step \"" + step + "\"");
  return found->second;
}

fs::path StepDir(const PieceLayout& piece, const std::string& step) {
  Upstream(step);  // checks the name
  return piece.root() / step;
}

std::vector<StepStatus> PieceStatus(const PieceLayout& piece) {
  std::map<std::string, StepStatus> by_name;
  std::vector<StepStatus> all;
  for (const std::string& step : StepNames()) {
    StepStatus s;
    s.step = step;
    s.record = ReadStepRecord(StepDir(piece, step));
    if (s.record) {
      s.state = StepState::kUpToDate;
      for (const InputRecord& input : s.record->inputs) {
        const fs::path file = piece.root() / input.path;
        if (!input.superseded_by.empty() && fs::exists(piece.root() / input.superseded_by)) {
          s.reasons.push_back(input.superseded_by + " exists now; " + step + " ran on " + input.path +
                              ", which it replaces");
        } else if (!input.stands_in_for.empty() && fs::exists(piece.root() / input.stands_in_for)) {
          s.reasons.push_back(input.stands_in_for + " exists now; " + step + " ran on " + input.path +
                              ", which stood in for it");
        } else if (!fs::exists(file)) {
          s.reasons.push_back(input.path + " is missing");
        } else if (Sha256OfFile(file) != input.sha256) {
          s.reasons.push_back(input.path + " changed since " + step + " ran");
        } else if (ModificationTimeNs(file) > input.mtime_ns) {
          s.reasons.push_back(input.path + " was modified after " + step + " ran (same content)");
        }
      }
      for (const std::string& up : Upstream(step)) {
        const StepStatus& u = by_name.at(up);
        if (u.state == StepState::kStale) s.reasons.push_back("it builds on " + up + ", which is stale");
      }
      if (!s.reasons.empty()) s.state = StepState::kStale;
    }
    by_name[step] = s;
    all.push_back(s);
  }
  return all;
}

}  // namespace anamorph::piece
