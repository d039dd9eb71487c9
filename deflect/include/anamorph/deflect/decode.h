#pragma once
// Deflectometry decode: screen point per camera pixel -> surface normal on the
// height prior -> slopes integrated into a height correction of the prior,
// iterated until height and normal agree (the height prior resolves the
// height-normal ambiguity: a normal is only defined once the point on the
// camera ray is known).
//
// For a surface point Q seen from the camera centre C, and the screen point S
// its pixel decodes to, the mirror's normal bisects the directions to C and S:
//     n = normalize(normalize(C - Q) + normalize(S - Q)).
// Q lies on the current surface: prior + dh, where dh integrates the slope
// differences (measured - prior) on a regular grid (sparse least squares,
// Eigen's SimplicialLDLT), weighted by the fringe modulation.
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "anamorph/deflect/phase_options.h"
#include "anamorph/deflect/rig.h"
#include "anamorph/mesh/tri_mesh.h"

namespace anamorph::deflect {

struct DecodeOptions {
  double grid_mm = 4;              // integration grid spacing
  int max_iterations = 10;         // height <-> normal iterations
  double tolerance_um = 0.01;      // stop when the height correction changes less than this (max)
  double smoothness = 0.01;        // weight of the membrane that carries dh across unmeasured gaps
  PhaseOptions phase;
  std::function<void(const std::string&)> progress;
  void Check() const;
};

// A regular grid over the prior's footprint; NaN where undefined.
struct GridMap {
  double x0 = 0, y0 = 0, spacing = 1;
  int nx = 0, ny = 0;
  std::vector<double> values;  // row-major, ny x nx
  double& at(int i, int j) { return values[static_cast<size_t>(j) * nx + i]; }
  double at(int i, int j) const { return values[static_cast<size_t>(j) * nx + i]; }
};

struct DecodeResult {
  mesh::TriMesh mirror;               // the prior, corrected by dh, with the measured normals where measured
  std::vector<bool> measured;         // per vertex
  std::vector<double> confidence;     // per vertex, 0..1 (0: not measured)
  GridMap height_um;                  // dh vs the prior
  GridMap slope_x_urad, slope_y_urad; // measured - prior slope angles (about -y and x: dz/dx, dz/dy)
  GridMap slope_urad;                 // angle between measured and prior normals
  int iterations = 0;
  double last_change_um = 0;
  double coverage = 0;                // measured vertices / vertices
  double slope_rms_urad = 0, height_rms_um = 0, height_pv_um = 0;
  double confidence_median = 0, confidence_p10 = 0;
  int valid_pixels = 0;
};

// `rig_folder` holds rig.json and the photos of the mirror in measure/ and of
// the flat reference in reference/ (grey levels for the response curve).
// Throws anamorph::Error for an uncalibrated rig, bad photos or a prior that
// is not a height field, or when the camera sees no prior.
DecodeResult Decode(const std::filesystem::path& rig_folder, const mesh::TriMesh& prior, const DecodeOptions& options);

// mirror.ply, slope_urad.png, slope_x_urad.png, slope_y_urad.png, height_um.png, summary.json; all or nothing.
void WriteDecode(const std::filesystem::path& out, const DecodeResult& result, const Rig& rig);

}  // namespace anamorph::deflect
