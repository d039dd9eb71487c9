// Marker files and marker-based rigid alignment.
#include "anamorph/scan/markers.h"

#include <Eigen/SVD>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "anamorph/mesh/atomic_file.h"
#include "anamorph/mesh/error.h"

namespace anamorph::scan {
namespace fs = std::filesystem;

std::vector<Marker> LoadMarkers(const fs::path& path, double scale_to_mm) {
  const std::string what = "marker file '" + path.string() + "'";
  std::ifstream in(path);
  if (!in) throw Error(what + " cannot be opened; check the path (one marker file per scan, in the scans' order)");
  std::vector<Marker> out;
  std::map<std::string, int> line_of;
  std::string line;
  int line_no = 0;
  bool header_allowed = true;
  while (std::getline(in, line)) {
    ++line_no;
    for (char& c : line)
      if (c == ',' || c == ';' || c == '\t' || c == '\r') c = ' ';
    std::istringstream ss(line);
    std::vector<std::string> fields;
    for (std::string f; ss >> f;) fields.push_back(f);
    if (fields.empty() || fields[0][0] == '#') continue;
    if (fields.size() != 4)
      throw Error(what + " line " + std::to_string(line_no) + ": " + std::to_string(fields.size()) +
                  " fields; expected 4: id,x,y,z");
    Marker m;
    m.id = fields[0];
    bool numeric = true;
    for (int k = 0; k < 3; ++k) {
      const std::string& f = fields[k + 1];
      const auto [end, ec] = std::from_chars(f.data(), f.data() + f.size(), m.p[k]);
      if (ec != std::errc() || end != f.data() + f.size()) numeric = false;
    }
    if (!numeric && header_allowed) {
      header_allowed = false;
      continue;
    }
    header_allowed = false;
    if (!numeric || !m.p.allFinite())
      throw Error(what + " line " + std::to_string(line_no) + ": marker '" + m.id +
                  "' has a coordinate that is not a finite number");
    if (const auto it = line_of.find(m.id); it != line_of.end())
      throw Error(what + " line " + std::to_string(line_no) + ": marker id '" + m.id + "' repeats line " +
                  std::to_string(it->second) + "; ids must be unique within a scan");
    line_of[m.id] = line_no;
    m.p *= scale_to_mm;
    out.push_back(m);
  }
  if (line_no == 0) throw Error(what + " is empty (0 lines); expected lines id,x,y,z");
  return out;  // a header alone: the scanner located no marker
}

void SaveMarkers(const fs::path& path, const std::vector<Marker>& markers) {
  std::ostringstream s;
  s.precision(10);
  s << "id,x,y,z\n";
  for (const auto& m : markers) s << m.id << "," << m.p.x() << "," << m.p.y() << "," << m.p.z() << "\n";
  WriteTextAtomically(path, s.str());
}

MarkerAlignment AlignMarkers(const std::vector<Marker>& moving, const std::vector<Marker>& fixed, double min_spread_mm) {
  MarkerAlignment a;
  std::map<std::string, Eigen::Vector3d> by_id;
  for (const auto& m : fixed) by_id[m.id] = m.p;
  std::vector<std::string> ids;
  std::vector<Eigen::Vector3d> src, dst;
  for (const auto& m : moving)
    if (const auto it = by_id.find(m.id); it != by_id.end()) ids.push_back(m.id), src.push_back(m.p), dst.push_back(it->second);
  a.shared = static_cast<int>(src.size());
  if (a.shared < 3) return a;
  Eigen::Vector3d cs = Eigen::Vector3d::Zero(), cd = Eigen::Vector3d::Zero();
  for (int k = 0; k < a.shared; ++k) cs += src[k], cd += dst[k];
  cs /= a.shared, cd /= a.shared;
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero(), S = Eigen::Matrix3d::Zero();
  for (int k = 0; k < a.shared; ++k) {
    C += (dst[k] - cd) * (src[k] - cs).transpose();
    S += (src[k] - cs) * (src[k] - cs).transpose();
  }
  // Second principal extent of the shared markers: ~0 for a line.
  const Eigen::JacobiSVD<Eigen::Matrix3d> spread(S);
  if (std::sqrt(spread.singularValues()[1] / a.shared) < min_spread_mm) return a;
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(C, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0) D(2, 2) = -1;  // no reflection
  const Eigen::Matrix3d R = svd.matrixU() * D * svd.matrixV().transpose();
  a.fixed_from_moving.linear() = R;
  a.fixed_from_moving.translation() = cd - R * cs;
  double sse = 0;
  for (int k = 0; k < a.shared; ++k) {
    const double r = (a.fixed_from_moving * src[k] - dst[k]).norm();
    sse += r * r;
    if (r >= a.worst_mm) a.worst_mm = r, a.worst_id = ids[k];
  }
  a.rms_mm = std::sqrt(sse / a.shared);
  a.ok = true;
  return a;
}

}  // namespace anamorph::scan
