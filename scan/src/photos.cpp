// COLMAP program runner and ArUco metric scale (the model import is in
// colmap_model.cpp).
#include "anamorph/scan/photos.h"

#include <opencv2/aruco.hpp>
#include <opencv2/calib3d.hpp>

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "anamorph/mesh/error.h"
#include "anamorph/mesh/image_file.h"
#include "anamorph/mesh/run_program.h"
#include "anamorph/scan/clean.h"
#include "colmap_model.h"

namespace anamorph::scan {
namespace fs = std::filesystem;
namespace {

std::string DefaultColmap() {
#ifdef ANAMORPH_COLMAP_EXECUTABLE
  return ANAMORPH_COLMAP_EXECUTABLE;
#else
  return "colmap";
#endif
}

// COLMAP without a shell (no path needs quoting) and without a display.
void RunColmap(const std::string& exe, std::vector<std::string> args, const fs::path& log) {
  const std::string command = args.front();
  args.insert(args.begin(), exe);
  const int rc = RunProgram(args, {{}, log, {"QT_QPA_PLATFORM=offscreen"}});
  if (rc != 0)
    throw std::runtime_error("colmap " + command + " failed (exit " + std::to_string(rc) + "); the last lines of its log:\n" +
                             LastLines(log, 8));
}

cv::aruco::PREDEFINED_DICTIONARY_NAME Dictionary(const std::string& name) {
  if (name == "4X4_50") return cv::aruco::DICT_4X4_50;
  if (name == "5X5_100") return cv::aruco::DICT_5X5_100;
  if (name == "6X6_250") return cv::aruco::DICT_6X6_250;
  throw Error("photos.dictionary = '" + name + "': must be 4X4_50, 5X5_100 or 6X6_250");
}

// Scale from ArUco markers: corners triangulated with the model's poses.
double MarkerScale(const ColmapModel& m, const fs::path& images, const PhotoOptions& o, int* markers, double* spread) {
  std::map<int, const ColmapCamera*> cams;
  for (const auto& c : m.cameras) cams[c.id] = &c;
  const auto dict = cv::aruco::getPredefinedDictionary(Dictionary(o.dictionary));
  const auto params = cv::aruco::DetectorParameters::create();
  params->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;
  // observations[marker][corner] = (image, normalised point)
  std::map<int, std::array<std::vector<std::pair<const ColmapImage*, Eigen::Vector2d>>, 4>> obs;
  for (const auto& im : m.images) {
    const cv::Mat img = ReadGreyImage(images / im.name);
    std::vector<std::vector<cv::Point2f>> corners;
    std::vector<int> ids;
    cv::aruco::detectMarkers(img, dict, corners, ids, params);
    for (std::size_t k = 0; k < ids.size(); ++k)
      for (int c = 0; c < 4; ++c)
        obs[ids[k]][c].push_back({&im, NormalisedPoint(*cams.at(im.camera_id), Eigen::Vector2d(corners[k][c].x, corners[k][c].y))});
  }
  std::vector<double> sides;
  int count = 0;
  for (const auto& [id, corner_obs] : obs) {
    std::array<Eigen::Vector3d, 4> X;
    bool ok = true;
    for (int c = 0; c < 4 && ok; ++c) {
      const auto& v = corner_obs[c];
      if (v.size() < 2) {
        ok = false;
        break;
      }
      Eigen::MatrixXd A(2 * v.size(), 4);
      for (std::size_t k = 0; k < v.size(); ++k) {
        const Eigen::Matrix<double, 3, 4> P = v[k].first->camera_from_world.matrix().topRows(3);
        A.row(2 * k) = v[k].second.x() * P.row(2) - P.row(0);
        A.row(2 * k + 1) = v[k].second.y() * P.row(2) - P.row(1);
      }
      const Eigen::Vector4d h = Eigen::JacobiSVD<Eigen::MatrixXd>(A, Eigen::ComputeFullV).matrixV().col(3);
      X[c] = h.head<3>() / h[3];
    }
    if (!ok) continue;
    for (int c = 0; c < 4; ++c) sides.push_back((X[c] - X[(c + 1) % 4]).norm());
    ++count;
  }
  if (count == 0)
    throw Error("photos: no ArUco marker (dictionary " + o.dictionary + ") was seen in two or more registered images of '" +
                images.string() + "'; put markers on the clamp ring or give --die-diameter and --marker-size 0");
  double mean = 0, var = 0;
  for (double s : sides) mean += s;
  mean /= sides.size();
  for (double s : sides) var += (s - mean) * (s - mean);
  *markers = count;
  *spread = std::sqrt(var / sides.size()) / mean;
  return o.marker_size_mm / mean;
}

// Scale from the dome rim: the points off the dominant plane span the die circle.
double DieScale(const ColmapModel& m, double die_mm) {
  PointCloud c;
  c.P = m.points;
  Plane plane;
  const double extent = (m.points.colwise().maxCoeff() - m.points.colwise().minCoeff()).norm();
  if (!FindDominantPlane(c, 0.002 * extent, &plane)) throw Error("photos: no plane found to place the die circle on");
  std::vector<Eigen::Vector3d> off;
  for (Eigen::Index i = 0; i < m.points.rows(); ++i)
    if (std::abs(plane.Distance(m.points.row(i).transpose())) > 0.01 * extent) off.push_back(m.points.row(i).transpose());
  if (off.size() < 20) throw Error("photos: too few points off the bench plane to find the dome rim");
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const auto& p : off) centre += p;
  centre /= off.size();
  std::vector<double> r;
  for (const auto& p : off) {
    Eigen::Vector3d d = p - centre;
    d -= plane.normal * plane.normal.dot(d);
    r.push_back(d.norm());
  }
  std::sort(r.begin(), r.end());
  return die_mm / (2 * r[static_cast<std::size_t>(0.98 * (r.size() - 1))]);
}

PhotoResult Finish(ColmapModel model, const fs::path& images, const PhotoOptions& o) {
  PhotoResult res;
  if (model.points.rows() < 50)
    throw Error("photos: the COLMAP model has only " + std::to_string(model.points.rows()) +
                " points; take more overlapping photos of a textured (speckled) mirror");
  res.images_registered = static_cast<int>(model.images.size());
  if (o.marker_size_mm > 0) {
    res.mm_per_unit = MarkerScale(model, images, o, &res.markers, &res.marker_side_spread);
    res.scale_source = "aruco";
  } else {
    res.mm_per_unit = DieScale(model, o.die_diameter_mm);
    res.scale_source = "die diameter";
  }
  res.cloud.P = model.points * res.mm_per_unit;
  res.cloud.name = "colmap model";
  res.model = std::move(model);
  return res;
}

}  // namespace

void PhotoOptions::Check() const {
  if (!(marker_size_mm >= 0)) throw Error("photos.marker_size_mm = " + std::to_string(marker_size_mm) + ": must be >= 0");
  if (marker_size_mm == 0 && !(die_diameter_mm > 0))
    throw Error("photos: give the marker size (--marker-size) or the die diameter (--die-diameter) for the scale");
  if (ColmapParamCount(camera_model) < 0) throw Error("photos.camera_model = '" + camera_model + "': not a COLMAP camera model");
  Dictionary(dictionary);
}

Eigen::Vector2d NormalisedPoint(const ColmapCamera& c, const Eigen::Vector2d& px) {
  const auto& p = c.params;
  double f1, f2, cx, cy, k1 = 0, k2 = 0;
  if (c.model == "SIMPLE_PINHOLE") f1 = f2 = p[0], cx = p[1], cy = p[2];
  else if (c.model == "PINHOLE") f1 = p[0], f2 = p[1], cx = p[2], cy = p[3];
  else if (c.model == "SIMPLE_RADIAL") f1 = f2 = p[0], cx = p[1], cy = p[2], k1 = p[3];
  else if (c.model == "RADIAL") f1 = f2 = p[0], cx = p[1], cy = p[2], k1 = p[3], k2 = p[4];
  else if (c.model == "OPENCV") {
    const cv::Matx33d K(p[0], 0, p[2], 0, p[1], p[3], 0, 0, 1);
    const std::vector<double> dist = {p[4], p[5], p[6], p[7]};
    std::vector<cv::Point2d> in = {cv::Point2d(px.x(), px.y())}, out;
    cv::undistortPoints(in, out, K, dist);
    return Eigen::Vector2d(out[0].x, out[0].y);
  } else {
    throw Error("photos: COLMAP camera model " + c.model +
                " is not supported for marker triangulation; use SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, RADIAL or OPENCV");
  }
  const Eigen::Vector2d d((px.x() - cx) / f1, (px.y() - cy) / f2);
  Eigen::Vector2d u = d;
  for (int it = 0; it < 20; ++it) {
    const double r2 = u.squaredNorm();
    u = d / (1 + k1 * r2 + k2 * r2 * r2);
  }
  return u;
}

PhotoResult ImportPhotoModel(const fs::path& model_dir, const fs::path& images, const PhotoOptions& o) {
  o.Check();
  return Finish(LoadColmapModel(model_dir), images, o);
}

PhotoResult ReconstructPhotos(const fs::path& images, const fs::path& workspace, const PhotoOptions& o) {
  o.Check();
  std::error_code ec;
  if (!fs::is_directory(images, ec)) throw Error("photos: image folder '" + images.string() + "' does not exist");
  int count = 0;
  for (const auto& e : fs::directory_iterator(images)) {
    std::string ext = e.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
    if (ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".tif" || ext == ".tiff") ++count;
  }
  if (count < 3) throw Error("photos: '" + images.string() + "' holds " + std::to_string(count) + " images; need at least 3");
  const std::string exe = o.colmap_executable.empty() ? DefaultColmap() : o.colmap_executable;
  fs::create_directories(workspace / "sparse");
  const fs::path db = workspace / "database.db";
  fs::remove(db, ec);
  auto say = [&](const std::string& s) {
    if (o.progress) o.progress(s);
  };
  std::vector<std::string> extract = {"feature_extractor", "--database_path", db.string(), "--image_path",
                                      images.string(), "--ImageReader.single_camera", "1", "--ImageReader.camera_model",
                                      o.camera_model, "--SiftExtraction.use_gpu", "0"};
  if (!o.camera_params.empty()) extract.insert(extract.end(), {"--ImageReader.camera_params", o.camera_params});
  say("colmap feature extraction (" + std::to_string(count) + " images)");
  RunColmap(exe, extract, workspace / "feature_extractor.log");
  say("colmap matching");
  RunColmap(exe, {"exhaustive_matcher", "--database_path", db.string(), "--SiftMatching.use_gpu", "0"},
            workspace / "matcher.log");
  std::vector<std::string> map = {"mapper", "--database_path", db.string(), "--image_path", images.string(),
                                  "--output_path", (workspace / "sparse").string()};
  if (!o.camera_params.empty())
    map.insert(map.end(), {"--Mapper.ba_refine_focal_length", "0", "--Mapper.ba_refine_principal_point", "0",
                           "--Mapper.ba_refine_extra_params", "0"});
  say("colmap sparse mapping");
  RunColmap(exe, map, workspace / "mapper.log");
  PhotoResult r = Finish(LoadColmapModel(workspace / "sparse" / "0"), images, o);
  r.images = count;
  say("model: " + std::to_string(r.images_registered) + "/" + std::to_string(count) + " images, " +
      std::to_string(r.cloud.size()) + " points, " + std::to_string(r.mm_per_unit) + " mm per unit (" + r.scale_source + ")");
  return r;
}

}  // namespace anamorph::scan
