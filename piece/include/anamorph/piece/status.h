#pragma once
// Which steps of a piece are up to date, stale or not run (`anamorph
// status`). A step is stale when an input it recorded is missing, changed
// (content), or was modified after the step ran (like make: a touched file
// counts, so an edit saved without changes is never missed), or when a
// step it builds on is stale.
#include <optional>
#include <string>
#include <vector>

#include "anamorph/piece/layout.h"
#include "anamorph/piece/step_record.h"

namespace anamorph::piece {

enum class StepState { kNotRun, kUpToDate, kStale };
const char* ToString(StepState state);

struct StepStatus {
  std::string step;
  StepState state = StepState::kNotRun;
  std::vector<std::string> reasons;  // why stale, one sentence each
  std::optional<StepRecord> record;
};

// The steps in workshop order: press, scan, deflect, sculpt, optimize, fab, report.
const std::vector<std::string>& StepNames();
// The steps whose outputs `step` takes as inputs.
const std::vector<std::string>& Upstream(const std::string& step);
// PIECE/<step>/ for a step name.
std::filesystem::path StepDir(const PieceLayout& piece, const std::string& step);

std::vector<StepStatus> PieceStatus(const PieceLayout& piece);

}  // namespace anamorph::piece
