#include "anamorph/studio/editor_state.h"

#include <cmath>

#include <nlohmann/json.hpp>

#include "anamorph/mesh/json_eigen.h"
#include "anamorph/studio/request_error.h"

namespace anamorph::studio {
namespace {

using nlohmann::json;


RequestError Bad(const std::string& message) { return RequestError(400, message); }

double Number(const json& j, const std::string& key) {
  if (!j.is_number()) throw Bad(key + ": expected a number, got " + j.dump());
  const double v = j.get<double>();
  if (!std::isfinite(v)) throw Bad(key + " = " + j.dump() + ": must be finite");
  return v;
}

Eigen::Vector3d Vector(const json& j, const std::string& key) {
  if (!j.is_array() || j.size() != 3) throw Bad(key + ": expected [x, y, z], got " + j.dump());
  return {Number(j[0], key + "[0]"), Number(j[1], key + "[1]"), Number(j[2], key + "[2]")};
}

void CheckKeys(const json& j, const std::string& where, std::initializer_list<const char*> allowed) {
  if (!j.is_object()) throw Bad(where + ": expected an object, got " + j.dump());
  for (const auto& [key, value] : j.items()) {
    bool known = false;
    for (const char* a : allowed) known = known || key == a;
    if (!known) {
      std::string list;
      for (const char* a : allowed) list += std::string(list.empty() ? "" : ", ") + a;
      throw Bad(where + (where.empty() ? "" : ".") + key + ": unknown key (allowed: " + list + ")");
    }
  }
}

void MergePlacement(PlacementState& p, const json& j, const std::string& where) {
  CheckKeys(j, where, {"translate", "rotate_deg"});
  if (j.contains("translate")) p.translate = Vector(j["translate"], where + ".translate");
  if (j.contains("rotate_deg")) p.rotate_deg = Vector(j["rotate_deg"], where + ".rotate_deg");
}

json PlacementJson(const PlacementState& p) { return {{"translate", ToJson(p.translate)}, {"rotate_deg", ToJson(p.rotate_deg)}}; }

}  // namespace

EditorState EditorStateFromInstallation(const optics::Installation& installation) {
  EditorState s;
  s.delta = installation.deformation.delta;
  s.mu = installation.deformation.mu;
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
                  {"viewer", {{"eye", ToJson(state.eye)}, {"look_at", ToJson(state.look_at)}}},
                  {"sculpture", PlacementJson(state.sculpture)},
                  {"optics", optics}};
  return j.dump();
}

EditorState MergeEditorState(const EditorState& current, const std::string& json_text) {
  const json j = json::parse(json_text, nullptr, false);
  if (j.is_discarded()) throw Bad("the request body is not valid JSON; send an object such as {\"delta\": 0.8}");
  CheckKeys(j, "", {"delta", "mu", "viewer", "sculpture", "optics"});
  EditorState s = current;
  if (j.contains("delta")) {
    const json& d = j["delta"];
    if (d.is_string() && d.get<std::string>() == "auto") s.delta.reset();
    else s.delta = Number(d, "delta");
  }
  if (j.contains("mu")) s.mu = Number(j["mu"], "mu");
  if (j.contains("viewer")) {
    CheckKeys(j["viewer"], "viewer", {"eye", "look_at"});
    if (j["viewer"].contains("eye")) s.eye = Vector(j["viewer"]["eye"], "viewer.eye");
    if (j["viewer"].contains("look_at")) s.look_at = Vector(j["viewer"]["look_at"], "viewer.look_at");
  }
  if (j.contains("sculpture")) MergePlacement(s.sculpture, j["sculpture"], "sculpture");
  if (j.contains("optics")) {
    const json& o = j["optics"];
    if (!o.is_array() || o.size() != s.optics.size())
      throw Bad("optics: expected an array of " + std::to_string(s.optics.size()) +
                " placements (null to keep one), got " + o.dump());
    for (size_t i = 0; i < o.size(); ++i)
      if (!o[i].is_null()) MergePlacement(s.optics[i], o[i], "optics[" + std::to_string(i) + "]");
  }
  return s;
}

}  // namespace anamorph::studio
