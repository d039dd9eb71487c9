#pragma once
// What a step of a piece was run with, kept beside its outputs as
// PIECE/<step>/step.json: the inputs' checksums and times, the options and
// the program version, so a later step or `anamorph status` can tell what
// is stale.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "anamorph/piece/layout.h"

namespace anamorph::piece {

struct InputRecord {
  std::string path;    // relative to the piece folder
  std::string sha256;  // of the content
  long long mtime_ns = 0;
  // The file this input stood in for because it did not exist yet (the
  // scanned mirror, for the dome predicted from press.json); "" for none.
  // The step is stale once that file exists.
  std::string stands_in_for;
  // The file that replaces this input once it exists, though the input was
  // no stand-in: the scan, replaced by the optional deflectometry
  // measurement. The step is stale once that file exists; "" for none.
  std::string superseded_by;
};

struct StepRecord {
  std::string step;     // "press", "scan", "sculpt", "optimize", "fab", "report"
  std::string version;  // anamorph version that ran it
  std::string finished_utc;
  std::vector<InputRecord> inputs;
  nlohmann::json options = nlohmann::json::object();
  nlohmann::json results = nlohmann::json::object();  // the step's headline figures
  std::vector<std::string> warnings;
};

// SHA-256 of a file's content, lower-case hex. Throws anamorph::Error if unreadable.
std::string Sha256OfFile(const std::filesystem::path& file);
long long ModificationTimeNs(const std::filesystem::path& file);

// `file` relative to the piece folder ("scan/mirror.ply"), as step records
// name their inputs; a file outside the folder keeps its path.
std::string PathInPiece(const PieceLayout& piece, const std::filesystem::path& file);

// Records `inputs` (paths inside the piece) as they are now.
StepRecord MakeStepRecord(const PieceLayout& piece, const std::string& step,
                          const std::vector<std::filesystem::path>& inputs);

// step.json in `step_dir`, written atomically.
void WriteStepRecord(const std::filesystem::path& step_dir, const StepRecord& record);
std::optional<StepRecord> ReadStepRecord(const std::filesystem::path& step_dir);

// The anamorph version compiled in (CMake's project version).
const char* Version();

}  // namespace anamorph::piece
