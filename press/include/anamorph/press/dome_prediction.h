#pragma once
// `anamorph press dome`: the dome the bulge model predicts for a press
// configuration, as a mesh with the figures a fabricator checks before
// forming (springback, forming pressure, pole thickness, the margin to
// instability).
#include <filesystem>
#include <string>

#include "anamorph/mesh/tri_mesh.h"
#include "anamorph/press/dome_mesh.h"
#include "anamorph/press/press_config.h"

namespace anamorph::press {

struct DomePredictionOptions {
  double height_mm = -1;         // after springback; <= 0: the configuration's target
  double loaded_height_mm = -1;  // > 0: predict from this loaded (peak) height instead
  DomeMeshOptions mesh;
};

struct DomePrediction {
  mesh::TriMesh mesh;
  double height_mm = 0, die_diameter_mm = 0, radius_of_curvature_mm = 0;
  double loaded_height_mm = 0, springback_mm = 0, forming_pressure_bar = 0, pole_thickness_mm = 0;
  double instability_height_mm = 0, instability_pressure_bar = 0, volume_l = 0;
  // The figures as JSON, naming the mesh file they go with.
  std::string ToJson(const std::filesystem::path& mesh_file) const;
};

DomePrediction PredictDome(const PressConfig& config, const DomePredictionOptions& options = {});

// Writes the mesh to `mesh_file` and the figures beside it (same name, .json);
// returns the figures' JSON.
std::string WriteDomePrediction(const std::filesystem::path& mesh_file, const DomePrediction& dome);

}  // namespace anamorph::press
