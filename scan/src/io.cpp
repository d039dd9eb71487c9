// Scan import through PCL (PLY, PCD), the mesh module (OBJ, STL) and a small
// tolerant parser for XYZ/CSV text.
#include "anamorph/scan/io.h"

#include <pcl/PCLPointCloud2.h>
#include <pcl/conversions.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <fstream>
#include <sstream>

#include "anamorph/mesh/atomic_file.h"
#include "anamorph/mesh/error.h"
#include "anamorph/mesh/io.h"

namespace anamorph::scan {
namespace fs = std::filesystem;
namespace {

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

bool HasField(const pcl::PCLPointCloud2& blob, const std::string& name) {
  return std::any_of(blob.fields.begin(), blob.fields.end(), [&](const auto& f) { return f.name == name; });
}

PointCloud FromBlob(const pcl::PCLPointCloud2& blob) {
  PointCloud out;
  if (!HasField(blob, "x") || !HasField(blob, "y") || !HasField(blob, "z")) return out;
  pcl::PointCloud<pcl::PointXYZ> xyz;
  pcl::fromPCLPointCloud2(blob, xyz);
  out.P.resize(static_cast<Eigen::Index>(xyz.size()), 3);
  for (std::size_t i = 0; i < xyz.size(); ++i) out.P.row(i) << xyz[i].x, xyz[i].y, xyz[i].z;
  if (HasField(blob, "normal_x") && HasField(blob, "normal_y") && HasField(blob, "normal_z")) {
    pcl::PointCloud<pcl::Normal> normals;
    pcl::fromPCLPointCloud2(blob, normals);
    out.N.resize(out.P.rows(), 3);
    for (std::size_t i = 0; i < normals.size(); ++i)
      out.N.row(i) << normals[i].normal_x, normals[i].normal_y, normals[i].normal_z;
  }
  if (HasField(blob, "intensity")) {
    pcl::PointCloud<pcl::Intensity> in;
    pcl::fromPCLPointCloud2(blob, in);
    out.intensity.resize(out.P.rows());
    for (std::size_t i = 0; i < in.size(); ++i) out.intensity[i] = in[i].intensity;
  }
  return out;
}

// x y z [nx ny nz] [intensity]; 3, 4, 6 or 7 numbers per line.
PointCloud LoadText(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw Error("cannot open scan file '" + path.string() + "': check the path and permissions");
  std::vector<double> values;
  int columns = -1;
  std::string line;
  int line_no = 0;
  std::vector<double> row;
  while (std::getline(in, line)) {
    ++line_no;
    for (char& c : line)
      if (c == ',' || c == ';' || c == '\t' || c == '\r') c = ' ';
    std::size_t first = line.find_first_not_of(' ');
    if (first == std::string::npos || line[first] == '#' || line[first] == '/') continue;
    row.clear();
    const char* p = line.data() + first;
    const char* end = line.data() + line.size();
    bool numeric = true;
    while (p < end) {
      while (p < end && *p == ' ') ++p;
      if (p >= end) break;
      double v = 0;
      auto [next, ec] = std::from_chars(p, end, v);
      if (ec != std::errc()) {
        // "nan"/"inf" are parsed by from_chars; anything else is text.
        numeric = false;
        break;
      }
      row.push_back(v);
      p = next;
    }
    if (!numeric) {
      if (values.empty() && columns < 0) continue;  // header line
      throw Error("scan file '" + path.string() + "' line " + std::to_string(line_no) +
                  ": not a number; expected 'x y z [nx ny nz] [intensity]'");
    }
    const int n = static_cast<int>(row.size());
    if (n != 3 && n != 4 && n != 6 && n != 7)
      throw Error("scan file '" + path.string() + "' line " + std::to_string(line_no) + ": " + std::to_string(n) +
                  " values; expected 3 (x y z), 4 (+ intensity), 6 (+ normal) or 7");
    if (columns < 0) columns = n;
    if (n != columns)
      throw Error("scan file '" + path.string() + "' line " + std::to_string(line_no) + ": " + std::to_string(n) +
                  " values where earlier lines had " + std::to_string(columns));
    values.insert(values.end(), row.begin(), row.end());
  }
  PointCloud out;
  if (columns < 0) return out;
  const Eigen::Index rows = static_cast<Eigen::Index>(values.size()) / columns;
  out.P.resize(rows, 3);
  if (columns >= 6) out.N.resize(rows, 3);
  if (columns == 4 || columns == 7) out.intensity.resize(rows);
  for (Eigen::Index i = 0; i < rows; ++i) {
    const double* v = values.data() + i * columns;
    out.P.row(i) << v[0], v[1], v[2];
    if (columns >= 6) out.N.row(i) << v[3], v[4], v[5];
    if (columns == 4) out.intensity[i] = v[3];
    if (columns == 7) out.intensity[i] = v[6];
  }
  return out;
}

}  // namespace

void ImportOptions::Check() const {
  if (units != "auto" && units != "mm" && units != "cm" && units != "m" && units != "in")
    throw Error("import.units = '" + units + "': must be one of auto, mm, cm, m, in");
}

void ValidateCloud(const PointCloud& cloud, const std::string& what) {
  if (cloud.size() == 0) throw Error(what + ": no points; is it an empty or truncated file?");
  for (Eigen::Index i = 0; i < cloud.P.rows(); ++i)
    if (!cloud.P.row(i).allFinite())
      throw Error(what + ": point " + std::to_string(i) + " has a NaN or infinite coordinate; remove invalid points " +
                  "(scanners write NaN for missing samples) and retry");
  if (cloud.HasNormals())
    for (Eigen::Index i = 0; i < cloud.N.rows(); ++i)
      if (!cloud.N.row(i).allFinite())
        throw Error(what + ": normal of point " + std::to_string(i) + " is NaN or infinite");
}

PointCloud LoadScan(const fs::path& path, const ImportOptions& options, ImportSummary* summary) {
  options.Check();
  const std::string what = "scan file '" + path.string() + "'";
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw Error(what + " does not exist or is not a file");
  if (fs::file_size(path, ec) == 0) throw Error(what + " is empty (0 bytes)");
  const std::string ext = Lower(path.extension().string());
  PointCloud cloud;
  if (ext == ".ply" || ext == ".pcd") {
    pcl::PCLPointCloud2 blob;
    const int rc = ext == ".ply" ? pcl::io::loadPLYFile(path.string(), blob) : pcl::io::loadPCDFile(path.string(), blob);
    if (rc < 0) throw Error(what + " could not be parsed as " + ext.substr(1) + "; is the file complete?");
    cloud = FromBlob(blob);
  } else if (ext == ".obj" || ext == ".stl") {
    const mesh::TriMesh m = mesh::LoadMesh(path);
    cloud.P = m.V;
    if (m.HasNormals()) cloud.N = m.N;
  } else if (ext == ".xyz" || ext == ".csv" || ext == ".txt" || ext == ".asc" || ext == ".pts") {
    cloud = LoadText(path);
  } else {
    throw Error(what + ": unknown format '" + ext + "'; use .ply, .pcd, .obj, .stl, .xyz, .csv or .txt");
  }
  cloud.name = path.filename().string();
  ValidateCloud(cloud, what);
  double scale = 1.0;
  std::string warning;
  if (options.units == "cm") scale = 10.0;
  if (options.units == "m") scale = 1000.0;
  if (options.units == "in") scale = 25.4;
  if (options.units == "auto") {
    const double diagonal = (cloud.P.colwise().maxCoeff() - cloud.P.colwise().minCoeff()).norm();
    if (diagonal < 10.0) {
      scale = 1000.0;
      warning = what + ": extent " + std::to_string(diagonal) +
                " units looks like metres; scaled by 1000 to mm (pass --units mm to keep it)";
    }
  }
  if (scale != 1.0) cloud.P *= scale;
  if (summary) *summary = ImportSummary{scale, warning};
  return cloud;
}

void SaveScan(const fs::path& path, const PointCloud& cloud) {
  ValidateCloud(cloud, "SaveScan('" + path.string() + "')");
  auto write = [&](const auto& cloud_out) {
    WriteAtomically(path, [&](const fs::path& tmp) {
      pcl::PLYWriter writer;
      if (writer.write(tmp.string(), cloud_out, true, false) < 0) throw Error("cannot write '" + path.string() + "'");
    });
  };
  const std::size_t n = static_cast<std::size_t>(cloud.size());
  if (cloud.HasNormals()) {
    pcl::PointCloud<pcl::PointXYZINormal> out;
    out.resize(n);
    for (int i = 0; i < cloud.size(); ++i) {
      auto& q = out[i];
      q.x = static_cast<float>(cloud.P(i, 0)), q.y = static_cast<float>(cloud.P(i, 1)), q.z = static_cast<float>(cloud.P(i, 2));
      q.normal_x = static_cast<float>(cloud.N(i, 0)), q.normal_y = static_cast<float>(cloud.N(i, 1)),
      q.normal_z = static_cast<float>(cloud.N(i, 2));
      q.intensity = cloud.HasIntensity() ? static_cast<float>(cloud.intensity[i]) : 0.f;
    }
    write(out);
  } else if (cloud.HasIntensity()) {
    pcl::PointCloud<pcl::PointXYZI> out;
    out.resize(n);
    for (int i = 0; i < cloud.size(); ++i) {
      auto& q = out[i];
      q.x = static_cast<float>(cloud.P(i, 0)), q.y = static_cast<float>(cloud.P(i, 1)), q.z = static_cast<float>(cloud.P(i, 2));
      q.intensity = static_cast<float>(cloud.intensity[i]);
    }
    write(out);
  } else {
    pcl::PointCloud<pcl::PointXYZ> out;
    out.resize(n);
    for (int i = 0; i < cloud.size(); ++i)
      out[i] = pcl::PointXYZ(static_cast<float>(cloud.P(i, 0)), static_cast<float>(cloud.P(i, 1)), static_cast<float>(cloud.P(i, 2)));
    write(out);
  }
}

}  // namespace anamorph::scan
