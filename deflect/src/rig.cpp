// rig.json: reading (strict: unknown keys and bad values are errors) and writing.
#include "anamorph/deflect/rig.h"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <utility>

#include "anamorph/mesh/atomic_file.h"
#include "anamorph/mesh/error.h"
#include "anamorph/mesh/json_reader.h"

namespace anamorph::deflect {

// The sections whose keys are their fields' names (ReadJsonObject).
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(FringeSpec, periods_px, shifts)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(CharucoSpec, squares_x, squares_y, square_mm, marker_mm, dictionary, first_id)

namespace {

using nlohmann::json;

[[noreturn]] void Fail(const std::string& field, const std::string& value, const std::string& rule) {
  throw Error(field + " = " + value + ": " + rule);
}

void Positive(const std::string& field, double v) {
  if (!(v > 0) || !std::isfinite(v)) Fail(field, Str(v), "must be a finite number > 0");
}

json Pose(const Eigen::Isometry3d& T) {
  json rows = json::array();
  for (int r = 0; r < 3; ++r) rows.push_back({T.linear()(r, 0), T.linear()(r, 1), T.linear()(r, 2)});
  const Eigen::Vector3d t = T.translation();
  return {{"rotation", rows}, {"translation_mm", {t.x(), t.y(), t.z()}}};
}

Eigen::Isometry3d ReadPose(JsonReader r) {
  std::vector<std::vector<double>> R;
  std::vector<double> t;
  r.Get("rotation", R);
  r.Get("translation_mm", t);
  r.Finish();
  const std::string where = r.where();
  if (R.size() != 3 || t.size() != 3) throw Error(where + ": needs rotation (3 x 3) and translation_mm (3)");
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    if (R[r].size() != 3) throw Error(where + ".rotation: each row needs 3 numbers");
    for (int c = 0; c < 3; ++c) T.linear()(r, c) = R[r][c];
  }
  T.translation() = Eigen::Vector3d(t[0], t[1], t[2]);
  const double orth = (T.linear() * T.linear().transpose() - Eigen::Matrix3d::Identity()).norm();
  if (!(orth < 1e-6) || T.linear().determinant() < 0)
    throw Error(where + ".rotation: not a rotation matrix (|R R^T - I| = " + Str(orth) +
                ", det = " + Str(T.linear().determinant()) + "); it must be orthonormal with det +1");
  return T;
}

}  // namespace

void Camera::Check() const {
  if (width < 16 || height < 16) Fail("camera.width x height", std::to_string(width) + " x " + std::to_string(height), "must be >= 16 px each");
  Positive("camera.fx", fx);
  Positive("camera.fy", fy);
  for (double v : {cx, cy, k1, k2, p1, p2, k3})
    if (!std::isfinite(v)) Fail("camera (cx, cy, distortion)", Str(v), "must be finite");
}

Eigen::Vector3d Camera::Ray(double u, double v) const { return Rays({Eigen::Vector2d(u, v)})[0]; }

std::vector<Eigen::Vector3d> Camera::Rays(const std::vector<Eigen::Vector2d>& pixels) const {
  std::vector<cv::Point2d> in, out;
  in.reserve(pixels.size());
  for (const auto& p : pixels) in.emplace_back(p.x(), p.y());
  const cv::Matx33d K(fx, 0, cx, 0, fy, cy, 0, 0, 1);
  const std::vector<double> D{k1, k2, p1, p2, k3};
  // The default 5 iterations leave ~0.05 px at the corners; iterate to convergence.
  cv::undistortPoints(in, out, K, D, cv::noArray(), cv::noArray(),
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-15));
  std::vector<Eigen::Vector3d> rays(out.size());
  for (size_t i = 0; i < out.size(); ++i) rays[i] = (world_from_camera.linear() * Eigen::Vector3d(out[i].x, out[i].y, 1)).normalized();
  return rays;
}

std::optional<Eigen::Vector2d> Camera::Project(const Eigen::Vector3d& world) const {
  const Eigen::Vector3d p = world_from_camera.inverse() * world;
  if (p.z() <= 1e-9) return std::nullopt;
  const double x = p.x() / p.z(), y = p.y() / p.z(), r2 = x * x + y * y;
  const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
  const double xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
  const double yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
  return Eigen::Vector2d(fx * xd + cx, fy * yd + cy);
}

void Screen::Check() const {
  if (width_px < 16 || height_px < 16) Fail("screen.width_px x height_px", std::to_string(width_px) + " x " + std::to_string(height_px), "must be >= 16 each");
  Positive("screen.pitch_mm", pitch_mm);
}

std::optional<Eigen::Vector2d> Screen::Hit(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction) const {
  const Eigen::Isometry3d screen_from_world = world_from_screen.inverse();
  const Eigen::Vector3d o = screen_from_world * origin, d = screen_from_world.linear() * direction;
  if (d.z() <= 1e-12 || o.z() >= 0) return std::nullopt;  // must come from the emitting (-z) side
  const double t = -o.z() / d.z();
  const Eigen::Vector2d s(o.x() + t * d.x(), o.y() + t * d.y());
  if (s.x() < 0 || s.y() < 0 || s.x() > WidthMm() || s.y() > HeightMm()) return std::nullopt;
  return s;
}

void FringeSpec::Check(const Screen& screen) const {
  if (periods_px.size() < 2) Fail("fringes.periods_px", std::to_string(periods_px.size()) + " periods", "needs >= 2 (coarse to fine)");
  if (shifts < 3 || shifts > 16) Fail("fringes.shifts", std::to_string(shifts), "must be in [3, 16]");
  for (size_t i = 0; i < periods_px.size(); ++i) {
    Positive("fringes.periods_px[" + std::to_string(i) + "]", periods_px[i]);
    if (periods_px[i] < 4) Fail("fringes.periods_px[" + std::to_string(i) + "]", Str(periods_px[i]), "must be >= 4 screen px");
    if (i > 0 && !(periods_px[i] < periods_px[i - 1] && periods_px[i - 1] / periods_px[i] <= 20))
      Fail("fringes.periods_px[" + std::to_string(i) + "]", Str(periods_px[i]),
           "must be finer than the previous period by a ratio in (1, 20] for reliable unwrapping");
  }
  const double longest = std::max(screen.width_px, screen.height_px);
  if (periods_px[0] < longest)
    Fail("fringes.periods_px[0]", Str(periods_px[0]), "must be >= the screen's longer side (" + Str(longest) + " px) so the coarsest phase is absolute");
}

void ReferenceMirror::Check() const {
  if (!std::isfinite(surface_z_mm)) Fail("reference.surface_z_mm", Str(surface_z_mm), "must be finite");
  for (const auto& m : markers)
    if (m.corners.size() != 4) Fail("reference.markers[id " + std::to_string(m.id) + "].corners", std::to_string(m.corners.size()), "needs 4 corners");
}

void CharucoSpec::Check() const {
  if (squares_x < 3 || squares_y < 3) Fail("charuco.squares_x x squares_y", std::to_string(squares_x) + " x " + std::to_string(squares_y), "must be >= 3 each");
  Positive("charuco.square_mm", square_mm);
  if (!(marker_mm > 0 && marker_mm < square_mm)) Fail("charuco.marker_mm", Str(marker_mm), "must be in (0, square_mm)");
}

void Rig::Check() const {
  camera.Check();
  screen.Check();
  fringes.Check(screen);
  try {
    reference_fringes.Check(screen);
  } catch (const Error& e) {
    throw Error(std::string("reference_") + e.what());
  }
  reference.Check();
  charuco.Check();
  if (grey_levels.size() < 3 || grey_levels.front() != 0 || grey_levels.back() != 255)
    Fail("grey_levels", std::to_string(grey_levels.size()) + " levels", "needs >= 3 increasing levels from 0 to 255");
  for (size_t i = 1; i < grey_levels.size(); ++i)
    if (grey_levels[i] <= grey_levels[i - 1]) Fail("grey_levels[" + std::to_string(i) + "]", std::to_string(grey_levels[i]), "must increase");
}

Rig LoadRig(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw Error(path.string() + ": cannot open the rig file; run `anamorph deflect simulate` or write one (see docs/deflect.md)");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::exception& e) {
    throw Error(path.string() + ": not valid JSON: " + e.what());
  }
  const std::string f = path.string();
  try {
    JsonReader r(j, f);
    Rig rig;
    if (r.Has("units")) {
      JsonReader u = r.Object("units");
      if (u.String("length", "mm") != "mm") u.Fail("length", "only mm is supported");
      u.Allow("angle");
      u.Allow("image");
      u.Finish();
    }
    r.Get("source", rig.source);
    r.Get("calibrated", rig.calibrated);
    r.Get("grey_levels", rig.grey_levels);
    r.Get("calibration_rms_px", rig.calibration_rms_px);
    if (r.Has("camera")) {
      JsonReader c = r.Object("camera");
      c.Get("width_px", rig.camera.width);
      c.Get("height_px", rig.camera.height);
      c.Get("fx_px", rig.camera.fx);
      c.Get("fy_px", rig.camera.fy);
      c.Get("cx_px", rig.camera.cx);
      c.Get("cy_px", rig.camera.cy);
      if (c.Has("distortion")) {
        JsonReader d = c.Object("distortion");
        if (d.String("model", "opencv") != "opencv") d.Fail("model", "only \"opencv\" (k1 k2 p1 p2 k3) is supported");
        d.Get("k1", rig.camera.k1);
        d.Get("k2", rig.camera.k2);
        d.Get("p1", rig.camera.p1);
        d.Get("p2", rig.camera.p2);
        d.Get("k3", rig.camera.k3);
        d.Finish();
      }
      if (c.Has("world_from_camera")) rig.camera.world_from_camera = ReadPose(c.Object("world_from_camera"));
      c.Finish();
    }
    if (r.Has("screen")) {
      JsonReader s = r.Object("screen");
      s.Get("width_px", rig.screen.width_px);
      s.Get("height_px", rig.screen.height_px);
      s.Get("pitch_mm", rig.screen.pitch_mm);
      if (s.Has("world_from_screen")) rig.screen.world_from_screen = ReadPose(s.Object("world_from_screen"));
      s.Finish();
    }
    for (auto [key, fringes] : {std::pair{"fringes", &rig.fringes}, std::pair{"reference_fringes", &rig.reference_fringes}})
      if (r.Has(key)) ReadJsonObject(r.Raw(key), r.Where(key), *fringes);
    if (r.Has("reference")) {
      JsonReader s = r.Object("reference");
      s.Get("surface_z_mm", rig.reference.surface_z_mm);
      s.Get("dictionary", rig.reference.dictionary);
      if (s.Has("markers")) {
        const json& markers = s.Raw("markers");
        if (!markers.is_array()) s.Fail("markers", "must be an array of {id, corners_mm}");
        for (size_t i = 0; i < markers.size(); ++i) {
          JsonReader m(markers[i], s.Where("markers") + "[" + std::to_string(i) + "]");
          Marker marker;
          m.Get("id", marker.id);
          std::vector<std::vector<double>> corners;
          m.Get("corners_mm", corners);
          m.Finish();
          for (const auto& c : corners) {
            if (c.size() != 3) m.Fail("corners_mm", "each corner needs x, y, z");
            marker.corners.emplace_back(c[0], c[1], c[2]);
          }
          rig.reference.markers.push_back(marker);
        }
      }
      s.Finish();
    }
    if (r.Has("charuco")) ReadJsonObject(r.Raw("charuco"), r.Where("charuco"), rig.charuco);
    r.Finish();
    rig.Check();
    return rig;
  } catch (const Error& e) {
    const std::string what = e.what();
    if (what.rfind(f, 0) == 0) throw;
    throw Error(f + ": " + what);
  }
}

void SaveRig(const std::filesystem::path& path, const Rig& rig) {
  rig.Check();
  json j;
  j["units"] = {{"length", "mm"}, {"angle", "deg"}, {"image", "px"}};
  j["source"] = rig.source;
  j["calibrated"] = rig.calibrated;
  const Camera& c = rig.camera;
  j["camera"] = {{"width_px", c.width}, {"height_px", c.height}, {"fx_px", c.fx}, {"fy_px", c.fy}, {"cx_px", c.cx}, {"cy_px", c.cy},
                 {"distortion", {{"model", "opencv"}, {"k1", c.k1}, {"k2", c.k2}, {"p1", c.p1}, {"p2", c.p2}, {"k3", c.k3}}},
                 {"world_from_camera", Pose(c.world_from_camera)}};
  j["screen"] = {{"width_px", rig.screen.width_px}, {"height_px", rig.screen.height_px}, {"pitch_mm", rig.screen.pitch_mm},
                 {"world_from_screen", Pose(rig.screen.world_from_screen)}};
  j["fringes"] = rig.fringes;
  j["reference_fringes"] = rig.reference_fringes;
  json markers = json::array();
  for (const auto& m : rig.reference.markers) {
    json corners = json::array();
    for (const auto& p : m.corners) corners.push_back({p.x(), p.y(), p.z()});
    markers.push_back({{"id", m.id}, {"corners_mm", corners}});
  }
  j["reference"] = {{"surface_z_mm", rig.reference.surface_z_mm}, {"dictionary", rig.reference.dictionary}, {"markers", markers}};
  j["charuco"] = rig.charuco;
  j["grey_levels"] = rig.grey_levels;
  j["calibration_rms_px"] = rig.calibration_rms_px;
  WriteTextAtomically(path, j.dump(2) + "\n");
}

}  // namespace anamorph::deflect
