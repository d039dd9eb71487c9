#include "anamorph/fab/fab.h"

#include <tbb/global_control.h>
#include <tbb/parallel_invoke.h>

#include <chrono>
#include <memory>
#include <sstream>

#include "anamorph/fab/wall_thickness.h"
#include "anamorph/mesh/bounding_box.h"
#include "anamorph/mesh/error.h"
#include "anamorph/mesh/signed_volume.h"

namespace anamorph::fab {

void FabOptions::Check() const {
  repair_options.Check();
  if (hollow) hollow_options.Check();
  if (drain_holes) hole_options.Check();
  base.Check();
  shrink.Check();
  overhang.Check();
  wall.Check();
  if (threads < 0) throw Error("threads = " + std::to_string(threads) + ": must be >= 0 (0 = all cores)");
  if (!(density_g_cm3 > 0.0 && density_g_cm3 < 30.0)) {
    throw Error("density_g_cm3 = " + Str(density_g_cm3) + ": must be in (0, 30); bronze is 8.5 to 8.8");
  }
  for (const std::string& format : formats) {
    if (format != "stl" && format != "3mf" && format != "ply" && format != "obj") {
      throw Error("formats: '" + format + "' is not one of stl, 3mf, ply, obj");
    }
  }
}

namespace {

using Clock = std::chrono::steady_clock;
double Since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

// The input, or its repair when it is no valid solid and repair is on.
mesh::TriMesh RepairIfNeeded(const mesh::TriMesh& input, const FabOptions& options, const Progress& say, FabResult* r) {
  if (r->input_check.IsSolid()) return input;
  if (!options.repair) {
    r->warnings.push_back("the input is not a valid solid and repair is off");
    return input;
  }
  const auto start = Clock::now();
  std::string problems;
  for (const std::string& p : r->input_check.Problems()) problems += (problems.empty() ? "" : "; ") + p;
  say("repairing (" + problems + "); an alpha wrap, if needed, takes longer the smaller --tolerance");
  mesh::TriMesh solid = RepairSolid(input, options.repair_options, &r->repair);
  r->repaired = true;
  r->seconds["repair"] = Since(start);
  for (const RepairStep& step : r->repair.steps) say("  " + step.name + ": " + step.detail);
  r->warnings.insert(r->warnings.end(), r->repair.warnings.begin(), r->repair.warnings.end());
  return solid;
}

// The hollow shell with its drain holes; the wall measured beside the holes.
mesh::TriMesh HollowAndDrill(const mesh::TriMesh& solid, const FabOptions& options, const Progress& say, FabResult* r) {
  const auto start = Clock::now();
  say("hollowing to a " + Str(options.hollow_options.wall_mm) + " mm wall at " +
      Str(options.hollow_options.Voxel()) + " mm voxels");
  HollowResult hollow = Hollow(solid, options.hollow_options);
  r->seconds["hollow"] = Since(start);
  r->hollowed = true;
  r->cavities = hollow.cavities;
  r->voxel_mm = hollow.voxel_mm;
  r->deepest_mm = hollow.deepest_mm;
  r->warnings.insert(r->warnings.end(), hollow.warnings.begin(), hollow.warnings.end());
  mesh::TriMesh part = hollow.shell;
  const bool drill =
      options.drain_holes && (options.hole_options.at_lowest_points || !options.hole_options.positions.empty());
  say("measuring the wall");
  if (drill) say("cutting drain holes");
  // Both only read the hollow result, and the boolean is sequential while
  // the distance queries are parallel: side by side they keep both threads
  // busy (their times overlap in `seconds`).
  double wall_seconds = 0.0, hole_seconds = 0.0;
  tbb::parallel_invoke(
      [&] {
        const auto begin = Clock::now();
        r->wall = MeasureShellWall(hollow.outer, hollow.cavity, options.wall);
        r->wall_measured = true;
        wall_seconds = Since(begin);
      },
      [&] {
        if (!drill) return;
        const auto begin = Clock::now();
        part = CutDrainHoles(hollow.shell, hollow.outer, hollow.cavity, options.hollow_options.wall_mm,
                             options.hole_options, &r->holes);
        hole_seconds = Since(begin);
      });
  r->seconds["wall"] = wall_seconds;
  if (drill) r->seconds["holes"] = hole_seconds;
  if (r->wall.min_mm < 0.9 * options.hollow_options.wall_mm) {
    std::ostringstream warning;
    warning << "the thinnest wall is " << r->wall.min_mm << " mm (target " << options.hollow_options.wall_mm
            << " mm) near (" << r->wall.thinnest_at.x() << ", " << r->wall.thinnest_at.y() << ", "
            << r->wall.thinnest_at.z() << ")";
    r->warnings.push_back(warning.str());
  }
  if (r->holes.empty()) {
    r->warnings.push_back("the cavity has no drain hole: investment cannot fill it and wax cannot drain; "
                          "add holes or cut the part open");
  }
  return part;
}

// The casting (shrink-compensated), its check and the report's figures.
void FinishCasting(const mesh::TriMesh& part, const FabOptions& options, const Progress& say, FabResult* r) {
  const auto start = Clock::now();
  r->casting = ApplyShrink(part, options.shrink, &r->shrink_origin);
  r->shrink_factor = options.shrink.Factor();

  say("validating the result");
  r->output_check = ValidateSolid(r->casting, {}, "output mesh");
  r->seconds["validate_output"] = Since(start);
  if (!r->output_check.IsSolid()) {
    std::string problems;
    for (const std::string& p : r->output_check.Problems()) problems += "; " + p;
    r->warnings.push_back("the output is not a valid solid" + problems);
  }
  r->volume_mm3 = mesh::SignedVolume(r->casting.V, r->casting.F);
  r->area_mm2 = SurfaceArea(r->casting);
  r->bbox = mesh::BoundingBox(r->casting.V);
  r->cast_volume_mm3 = r->volume_mm3 / (r->shrink_factor * r->shrink_factor * r->shrink_factor);
  r->mass_g = MassGrams(r->cast_volume_mm3, options.density_g_cm3);
  r->overhang_area_mm2 = OverhangArea(r->casting, options.overhang, &r->overhanging);
}

}  // namespace

FabResult Fabricate(const mesh::TriMesh& input, const FabOptions& options, const Progress& progress) {
  options.Check();
  std::unique_ptr<tbb::global_control> limit;
  if (options.threads > 0) {
    limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, options.threads);
  }
  const Progress say = [&](const std::string& text) {
    if (progress) progress(text);
  };
  FabResult r;
  auto start = Clock::now();
  say("validating " + std::to_string(input.NumFaces()) + " triangles");
  r.input_check = ValidateSolid(input, {}, "input mesh");
  r.seconds["validate"] = Since(start);
  mesh::TriMesh solid = RepairIfNeeded(input, options, say, &r);
  if (options.base.height_mm > 0.0) {
    start = Clock::now();
    say("cutting a flat base " + Str(options.base.height_mm) + " mm above the lowest point");
    solid = CutBase(solid, options.base, &r.base_plane_z);
    r.base_cut = true;
    r.seconds["base"] = Since(start);
  }
  mesh::TriMesh part = solid;
  if (options.hollow) {
    part = HollowAndDrill(solid, options, say, &r);
  } else if (options.drain_holes && !options.hole_options.positions.empty()) {
    r.warnings.push_back("drain holes were requested for a solid casting and skipped");
  }
  FinishCasting(part, options, say, &r);
  return r;
}

}  // namespace anamorph::fab
