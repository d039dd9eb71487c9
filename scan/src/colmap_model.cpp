// COLMAP sparse model import (cameras, images, points3D; .txt or .bin) with
// every count checked against the file length and every line checked whole,
// so a corrupt model is an error naming the file, never a crash or a model
// with silently zeroed values. The .bin parts are read here rather than
// through `colmap model_converter`: COLMAP 3.8 trusts the counts, and a
// points3D.bin declaring 2^40 points keeps it reading past the end for ever.
#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "anamorph/mesh/byte_reader.h"
#include "anamorph/mesh/error.h"
#include "anamorph/scan/photos.h"
#include "colmap_model.h"

namespace anamorph::scan {
namespace fs = std::filesystem;
namespace {

// COLMAP's model ids, in order, with their parameter counts.
const std::pair<const char*, int> kModels[] = {
    {"SIMPLE_PINHOLE", 3}, {"PINHOLE", 4},         {"SIMPLE_RADIAL", 4},         {"RADIAL", 5},
    {"OPENCV", 8},         {"OPENCV_FISHEYE", 8},  {"FULL_OPENCV", 12},          {"FOV", 5},
    {"SIMPLE_RADIAL_FISHEYE", 4}, {"RADIAL_FISHEYE", 5}, {"THIN_PRISM_FISHEYE", 12}};
constexpr int kModelCount = static_cast<int>(std::size(kModels));

std::string Quoted(const fs::path& p) { return "COLMAP file '" + p.string() + "'"; }

// An empty text file is a model part with no entries (no image registered).
std::string ReadModelFile(const fs::path& p) {
  std::error_code ec;
  if (fs::is_regular_file(p, ec) && fs::file_size(p, ec) == 0 && !ec) return "";
  return ReadFileBytes(p, Quoted(p));
}

// The pose COLMAP stores: world-to-camera, quaternion (w x y z) then translation.
Eigen::Isometry3d Pose(const double q[4], const double t[3], const std::string& at) {
  const Eigen::Quaterniond quaternion(q[0], q[1], q[2], q[3]);
  for (int k = 0; k < 4; ++k)
    if (!std::isfinite(q[k])) throw Error(at + ": the quaternion has a non-finite component");
  for (int k = 0; k < 3; ++k)
    if (!std::isfinite(t[k])) throw Error(at + ": the translation has a non-finite component");
  if (!(quaternion.norm() > 1e-12)) throw Error(at + ": the quaternion is zero; it is not a rotation");
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = quaternion.normalized().toRotationMatrix();
  T.translation() = Eigen::Vector3d(t[0], t[1], t[2]);
  return T;
}

void CheckCamera(const ColmapCamera& c, const std::string& at) {
  if (c.width <= 0 || c.height <= 0) {
    throw Error(at + ": camera " + std::to_string(c.id) + " has size " + std::to_string(c.width) + " x " +
                std::to_string(c.height) + "; width and height must be positive");
  }
  for (double p : c.params)
    if (!std::isfinite(p)) throw Error(at + ": camera " + std::to_string(c.id) + " has a non-finite parameter");
}

// Ids unique, every image's camera present: the importer looks them up.
void CheckReferences(const ColmapModel& m, const fs::path& dir) {
  std::set<int> cameras, images;
  for (const ColmapCamera& c : m.cameras) {
    if (!cameras.insert(c.id).second) {
      throw Error("COLMAP model '" + dir.string() + "': camera id " + std::to_string(c.id) + " appears twice");
    }
  }
  for (const ColmapImage& im : m.images) {
    if (!images.insert(im.id).second) {
      throw Error("COLMAP model '" + dir.string() + "': image id " + std::to_string(im.id) + " appears twice");
    }
    if (!cameras.count(im.camera_id)) {
      throw Error("COLMAP model '" + dir.string() + "': image '" + im.name + "' uses camera " +
                  std::to_string(im.camera_id) + ", which the cameras file does not have");
    }
  }
}

int Integer(std::string_view text, std::int64_t min, const std::string& at, const char* field) {
  std::int64_t v = 0;
  if (!ParseInteger(text, min, INT32_MAX, &v)) {
    throw Error(at + ": " + field + " '" + std::string(text.substr(0, 40)) + "' is not a whole number from " +
                std::to_string(min) + " to " + std::to_string(INT32_MAX));
  }
  return static_cast<int>(v);
}

double Number(std::string_view text, const std::string& at, const char* field) {
  double v = 0;
  if (!ParseDouble(text, &v) || !std::isfinite(v)) {
    throw Error(at + ": " + field + " '" + std::string(text.substr(0, 40)) + "' is not a finite number");
  }
  return v;
}

// Calls row(line, words, at) for every line of a text part that is not a
// comment; `at` names the file and line for messages.
template <typename Row>
void ForEachLine(const fs::path& file, Row row) {
  const std::string data = ReadModelFile(file);
  ByteReader lines(data, Quoted(file));
  int line_no = 0;
  for (std::string_view line; lines.Line(&line);) {
    ++line_no;
    const std::vector<std::string_view> w = Words(line);
    if (!w.empty() && w[0][0] == '#') continue;
    row(line, w, Quoted(file) + " line " + std::to_string(line_no));
  }
}

// Calls record(in, at) for each of the records a binary part declares, after
// checking that the file can hold that many of at least `min_bytes` each;
// at() names the record for a message (built only when one is needed).
template <typename Record>
void ForEachRecord(const fs::path& file, const std::string& plural, const std::string& singular, std::uint64_t min_bytes,
                   Record record) {
  const std::string data = ReadModelFile(file);
  ByteReader in(data, Quoted(file));
  const auto n = in.ReadLE<std::uint64_t>("the " + singular + " count");
  in.RequireRecords(n, min_bytes, plural);
  for (std::uint64_t i = 0; i < n; ++i) record(in, [&] { return Quoted(file) + " " + singular + " " + std::to_string(i); });
}

void SetPoints(const std::vector<Eigen::Vector3d>& points, const std::vector<double>& errors, ColmapModel* m) {
  m->points.resize(static_cast<Eigen::Index>(points.size()), 3);
  m->errors.resize(static_cast<Eigen::Index>(points.size()));
  for (std::size_t i = 0; i < points.size(); ++i) m->points.row(i) = points[i].transpose(), m->errors[i] = errors[i];
}

// What is wrong with a point, or "" when nothing is.
std::string PointProblem(const Eigen::Vector3d& p, double error) {
  if (!p.allFinite()) return "a coordinate is not finite";
  if (!(error >= 0) || !std::isfinite(error)) return "the reprojection error " + Str(error) + " is negative or not finite";
  return "";
}

ColmapModel LoadText(const fs::path& dir) {
  ColmapModel m;
  ForEachLine(dir / "cameras.txt", [&](std::string_view, const std::vector<std::string_view>& w, const std::string& at) {
    if (w.empty()) return;
    if (w.size() < 4) throw Error(at + ": expected 'CAMERA_ID MODEL WIDTH HEIGHT PARAMS[]'");
    ColmapCamera c;
    c.id = Integer(w[0], 0, at, "camera id");
    c.model = std::string(w[1].substr(0, 40));
    const int count = ColmapParamCount(c.model);
    if (count < 0) throw Error(at + ": unknown camera model '" + c.model + "'");
    c.width = Integer(w[2], 0, at, "width");
    c.height = Integer(w[3], 0, at, "height");
    if (static_cast<int>(w.size()) - 4 != count) {
      throw Error(at + ": camera model " + c.model + " has " + std::to_string(count) + " parameters, the line gives " +
                  std::to_string(w.size() - 4));
    }
    for (std::size_t k = 4; k < w.size(); ++k) c.params.push_back(Number(w[k], at, "parameter"));
    CheckCamera(c, at);
    m.cameras.push_back(c);
  });
  // Two lines per image; the second (its 2D points) may be empty.
  bool expect_header = true;
  ForEachLine(dir / "images.txt", [&](std::string_view line, const std::vector<std::string_view>& w, const std::string& at) {
    if (!expect_header) {
      expect_header = true;
      return;
    }
    if (w.empty()) return;
    if (w.size() < 10) throw Error(at + ": expected 'IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME'");
    ColmapImage im;
    im.id = Integer(w[0], 0, at, "image id");
    double q[4], t[3];
    for (int k = 0; k < 4; ++k) q[k] = Number(w[1 + k], at, "quaternion component");
    for (int k = 0; k < 3; ++k) t[k] = Number(w[5 + k], at, "translation component");
    im.camera_from_world = Pose(q, t, at);
    im.camera_id = Integer(w[8], 0, at, "camera id");
    im.name = std::string(line.substr(static_cast<std::size_t>(w[9].data() - line.data())));
    while (!im.name.empty() && (im.name.back() == ' ' || im.name.back() == '\t')) im.name.pop_back();
    m.images.push_back(im);
    expect_header = false;
  });
  std::vector<Eigen::Vector3d> points;
  std::vector<double> errors;
  ForEachLine(dir / "points3D.txt", [&](std::string_view, const std::vector<std::string_view>& w, const std::string& at) {
    if (w.empty()) return;
    if (w.size() < 8) throw Error(at + ": expected 'POINT3D_ID X Y Z R G B ERROR TRACK[]'");
    Eigen::Vector3d p;
    for (int k = 0; k < 3; ++k) p[k] = Number(w[1 + k], at, "coordinate");
    const double error = Number(w[7], at, "reprojection error");
    if (const std::string why = PointProblem(p, error); !why.empty()) throw Error(at + ": " + why);
    points.push_back(p);
    errors.push_back(error);
  });
  SetPoints(points, errors, &m);
  return m;
}

// The binary layout of COLMAP's Reconstruction::Write*Binary, little-endian.
ColmapModel LoadBinary(const fs::path& dir) {
  ColmapModel m;
  ForEachRecord(dir / "cameras.bin", "cameras", "camera", 24, [&](ByteReader& in, const auto& record) {
    const std::string at = record();
    ColmapCamera c;
    c.id = in.ReadLE<std::int32_t>("a camera id");
    const auto model = in.ReadLE<std::int32_t>("a camera model");
    if (model < 0 || model >= kModelCount) {
      throw Error(at + ": unknown camera model id " + std::to_string(model) + " (0.." + std::to_string(kModelCount - 1) + ")");
    }
    c.model = kModels[model].first;
    const auto width = in.ReadLE<std::uint64_t>("a camera width");
    const auto height = in.ReadLE<std::uint64_t>("a camera height");
    if (width > INT32_MAX || height > INT32_MAX)
      throw Error(at + ": image size " + std::to_string(width) + " x " + std::to_string(height) + " is out of range");
    c.width = static_cast<int>(width), c.height = static_cast<int>(height);
    for (int k = 0; k < kModels[model].second; ++k) c.params.push_back(in.ReadLE<double>("a camera parameter"));
    CheckCamera(c, at);
    m.cameras.push_back(c);
  });
  ForEachRecord(dir / "images.bin", "images", "image", 4 + 56 + 4 + 1 + 8, [&](ByteReader& in, const auto& record) {
    const std::string at = record();
    ColmapImage im;
    im.id = in.ReadLE<std::int32_t>("an image id");
    double q[4], t[3];
    for (double& v : q) v = in.ReadLE<double>("a quaternion");
    for (double& v : t) v = in.ReadLE<double>("a translation");
    im.camera_from_world = Pose(q, t, at);
    im.camera_id = in.ReadLE<std::int32_t>("a camera id");
    for (char c; (c = in.Bytes(1, "an image name (no terminating NUL)")[0]) != '\0';) im.name += c;
    const auto points2d = in.ReadLE<std::uint64_t>("a 2D point count");
    in.RequireRecords(points2d, 24, "2D points");
    in.Skip(points2d * 24, "2D points");
    m.images.push_back(im);
  });
  std::vector<Eigen::Vector3d> points;
  std::vector<double> errors;
  ForEachRecord(dir / "points3D.bin", "points", "point", 8 + 24 + 3 + 8 + 8, [&](ByteReader& in, const auto& at) {
    in.Skip(8, "a point id");
    Eigen::Vector3d p;
    for (int k = 0; k < 3; ++k) p[k] = in.ReadLE<double>("a point");
    in.Skip(3, "a point colour");
    const double error = in.ReadLE<double>("a reprojection error");
    if (const std::string why = PointProblem(p, error); !why.empty()) throw Error(at() + ": " + why);
    points.push_back(p);
    errors.push_back(error);
    const auto track = in.ReadLE<std::uint64_t>("a track length");
    in.RequireRecords(track, 8, "track entries");
    in.Skip(track * 8, "track entries");
  });
  SetPoints(points, errors, &m);
  return m;
}

}  // namespace

int ColmapParamCount(const std::string& model) {
  for (const auto& [name, count] : kModels)
    if (model == name) return count;
  return -1;
}

ColmapModel LoadColmapModel(const fs::path& dir) {
  for (const fs::path& d : {dir, dir / "sparse" / "0", dir / "0"}) {
    ColmapModel m;
    if (fs::exists(d / "cameras.txt") && fs::exists(d / "images.txt") && fs::exists(d / "points3D.txt")) {
      m = LoadText(d);
    } else if (fs::exists(d / "cameras.bin") && fs::exists(d / "images.bin") && fs::exists(d / "points3D.bin")) {
      m = LoadBinary(d);
    } else {
      continue;
    }
    CheckReferences(m, d);
    return m;
  }
  throw Error("COLMAP folder '" + dir.string() +
              "' holds no model (cameras, images and points3D as .txt or .bin, there or in sparse/0); "
              "run the mapper first or point to the model folder");
}

}  // namespace anamorph::scan
