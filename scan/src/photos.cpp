// COLMAP program runner and the model's scale (the model import is in
// colmap_model.cpp, the marker scale in marker_scale.cpp).
#include "anamorph/scan/photos.h"

#include <opencv2/calib3d.hpp>

#include <Eigen/SVD>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "anamorph/mesh/byte_reader.h"
#include "anamorph/mesh/error.h"
#include "anamorph/mesh/image_file.h"
#include "anamorph/mesh/run_program.h"
#include "anamorph/mesh/statistics.h"
#include "anamorph/scan/clean.h"
#include "colmap_model.h"
#include "anamorph/scan/marker_corners.h"
#include "anamorph/scan/marker_scale.h"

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

// COLMAP without a shell (no path needs quoting) and without a display;
// returns the seconds it took.
double RunColmap(const std::string& exe, std::vector<std::string> args, const fs::path& log) {
  const auto start = std::chrono::steady_clock::now();
  const std::string command = args.front();
  args.insert(args.begin(), exe);
  const int rc = RunProgram(args, {{}, log, {"QT_QPA_PLATFORM=offscreen"}});
  if (rc != 0)
    throw std::runtime_error("colmap " + command + " failed (exit " + std::to_string(rc) + "); the last lines of its log:\n" +
                             LastLines(log, 8));
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// The matcher's command line.
std::vector<std::string> MatcherArgs(const PhotoOptions& o, const fs::path& db, const std::string& threads) {
  std::vector<std::string> a = {o.matcher + "_matcher", "--database_path", db.string(), "--SiftMatching.use_gpu", "0",
                                "--SiftMatching.num_threads", threads};
  if (o.matcher == "sequential")
    a.insert(a.end(), {"--SequentialMatching.overlap", std::to_string(o.sequential_overlap),
                       "--SequentialMatching.quadratic_overlap", "0", "--SequentialMatching.loop_detection", "0"});
  if (o.matcher == "vocab_tree") a.insert(a.end(), {"--VocabTreeMatching.vocab_tree_path", o.vocab_tree_file});
  return a;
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
    const MarkerScale ms = ScaleFromMarkers(model, images, o);
    res.mm_per_unit = ms.mm_per_unit;
    res.mm_per_unit_error = ms.mm_per_unit_error;
    res.markers = ms.used;
    res.marker_side_spread = ms.side_spread;
    res.marker_list = ms.markers;
    res.scale_source = "aruco";
  } else {
    res.mm_per_unit = DieScale(model, o.die_diameter_mm);
    res.scale_source = "die diameter";
  }
  // Points COLMAP could only triangulate loosely are noise the segmentation
  // would have to link through.
  const bool has_errors = model.errors.size() == model.points.rows() && model.errors.size() > 0;
  const double limit =
      has_errors ? o.max_point_error * Median(std::vector<double>(model.errors.data(), model.errors.data() + model.errors.size()))
                 : std::numeric_limits<double>::infinity();
  std::vector<Eigen::Index> keep;
  for (Eigen::Index i = 0; i < model.points.rows(); ++i)
    if (!has_errors || !(model.errors[i] > limit)) keep.push_back(i);
  res.cloud.P.resize(static_cast<Eigen::Index>(keep.size()), 3);
  for (std::size_t k = 0; k < keep.size(); ++k) res.cloud.P.row(static_cast<Eigen::Index>(k)) = model.points.row(keep[k]) * res.mm_per_unit;
  res.cloud.name = "colmap model";
  res.model = std::move(model);
  return res;
}

}  // namespace

void PhotoOptions::Check() const {
  if (!(marker_size_mm >= 0 && std::isfinite(marker_size_mm)))
    throw Error("photos.marker_size_mm = " + Str(marker_size_mm) + ": must be a finite number >= 0 (0: scale from the die)");
  if (!(die_diameter_mm >= 0 && std::isfinite(die_diameter_mm)))
    throw Error("photos.die_diameter_mm = " + Str(die_diameter_mm) + ": must be a finite number >= 0 (0: not known)");
  if (marker_size_mm == 0 && !(die_diameter_mm > 0))
    throw Error("photos: give the marker size (--marker-size) or the die diameter (--die-diameter) for the scale");
  const int count = ColmapParamCount(camera_model);
  if (count < 0) throw Error("photos.camera_model = '" + camera_model + "': not a COLMAP camera model (e.g. SIMPLE_RADIAL, PINHOLE, OPENCV)");
  if (!camera_params.empty()) {
    std::vector<double> v;
    std::stringstream ss(camera_params);
    for (std::string item; std::getline(ss, item, ',');) {
      double x = 0;
      if (!ParseDouble(item, &x) || !std::isfinite(x))
        throw Error("photos.camera_params = '" + camera_params + "': '" + item + "' is not a finite number");
      v.push_back(x);
    }
    if (static_cast<int>(v.size()) != count)
      throw Error("photos.camera_params = '" + camera_params + "': camera model " + camera_model + " takes " +
                  std::to_string(count) + " comma-separated parameters, not " + std::to_string(v.size()));
    if (!(v[0] > 0)) throw Error("photos.camera_params = '" + camera_params + "': the focal length must be > 0");
  }
  if (matcher != "exhaustive" && matcher != "sequential" && matcher != "vocab_tree")
    throw Error("photos.matcher = '" + matcher + "': must be exhaustive, sequential or vocab_tree");
  if (matcher == "vocab_tree") {
    std::error_code ec;
    if (vocab_tree_file.empty() || !fs::is_regular_file(vocab_tree_file, ec))
      throw Error("photos.vocab_tree_file = '" + vocab_tree_file +
                  "': the vocab_tree matcher needs an existing COLMAP vocabulary tree file (--vocab-tree)");
  }
  if (sequential_overlap < 1 || sequential_overlap > 1000)
    throw Error("photos.sequential_overlap = " + std::to_string(sequential_overlap) + ": must be from 1 to 1000 images");
  if (max_image_size < 200 || max_image_size > 20000)
    throw Error("photos.max_image_size = " + std::to_string(max_image_size) + ": must be from 200 to 20000 px");
  if (max_features < 256 || max_features > 100000)
    throw Error("photos.max_features = " + std::to_string(max_features) + ": must be from 256 to 100000");
  if (threads < 0) throw Error("photos.threads = " + std::to_string(threads) + ": must be >= 0 (0: all cores)");
  if (!(max_point_error >= 1))
    throw Error("photos.max_point_error = " + Str(max_point_error) + ": must be >= 1 (times the median point error)");
  if (!(link_spacings >= 2 && link_spacings <= 20))
    throw Error("photos.link_spacings = " + Str(link_spacings) + ": must be from 2 to 20 point spacings");
  if (min_markers < 1) throw Error("photos.min_markers = " + std::to_string(min_markers) + ": must be >= 1");
  if (!(max_scale_error > 0 && max_scale_error < 1))
    throw Error("photos.max_scale_error = " + Str(max_scale_error) + ": must be between 0 and 1 (relative)");
  MarkerCells(dictionary);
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
  const std::string threads = o.threads > 0 ? std::to_string(o.threads) : "-1";
  std::vector<std::string> extract = {"feature_extractor", "--database_path", db.string(), "--image_path",
                                      images.string(), "--ImageReader.single_camera", "1", "--ImageReader.camera_model",
                                      o.camera_model, "--SiftExtraction.use_gpu", "0", "--SiftExtraction.num_threads",
                                      threads, "--SiftExtraction.max_image_size", std::to_string(o.max_image_size),
                                      "--SiftExtraction.max_num_features", std::to_string(o.max_features),
                                      "--SiftExtraction.first_octave", o.upsample ? "-1" : "0"};
  if (!o.camera_params.empty()) extract.insert(extract.end(), {"--ImageReader.camera_params", o.camera_params});
  std::vector<std::pair<std::string, double>> seconds;
  say("colmap feature extraction (" + std::to_string(count) + " images)");
  seconds.push_back({"extraction", RunColmap(exe, extract, workspace / "feature_extractor.log")});
  say("colmap " + o.matcher + " matching");
  seconds.push_back({"matching", RunColmap(exe, MatcherArgs(o, db, threads), workspace / "matcher.log")});
  std::vector<std::string> map = {"mapper", "--database_path", db.string(), "--image_path", images.string(),
                                  "--output_path", (workspace / "sparse").string(), "--Mapper.num_threads", threads};
  if (!o.camera_params.empty())
    map.insert(map.end(), {"--Mapper.ba_refine_focal_length", "0", "--Mapper.ba_refine_principal_point", "0",
                           "--Mapper.ba_refine_extra_params", "0"});
  say("colmap sparse mapping");
  seconds.push_back({"mapping", RunColmap(exe, map, workspace / "mapper.log")});
  PhotoResult r = Finish(LoadColmapModel(workspace / "sparse" / "0"), images, o);
  r.images = count;
  r.seconds = seconds;
  say("model: " + std::to_string(r.images_registered) + "/" + std::to_string(count) + " images, " +
      std::to_string(r.cloud.size()) + " points, " + Str(r.mm_per_unit) + " +- " + Str(r.mm_per_unit_error) +
      " mm per unit (" + r.scale_source + (r.scale_source == "aruco" ? ", " + std::to_string(r.markers) + " markers" : "") +
      "); colmap " + Str(std::round(seconds[0].second)) + " + " + Str(std::round(seconds[1].second)) + " + " +
      Str(std::round(seconds[2].second)) + " s (extraction, matching, mapping)");
  return r;
}

}  // namespace anamorph::scan
