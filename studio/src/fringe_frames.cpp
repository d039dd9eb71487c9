#include "anamorph/studio/fringe_frames.h"

#include <nlohmann/json.hpp>

#include "anamorph/mesh/byte_reader.h"
#include "anamorph/mesh/error.h"
#include "anamorph/studio/fringe_image.h"
#include "anamorph/studio/request_error.h"

namespace anamorph::studio {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Every frame of a typical rig fits many times over; a rig with an unusual
// number of periods or steps still cannot make the studio hold gigabytes.
constexpr std::size_t kMaxRenderedBytes = std::size_t{512} << 20;
// Twice an 8K screen's width: a frame is one byte per pixel, held while it is encoded.
constexpr int kMaxScreenSide = 16384;

std::string NoRigMessage(const fs::path& file) {
  return "this piece has no deflectometry rig: " + file.string() +
         " does not exist. Make one as docs/deflect.md says under \"Setting up a real monitor and camera\": "
         "copy the rig.json of a simulated rig (`anamorph deflect simulate MIRROR.ply --out sim` writes sim/rig.json) "
         "to PIECE/rig/rig.json, set camera.width_px/height_px, screen.width_px/height_px/pitch_mm and the reference "
         "markers' corners to your rig's, and \"calibrated\": false";
}

}  // namespace

FringeFrames::FringeFrames(const piece::PieceLayout& layout) : layout_(layout) {}

fs::path FringeFrames::rig_file() const { return layout_.rig() / "rig.json"; }

std::shared_ptr<const FringeFrames::Loaded> FringeFrames::Current() {
  const fs::path file = rig_file();
  std::error_code missing;
  if (!fs::is_regular_file(file, missing)) throw RequestError(404, NoRigMessage(file));
  try {
    // Read, parse, read again: a rig rewritten in between is read once more.
    for (int attempt = 0;; ++attempt) {
      const std::string text = ReadFileBytes(file, "the rig " + file.string(), 1 << 24);
      {
        std::lock_guard lock(mutex_);
        if (loaded_ && loaded_->text == text) return loaded_;
      }
      deflect::Rig rig = deflect::LoadRig(file);
      if (rig.screen.width_px > kMaxScreenSide || rig.screen.height_px > kMaxScreenSide)
        throw RequestError(422, file.string() + ": screen.width_px x height_px = " + std::to_string(rig.screen.width_px) + " x " +
                                    std::to_string(rig.screen.height_px) + ": the studio shows screens of up to " +
                                    std::to_string(kMaxScreenSide) + " px a side");
      if (attempt < 3 && ReadFileBytes(file, "the rig " + file.string(), 1 << 24) != text) continue;
      auto fresh = std::make_shared<Loaded>(Loaded{text, rig, deflect::PatternSequences(rig)});
      std::lock_guard lock(mutex_);
      loaded_ = fresh;
      rendered_.clear();
      rendered_bytes_ = 0;
      return fresh;
    }
  } catch (const RequestError&) {
    throw;
  } catch (const Error& e) {
    if (!fs::is_regular_file(file, missing)) throw RequestError(404, NoRigMessage(file));
    throw RequestError(422, e.what());
  }
}

std::string FringeFrames::ListJson() {
  const auto loaded = Current();
  json sequences = json::array();
  for (const FringeSequence& s : loaded->sequences) {
    json frames = json::array();
    for (const deflect::Frame& f : s.frames) frames.push_back(f.name);
    sequences.push_back({{"name", s.name}, {"photos", "rig/" + s.name}, {"note", s.note}, {"frames", frames}});
  }
  const deflect::Screen& screen = loaded->rig.screen;
  return json{{"rig", "rig/rig.json"},
              {"screen", {{"width_px", screen.width_px}, {"height_px", screen.height_px}, {"pitch_mm", screen.pitch_mm}}},
              {"sequences", sequences}}
      .dump();
}

std::shared_ptr<const std::string> FringeFrames::Png(const std::string& sequence, const std::string& frame) {
  const auto loaded = Current();
  const FringeSequence* seq = nullptr;
  std::string names;
  for (const FringeSequence& s : loaded->sequences) {
    if (s.name == sequence) seq = &s;
    names += (names.empty() ? "" : ", ") + s.name;
  }
  if (!seq) throw RequestError(404, "no fringe sequence '" + sequence + "' (the rig's sequences: " + names + ")");
  const deflect::Frame* found = nullptr;
  for (const deflect::Frame& f : seq->frames)
    if (f.name == frame) found = &f;
  if (!found)
    throw RequestError(404, "no frame '" + frame + "' in the " + sequence + " sequence of rig/rig.json (it has " +
                                std::to_string(seq->frames.size()) + " frames, " + seq->frames.front().name + " to " +
                                seq->frames.back().name + "; GET .../fringes lists them)");

  // One rendering per frame, however many requests ask for it at once.
  const std::string key = sequence + "/" + frame;
  std::promise<std::shared_ptr<const std::string>> promise;
  std::shared_ptr<Rendered> entry;
  bool render = false;
  {
    std::lock_guard lock(mutex_);
    const auto cached = rendered_.find(key);
    if (loaded_ == loaded && cached != rendered_.end()) {
      entry = cached->second;
    } else {
      entry = std::make_shared<Rendered>(promise.get_future().share());
      render = true;
      if (loaded_ == loaded) rendered_[key] = entry;  // else a newer rig is loaded: this frame is not kept
    }
  }
  if (render) {
    try {
      auto png = std::make_shared<const std::string>(FringeFramePng(*found, seq->fringes, loaded->rig.screen));
      promise.set_value(png);
      std::lock_guard lock(mutex_);
      const auto it = rendered_.find(key);
      if (it != rendered_.end() && it->second == entry) {
        if (rendered_bytes_ + png->size() > kMaxRenderedBytes) rendered_.erase(it);
        else rendered_bytes_ += png->size();
      }
    } catch (...) {
      promise.set_exception(std::current_exception());
      std::lock_guard lock(mutex_);
      const auto it = rendered_.find(key);
      if (it != rendered_.end() && it->second == entry) rendered_.erase(it);  // the next request tries again
      throw;
    }
  }
  return entry->get();
}

}  // namespace anamorph::studio
