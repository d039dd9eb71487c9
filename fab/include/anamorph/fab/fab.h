#pragma once
// The whole `anamorph fab` pipeline: validate, repair, base cut, hollow, drain
// holes, shrink compensation, export and report. Each step is optional and reported.
#include <Eigen/Geometry>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "anamorph/fab/base_cut.h"
#include "anamorph/fab/drain_holes.h"
#include "anamorph/fab/hollow.h"
#include "anamorph/fab/measure.h"
#include "anamorph/fab/repair_solid.h"
#include "anamorph/fab/shrink.h"
#include "anamorph/fab/validate_solid.h"
#include "anamorph/fab/wall_thickness.h"
#include "anamorph/mesh/tri_mesh.h"

namespace anamorph::fab {

struct Alloy {
  const char* name;
  double density_g_cm3;
};
inline constexpr Alloy kSiliconBronze{"silicon bronze", 8.5};
inline constexpr Alloy kTinBronze{"tin bronze", 8.8};

struct FabOptions {
  bool repair = true;            // step 2; without it an invalid input stays invalid (warned)
  RepairOptions repair_options;  // tolerance 0.3 mm, ...
  bool hollow = true;            // step 3; false (or --wall 0) casts solid
  HollowOptions hollow_options;  // wall 4 mm, voxel wall/4
  bool drain_holes = true;       // holes need a hollow part
  DrainHoleOptions hole_options; // 6 mm at the lowest point of each cavity
  BaseCutOptions base;           // no cut unless height_mm > 0
  ShrinkOptions shrink;          // +2.0 %
  std::string alloy = kSiliconBronze.name;
  double density_g_cm3 = kSiliconBronze.density_g_cm3;
  OverhangOptions overhang;      // 45 degrees, build direction +Z
  WallThicknessOptions wall;
  // Files written by RunFab: any of stl, 3mf, ply, obj. Default stl and 3mf.
  std::vector<std::string> formats = {"stl", "3mf"};
  bool images = true;            // PNG views and histogram for the readable report
  int threads = 0;               // worker threads for TBB (CGAL, OpenVDB, distances); 0 = all cores
  void Check() const;
};

struct FabResult {
  mesh::TriMesh casting;  // what is exported: repaired, cut, hollowed, drilled, scaled
  SolidCheck input_check;
  SolidCheck output_check;
  RepairSummary repair;
  bool repaired = false;  // the repair step changed the mesh
  bool base_cut = false;
  double base_plane_z = 0.0;  // before shrink
  bool hollowed = false;
  int cavities = 0;
  double voxel_mm = 0.0;
  double deepest_mm = 0.0;
  bool wall_measured = false;
  WallThickness wall;  // of the bronze (before the shrink allowance)
  std::vector<DrainHole> holes;
  double shrink_factor = 1.0;
  Eigen::Vector3d shrink_origin = Eigen::Vector3d::Zero();
  double volume_mm3 = 0.0;       // of the exported pattern
  double area_mm2 = 0.0;
  Eigen::AlignedBox3d bbox;      // of the exported pattern
  double cast_volume_mm3 = 0.0;  // of the metal after it shrinks (= designed size)
  double mass_g = 0.0;           // cast volume x chosen density
  double overhang_area_mm2 = 0.0;
  std::vector<bool> overhanging;  // per face of `casting`
  std::map<std::string, double> seconds;  // per step ("wall" and "holes" run side by side)
  std::vector<std::string> warnings;
};

using Progress = std::function<void(const std::string&)>;

// Runs steps 1 to 4 and the measures of step 6 in memory.
FabResult Fabricate(const mesh::TriMesh& input, const FabOptions& options, const Progress& progress = {});

// The report as JSON text (the contract of report.json).
std::string ReportJson(const FabResult& result, const FabOptions& options, const std::string& input_name);

struct FabOutput {
  FabResult result;
  std::vector<std::filesystem::path> files;  // everything written
  std::string report_json;
};

// Loads `input`, runs Fabricate and writes DIR/casting.{stl,3mf,...},
// DIR/report.json, DIR/report.html and its PNG images. Every file is first
// written into a staging folder and moved into `out_dir` only when all of them
// are complete, so an error leaves no partial output.
FabOutput RunFab(const std::filesystem::path& input, const std::filesystem::path& out_dir, const FabOptions& options,
                 const Progress& progress = {});

}  // namespace anamorph::fab
