#pragma once
// The deflectometry frames of one piece, for the studio's full-screen fringe
// page: the sequences of PIECE/rig/rig.json in display order, as `anamorph
// deflect patterns` writes them (measure: the rig's fringes; reference: its
// reference_fringes, then the grey levels), and each frame as a PNG. A frame
// is rendered on its first request and kept until rig.json changes, so a run
// through a sequence, or a second run, never waits for a 4K frame twice.
#include <filesystem>
#include <future>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "anamorph/deflect/patterns.h"
#include "anamorph/deflect/rig.h"
#include "anamorph/piece/layout.h"

namespace anamorph::studio {

// A sequence of the rig (deflect::PatternSequences: "measure", "reference").
using FringeSequence = deflect::PatternSequence;

class FringeFrames {
 public:
  explicit FringeFrames(const piece::PieceLayout& layout);

  // PIECE/rig/rig.json
  std::filesystem::path rig_file() const;

  // {"rig": "rig/rig.json", "screen": {"width_px", "height_px", "pitch_mm"},
  //  "sequences": [{"name", "photos": "rig/measure", "note", "frames": ["black", "white", ...]}]}
  // Throws RequestError: 404 when the piece has no rig.json (the message says
  // how to make one), 422 when it is invalid (LoadRig's message).
  std::string ListJson();

  // The frame `frame` (its name, e.g. "fringe_x_p384_s2") of sequence
  // `sequence` as PNG bytes. Throws RequestError(404) naming an unknown
  // sequence or frame, and as ListJson for the rig.
  std::shared_ptr<const std::string> Png(const std::string& sequence, const std::string& frame);

 private:
  struct Loaded {
    std::string text;  // rig.json as read: a change of it drops every rendered frame
    deflect::Rig rig;
    std::vector<FringeSequence> sequences;
  };
  using Rendered = std::shared_future<std::shared_ptr<const std::string>>;

  std::shared_ptr<const Loaded> Current();

  piece::PieceLayout layout_;
  std::mutex mutex_;
  std::shared_ptr<const Loaded> loaded_;
  std::map<std::string, std::shared_ptr<Rendered>> rendered_;  // by "sequence/frame", for loaded_
  std::size_t rendered_bytes_ = 0;
};

}  // namespace anamorph::studio
