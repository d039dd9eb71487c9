#include "anamorph/press/dome_prediction.h"

#include <nlohmann/json.hpp>

#include "anamorph/mesh/atomic_file.h"
#include "anamorph/mesh/io.h"
#include "anamorph/press/bulge_model.h"

namespace anamorph::press {

DomePrediction PredictDome(const PressConfig& config, const DomePredictionOptions& options) {
  const BulgeModel model(config.material, config.sheet());
  const double die_radius = config.sheet().die_radius_mm;
  DomePrediction d;
  d.height_mm = options.height_mm > 0 ? options.height_mm : config.target_height_mm;
  if (options.loaded_height_mm > 0) d.height_mm = model.UnloadedHeight(options.loaded_height_mm);
  d.mesh = MakeDomeMesh(die_radius, d.height_mm, options.mesh);
  d.die_diameter_mm = config.die_diameter_mm;
  d.radius_of_curvature_mm = DomeRadius(die_radius, d.height_mm);
  d.loaded_height_mm = model.LoadedHeightForUnloaded(d.height_mm);
  d.springback_mm = d.loaded_height_mm - d.height_mm;
  d.forming_pressure_bar = 10.0 * model.LoadingPressureMpa(d.loaded_height_mm);
  d.pole_thickness_mm = model.PoleThicknessMm(d.loaded_height_mm);
  d.instability_height_mm = model.InstabilityHeightMm();
  d.instability_pressure_bar = 10.0 * model.InstabilityPressureMpa();
  d.volume_l = CapVolume(die_radius, d.height_mm) / kMm3PerL;
  return d;
}

std::string DomePrediction::ToJson(const std::filesystem::path& mesh_file) const {
  const nlohmann::json j = {{"mesh", mesh_file.string()},
                            {"height_mm", height_mm},
                            {"die_diameter_mm", die_diameter_mm},
                            {"radius_of_curvature_mm", radius_of_curvature_mm},
                            {"loaded_height_mm", loaded_height_mm},
                            {"springback_mm", springback_mm},
                            {"forming_pressure_bar", forming_pressure_bar},
                            {"pole_thickness_mm", pole_thickness_mm},
                            {"instability_height_mm", instability_height_mm},
                            {"instability_pressure_bar", instability_pressure_bar},
                            {"volume_l", volume_l},
                            {"vertices", mesh.NumVertices()},
                            {"faces", mesh.NumFaces()}};
  return j.dump(2) + "\n";
}

std::string WriteDomePrediction(const std::filesystem::path& mesh_file, const DomePrediction& dome) {
  if (mesh_file.has_parent_path()) std::filesystem::create_directories(mesh_file.parent_path());
  mesh::SaveMesh(mesh_file, dome.mesh);
  std::filesystem::path summary = mesh_file;
  summary.replace_extension(".json");
  const std::string text = dome.ToJson(mesh_file);
  WriteTextAtomically(summary, text);
  return text;
}

}  // namespace anamorph::press
