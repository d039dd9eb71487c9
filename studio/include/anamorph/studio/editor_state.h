#pragma once
// What the editor lets the artist change (paper §4): delta and mu, the
// vertex placement (delta/mu or stereo, with its ipd and blend), the
// viewer, the sculpture's and each optic's placement. Values are absolute
// (as in the installation file), so a state can be saved as it is shown.
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "anamorph/optics/installation.h"

namespace anamorph::studio {

struct PlacementState {
  Eigen::Vector3d translate = Eigen::Vector3d::Zero();   // mm
  Eigen::Vector3d rotate_deg = Eigen::Vector3d::Zero();  // x, then y, then z
  bool operator==(const PlacementState&) const = default;
};

struct EditorState {
  std::optional<double> delta;  // nullopt: "auto"
  double mu = 1.0;
  optics::VertexPlacement placement = optics::VertexPlacement::kDelta;
  double ipd_mm = 64;       // the eyes' distance, for stereo placement and the size it implies
  double stereo_blend = 1;  // stereo placement: 1 = where both eyes' rays meet, 0 = delta/mu
  Eigen::Vector3d eye = Eigen::Vector3d::Zero();
  Eigen::Vector3d look_at = Eigen::Vector3d::UnitX();
  PlacementState sculpture;
  std::vector<PlacementState> optics;  // one per optical element, in file order
  bool operator==(const EditorState&) const = default;
};

// The state an installation shows.
EditorState EditorStateFromInstallation(const optics::Installation& installation);

// `base` with the state's values; throws anamorph::Error (naming the field)
// when the result is not a valid installation, e.g. delta <= 0.
optics::Installation ApplyEditorState(const optics::Installation& base, const EditorState& state);

// {"delta": 0.6 | "auto", "mu": 1, "placement": "delta" | "stereo", "ipd_mm": 64, "stereo_blend": 1,
//  "viewer": {"eye": [..], "look_at": [..]},
//  "sculpture": {"translate": [..], "rotate_deg": [..]}, "optics": [{"translate", "rotate_deg"}, ..]}
std::string EditorStateToJson(const EditorState& state);

// `current` changed by the keys present in `json_text` (any subset of the
// keys above; "optics" entries by index, null to leave one as it is).
// Throws RequestError(400) for malformed JSON, unknown keys, wrong types,
// non-finite numbers or a wrong number of optics.
EditorState MergeEditorState(const EditorState& current, const std::string& json_text);

}  // namespace anamorph::studio
