#include "anamorph/studio/editor_state.h"

#include <nlohmann/json.hpp>

#include "anamorph/mesh/json_eigen.h"
#include "anamorph/mesh/json_reader.h"
#include "anamorph/studio/request_error.h"

namespace anamorph::studio {
namespace {

using nlohmann::json;


RequestError Bad(const std::string& message) { return RequestError(400, message); }

void MergePlacement(PlacementState& p, JsonReader r) {
  p.translate = r.Vector3("translate", p.translate);
  p.rotate_deg = r.Vector3("rotate_deg", p.rotate_deg);
  r.Finish();
}

json PlacementJson(const PlacementState& p) { return {{"translate", ToJson(p.translate)}, {"rotate_deg", ToJson(p.rotate_deg)}}; }

// The names the installation file uses ("deformation.placement").
const char* PlacementName(optics::VertexPlacement p) { return p == optics::VertexPlacement::kStereo ? "stereo" : "delta"; }

}  // namespace

EditorState EditorStateFromInstallation(const optics::Installation& installation) {
  EditorState s;
  s.delta = installation.deformation.delta;
  s.mu = installation.deformation.mu;
  s.placement = installation.deformation.placement;
  s.ipd_mm = installation.deformation.ipd_mm;
  s.stereo_blend = installation.deformation.stereo_blend;
  s.eye = installation.viewer.eye;
  s.look_at = installation.viewer.look_at;
  s.sculpture = {installation.sculpture.placement.translate, installation.sculpture.placement.rotate_deg};
  for (const optics::ElementSpec& e : installation.optics) s.optics.push_back({e.placement.translate, e.placement.rotate_deg});
  return s;
}

optics::Installation ApplyEditorState(const optics::Installation& base, const EditorState& state) {
  if (state.optics.size() != base.optics.size())
    throw Error("editor state has " + std::to_string(state.optics.size()) + " optics, the installation " +
                std::to_string(base.optics.size()));
  optics::Installation inst = base;
  inst.deformation.delta = state.delta;
  inst.deformation.mu = state.mu;
  inst.deformation.placement = state.placement;
  inst.deformation.ipd_mm = state.ipd_mm;
  inst.deformation.stereo_blend = state.stereo_blend;
  inst.viewer.eye = state.eye;
  inst.viewer.look_at = state.look_at;
  inst.sculpture.placement.translate = state.sculpture.translate;
  inst.sculpture.placement.rotate_deg = state.sculpture.rotate_deg;
  for (size_t i = 0; i < inst.optics.size(); ++i) {
    inst.optics[i].placement.translate = state.optics[i].translate;
    inst.optics[i].placement.rotate_deg = state.optics[i].rotate_deg;
  }
  inst.deformation.Check();
  inst.viewer.Check();
  return inst;
}

std::string EditorStateToJson(const EditorState& state) {
  json optics = json::array();
  for (const PlacementState& p : state.optics) optics.push_back(PlacementJson(p));
  const json j = {{"delta", state.delta ? json(*state.delta) : json("auto")},
                  {"mu", state.mu},
                  {"placement", PlacementName(state.placement)},
                  {"ipd_mm", state.ipd_mm},
                  {"stereo_blend", state.stereo_blend},
                  {"viewer", {{"eye", ToJson(state.eye)}, {"look_at", ToJson(state.look_at)}}},
                  {"sculpture", PlacementJson(state.sculpture)},
                  {"optics", optics}};
  return j.dump();
}

EditorState MergeEditorState(const EditorState& current, const std::string& json_text) {
  const json j = json::parse(json_text, nullptr, false);
  if (j.is_discarded()) throw Bad("the request body is not valid JSON; send an object such as {\"delta\": 0.8}");
  EditorState s = current;
  try {
    JsonReader r(j, "request");
    if (r.Has("delta")) {
      if (r.Raw("delta") == "auto") s.delta.reset();
      else s.delta = r.Number("delta");
    }
    s.mu = r.Number("mu", s.mu);
    if (r.Has("placement")) {
      const std::string placement = r.String("placement");
      if (placement == "stereo") s.placement = optics::VertexPlacement::kStereo;
      else if (placement == "delta") s.placement = optics::VertexPlacement::kDelta;
      else r.Fail("placement", "must be \"delta\" (delta/mu, for one eye) or \"stereo\" (where both eyes' rays meet)");
    }
    s.ipd_mm = r.Number("ipd_mm", s.ipd_mm);
    s.stereo_blend = r.Number("stereo_blend", s.stereo_blend);
    if (r.Has("viewer")) {
      JsonReader v = r.Object("viewer");
      s.eye = v.Vector3("eye", s.eye);
      s.look_at = v.Vector3("look_at", s.look_at);
      v.Finish();
    }
    if (r.Has("sculpture")) MergePlacement(s.sculpture, r.Object("sculpture"));
    if (r.Has("optics")) {
      const json& o = r.Raw("optics");
      if (!o.is_array() || o.size() != s.optics.size())
        r.Fail("optics", "must be an array of " + std::to_string(s.optics.size()) + " placements (null to keep one)");
      for (size_t i = 0; i < o.size(); ++i)
        if (!o[i].is_null()) MergePlacement(s.optics[i], JsonReader(o[i], r.Where("optics") + "[" + std::to_string(i) + "]"));
    }
    r.Finish();
  } catch (const RequestError&) {
    throw;
  } catch (const Error& e) {
    throw Bad(e.what());
  }
  return s;
}

}  // namespace anamorph::studio
