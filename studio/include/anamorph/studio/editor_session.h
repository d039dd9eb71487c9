#pragma once
// One piece open in the studio: the installation as read, what the artist
// has changed, the live preview (latest-wins, one computation at a time),
// and the Save, Optimise and Export actions on the piece folder. Every
// method is thread-safe; the HTTP handlers only translate to and from it.
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "anamorph/optics/artifact_energy.h"
#include "anamorph/optics/installation.h"
#include "anamorph/piece/layout.h"
#include "anamorph/piece/predicted_dome.h"
#include "anamorph/studio/background_job.h"
#include "anamorph/studio/editor_state.h"
#include "anamorph/studio/latest_wins.h"

namespace anamorph::studio {

struct SessionOptions {
  int preview_size = 256;  // the preview is rendered at preview_size^2
  void Check() const;
};

// What one preview computation produced; the blobs are what the page loads.
struct PreviewResult {
  EditorState state;
  std::string summary_json;                // R, O, P, E, box, ... (see docs/studio.md)
  std::string png;                         // physical view, artifacts in red
  // Binary PLY (mesh::EncodeBinaryPly); deformed_mesh is null when every face was torn off.
  std::shared_ptr<const std::string> target_mesh, deformed_mesh;
  std::shared_ptr<const std::vector<std::string>> optic_meshes;
  // One byte per target vertex (StereoFlags); null when the eyes' horizontal is undefined.
  std::shared_ptr<const std::string> stereo_flags;
  double seconds = 0;
};

// Where each target vertex stands for both eyes, one byte each as GET
// .../stereo sends it: 0 not seen through the optics by the design eye,
// 1 placed where both eyes' rays meet, 2 no position serves both eyes.
std::string StereoFlags(const optics::StereoPlacement& stereo);

class EditorSession {
 public:
  // Reads PIECE/installation.json (a piece not scanned yet gets the dome
  // predicted from its press.json, see piece/predicted_dome.h); throws
  // anamorph::Error when the folder is no piece or its installation is invalid.
  EditorSession(const std::filesystem::path& piece, const SessionOptions& options);
  ~EditorSession();

  const std::string& name() const { return name_; }
  const piece::PieceLayout& layout() const { return layout_; }

  // {"piece", "state", "saved", "sculpture", "optics": [{"name", "material", "mesh", "traced", "predicted",
  //  "source"}], "workspace", "max_size_mm", "preview_size", "version", "previews_computed", "previews_replaced"}
  // A predicted optic says so in "predicted" and "source" (docs/studio.md).
  std::string StateJson();

  // Applies a partial state (JSON, see MergeEditorState) and returns the
  // summary of the preview of it or of a later change (never older). A
  // mirror scanned since the last request replaces its prediction first. Throws
  // RequestError: 400 bad JSON or values, 422 a state the optics cannot
  // evaluate (the message says why).
  std::string Preview(const std::string& json_body);
  // The latest preview; RequestError(404) before the first.
  std::shared_ptr<const PreviewResult> LatestPreview() const;
  long previews_computed() const { return queue_.computed(); }
  long previews_replaced() const { return queue_.replaced(); }

  // Writes PIECE/installation.json (atomically, checked by reading it back).
  std::string Save();

  // Optimise: RunOptimize(PIECE/installation.json, PIECE/optimize) in the
  // background; refuses (409) with unsaved changes. Apply loads the result's
  // values into the editor (unsaved).
  void StartOptimize(const std::string& json_body);
  void CancelOptimize() { optimize_.Cancel(); }
  std::string OptimizeStatus() const { return optimize_.StatusJson(); }
  std::string ApplyOptimized();

  // Export: the fab step on PIECE/optimize/sculpture.ply when it is newer
  // than the installation file, else on PIECE/sculpt/sculpture.ply (sculpted
  // first when missing or older), into PIECE/fab. Refuses with unsaved changes.
  void StartExport(const std::string& json_body);
  std::string ExportStatus() const { return export_.StatusJson(); }

  // Stores a sculpture mesh sent by the page as PIECE/meshes/NAME and makes
  // it the target sculpture (unsaved). The mesh is checked before it is
  // kept; a rejected upload leaves the piece folder as it was.
  std::string UploadSculpture(const std::string& file_name, const std::string& bytes);

  // For tests: wait until the background jobs have ended.
  void WaitForJobs();

 private:
  struct Request {
    EditorState state;
    optics::Installation base;
    std::shared_ptr<const optics::ArtifactEnergy> energy;
  };
  PreviewResult Compute(const Request& request);
  // Optics whose "mesh" has appeared (the mirror was scanned) stop being
  // predicted: the installation traces the file itself from now on.
  void UseMeshesMadeSince();

  piece::PieceLayout layout_;
  std::string name_;
  SessionOptions options_;
  std::optional<piece::PredictedDome> predicted_dome_;  // as the session started
  mutable std::mutex mutex_;  // guards the members below
  optics::Installation base_;
  std::shared_ptr<const optics::ArtifactEnergy> energy_;
  EditorState state_, saved_state_;
  bool base_changed_ = false;  // e.g. a new sculpture mesh not saved yet
  std::mutex file_mutex_;      // one writer of the piece folder's files at a time
  // Worker-thread only: meshes reused while their placement is unchanged.
  EditorState last_state_;
  std::shared_ptr<const std::string> last_target_;
  std::shared_ptr<const std::vector<std::string>> last_optics_;
  const optics::ArtifactEnergy* last_energy_ = nullptr;
  std::shared_ptr<const optics::StereoPlacement> last_stereo_;  // kept alive: compared by identity
  std::shared_ptr<const std::string> last_stereo_flags_;
  long stereo_flags_version_ = 0;  // changes with the flags, so the page fetches them only then
  BackgroundJob optimize_{"optimise"};
  BackgroundJob export_{"export"};
  LatestWins<Request, PreviewResult> queue_;  // last: its worker uses the members above
};

}  // namespace anamorph::studio
