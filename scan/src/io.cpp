// Scan import through bounds-checked readers: the mesh module's PLY reader
// (vertices only), the PCD reader, the mesh module (OBJ, STL) and a small
// tolerant parser for XYZ/CSV text. No header is trusted: PCL's readers
// allocate what the header declares, so they are not used here.
#include "anamorph/scan/io.h"

#include <algorithm>
#include <bit>
#include <cctype>
#include <charconv>
#include <cstring>
#include <fstream>

#include "anamorph/mesh/atomic_file.h"
#include "anamorph/mesh/byte_reader.h"
#include "anamorph/mesh/error.h"
#include "anamorph/mesh/io.h"
#include "anamorph/mesh/ply_reader.h"
#include "pcd_reader.h"

namespace anamorph::scan {
namespace fs = std::filesystem;
namespace {

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

PointCloud FromPly(std::string_view data, const std::string& what) {
  // Faces are read and checked too: a file with broken faces is refused, not half used.
  mesh::PlyContents ply = mesh::ReadPly(data, what);
  PointCloud out;
  out.P = std::move(ply.mesh.V);
  if (ply.mesh.N.rows() == out.P.rows()) out.N = std::move(ply.mesh.N);
  if (ply.intensity.size() == out.P.rows()) out.intensity = std::move(ply.intensity);
  return out;
}

// x y z [nx ny nz] [intensity]; 3, 4, 6 or 7 numbers per line.
PointCloud ParseText(std::string_view data, const std::string& what) {
  ByteReader reader(data, what);
  std::vector<double> values;
  int columns = -1;
  std::string line;
  int line_no = 0;
  std::vector<double> row;
  for (std::string_view text; reader.Line(&text);) {
    line.assign(text);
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
      throw Error(what + " line " + std::to_string(line_no) +
                  ": not a number; expected 'x y z [nx ny nz] [intensity]'");
    }
    const int n = static_cast<int>(row.size());
    if (n != 3 && n != 4 && n != 6 && n != 7)
      throw Error(what + " line " + std::to_string(line_no) + ": " + std::to_string(n) +
                  " values; expected 3 (x y z), 4 (+ intensity), 6 (+ normal) or 7");
    if (columns < 0) columns = n;
    if (n != columns)
      throw Error(what + " line " + std::to_string(line_no) + ": " + std::to_string(n) +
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

bool IsTextExtension(const std::string& ext) {
  return ext == ".xyz" || ext == ".csv" || ext == ".txt" || ext == ".asc" || ext == ".pts";
}

void RequireKnownExtension(const std::string& ext, const std::string& what) {
  if (ext != ".ply" && ext != ".pcd" && ext != ".obj" && ext != ".stl" && !IsTextExtension(ext)) {
    throw Error(what + ": unknown format '" + ext + "'; use .ply, .pcd, .obj, .stl, .xyz, .csv or .txt");
  }
}

PointCloud ParseScan(std::string_view data, const std::string& extension, const std::string& what) {
  const std::string ext = Lower(extension);
  RequireKnownExtension(ext, what);
  PointCloud cloud;
  if (ext == ".ply") {
    cloud = FromPly(data, what);
  } else if (ext == ".pcd") {
    cloud = ReadPcd(data, what);
  } else if (ext == ".obj" || ext == ".stl") {
    const mesh::TriMesh m = mesh::ParseMesh(data, ext, what);
    cloud.P = m.V;
    if (m.HasNormals()) cloud.N = m.N;
  } else {
    cloud = ParseText(data, what);
  }
  ValidateCloud(cloud, what);
  return cloud;
}

PointCloud LoadScan(const fs::path& path, const ImportOptions& options, ImportSummary* summary) {
  options.Check();
  const std::string what = "scan file '" + path.string() + "'";
  const std::string ext = Lower(path.extension().string());
  RequireKnownExtension(ext, what);
  PointCloud cloud = ParseScan(ReadFileBytes(path, what), ext, what);
  cloud.name = path.filename().string();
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
  const bool normals = cloud.HasNormals(), intensity = cloud.HasIntensity();
  std::string out = "ply\nformat binary_little_endian 1.0\ncomment anamorph scan (mm)\nelement vertex " +
                    std::to_string(cloud.size()) + "\nproperty float x\nproperty float y\nproperty float z\n";
  if (normals) out += "property float nx\nproperty float ny\nproperty float nz\n";
  if (intensity) out += "property float intensity\n";
  out += "end_header\n";
  auto put = [&out](double v) {
    const float f = static_cast<float>(v);
    char bytes[4];
    std::memcpy(bytes, &f, 4);
    if constexpr (std::endian::native == std::endian::big) std::reverse(bytes, bytes + 4);
    out.append(bytes, 4);
  };
  out.reserve(out.size() + static_cast<std::size_t>(cloud.size()) * 4 * (3 + (normals ? 3 : 0) + (intensity ? 1 : 0)));
  for (int i = 0; i < cloud.size(); ++i) {
    for (int k = 0; k < 3; ++k) put(cloud.P(i, k));
    if (normals)
      for (int k = 0; k < 3; ++k) put(cloud.N(i, k));
    if (intensity) put(cloud.intensity[i]);
  }
  WriteTextAtomically(path, out);
}

}  // namespace anamorph::scan
