#include "pcd_reader.h"

#include <cstring>
#include <vector>

#include "anamorph/mesh/byte_reader.h"
#include "anamorph/mesh/error.h"
#include "lzf.h"

namespace anamorph::scan {
namespace {

constexpr std::uint64_t kMaxPointBytes = std::uint64_t{1} << 26;  // keeps POINTS x size within 64 bits

struct Field {
  std::string name;
  int size = 4;     // bytes per value
  char type = 'F';  // F float, I signed, U unsigned
  int count = 1;    // values per point
};

struct Header {
  std::vector<Field> fields;
  std::uint64_t points = 0;
  std::string data;  // ascii, binary, binary_compressed
  std::size_t body_offset = 0;
  int body_line = 1;
};

Header ParseHeader(std::string_view data, const std::string& what) {
  ByteReader reader(data, what);
  Header h;
  std::int64_t width = -1, height = 1, points = -1;
  bool have_size = false, have_type = false, have_count = false;
  std::vector<std::string_view> sizes, types, counts;
  std::string_view line;
  int line_no = 0;
  while (h.data.empty()) {
    if (!reader.Line(&line)) throw Error(what + ": the header has no DATA line; the file is truncated or not a PCD file");
    ++line_no;
    const std::vector<std::string_view> w = Words(line);
    if (w.empty() || w[0][0] == '#') continue;
    const std::string at = what + " header line " + std::to_string(line_no);
    const std::string key(w[0]);
    auto integer = [&](std::int64_t max) {
      std::int64_t v = 0;
      if (w.size() != 2 || !ParseInteger(w[1], 0, max, &v)) {
        throw Error(at + ": " + key + " needs one whole number from 0 to " + std::to_string(max));
      }
      return v;
    };
    if (key == "VERSION" || key == "VIEWPOINT") continue;
    if (key == "FIELDS" || key == "COLUMNS") {
      for (std::size_t k = 1; k < w.size(); ++k) h.fields.push_back({std::string(w[k])});
    } else if (key == "SIZE") {
      sizes.assign(w.begin() + 1, w.end()), have_size = true;
    } else if (key == "TYPE") {
      types.assign(w.begin() + 1, w.end()), have_type = true;
    } else if (key == "COUNT") {
      counts.assign(w.begin() + 1, w.end()), have_count = true;
    } else if (key == "WIDTH") {
      width = integer(INT32_MAX);
    } else if (key == "HEIGHT") {
      height = integer(INT32_MAX);
    } else if (key == "POINTS") {
      points = integer(INT32_MAX);
    } else if (key == "DATA") {
      if (w.size() != 2 || (w[1] != "ascii" && w[1] != "binary" && w[1] != "binary_compressed")) {
        throw Error(at + ": DATA must be ascii, binary or binary_compressed");
      }
      h.data = std::string(w[1]);
    } else {
      throw Error(at + ": unknown header keyword '" + std::string(key.substr(0, 40)) + "'");
    }
  }
  if (h.fields.empty()) throw Error(what + ": the header has no FIELDS line");
  if (!have_size || !have_type) throw Error(what + ": the header needs SIZE and TYPE lines");
  const std::size_t n = h.fields.size();
  if (sizes.size() != n || types.size() != n || (have_count && counts.size() != n)) {
    throw Error(what + ": FIELDS names " + std::to_string(n) + " fields, but SIZE has " + std::to_string(sizes.size()) +
                ", TYPE " + std::to_string(types.size()) +
                (have_count ? ", COUNT " + std::to_string(counts.size()) : std::string()) + " entries");
  }
  for (std::size_t k = 0; k < n; ++k) {
    Field& f = h.fields[k];
    std::int64_t size = 0, count = 1;
    if (!ParseInteger(sizes[k], 1, 8, &size)) throw Error(what + ": SIZE of field '" + f.name + "' must be 1, 2, 4 or 8");
    if (have_count && !ParseInteger(counts[k], 1, 1 << 20, &count)) {
      throw Error(what + ": COUNT of field '" + f.name + "' must be a whole number from 1 to " + std::to_string(1 << 20));
    }
    f.size = static_cast<int>(size), f.count = static_cast<int>(count);
    f.type = types[k].size() == 1 ? types[k][0] : '?';
    const bool valid = (f.type == 'F' && (f.size == 4 || f.size == 8)) ||
                       ((f.type == 'I' || f.type == 'U') && (f.size == 1 || f.size == 2 || f.size == 4 || f.size == 8));
    if (!valid) {
      throw Error(what + ": field '" + f.name + "' has TYPE '" + std::string(types[k].substr(0, 8)) + "' and SIZE " +
                  std::to_string(f.size) + "; expected F 4/8, I or U 1/2/4/8");
    }
  }
  if (width < 0) throw Error(what + ": the header has no WIDTH line");
  if (points < 0) points = width * height;
  if (width * height != points) {
    throw Error(what + ": WIDTH x HEIGHT = " + std::to_string(width) + " x " + std::to_string(height) +
                " does not match POINTS " + std::to_string(points));
  }
  h.points = static_cast<std::uint64_t>(points);
  h.body_offset = reader.offset();
  h.body_line = line_no + 1;
  return h;
}

double Decode(const char* bytes, const Field& f) {
  auto get = [&](auto v) {
    std::memcpy(&v, bytes, sizeof v);
    return static_cast<double>(v);
  };
  if (f.type == 'F') return f.size == 4 ? get(float{}) : get(double{});
  if (f.type == 'I') {
    switch (f.size) {
      case 1: return get(std::int8_t{});
      case 2: return get(std::int16_t{});
      case 4: return get(std::int32_t{});
      default: return get(std::int64_t{});
    }
  }
  switch (f.size) {
    case 1: return get(std::uint8_t{});
    case 2: return get(std::uint16_t{});
    case 4: return get(std::uint32_t{});
    default: return get(std::uint64_t{});
  }
}

}  // namespace

PointCloud ReadPcd(std::string_view data, const std::string& what) {
  const Header h = ParseHeader(data, what);
  // Column of each value we keep: x y z nx ny nz intensity.
  const char* kNames[7] = {"x", "y", "z", "normal_x", "normal_y", "normal_z", "intensity"};
  int field_of[7] = {-1, -1, -1, -1, -1, -1, -1};
  for (std::size_t k = 0; k < h.fields.size(); ++k) {
    for (int r = 0; r < 7; ++r) {
      if (h.fields[k].name == kNames[r]) {
        if (h.fields[k].count != 1) throw Error(what + ": field '" + h.fields[k].name + "' must have COUNT 1");
        field_of[r] = static_cast<int>(k);
      }
    }
  }
  if (field_of[0] < 0 || field_of[1] < 0 || field_of[2] < 0) {
    throw Error(what + ": the fields have no x, y and z; this is not a point cloud of positions");
  }
  const bool normals = field_of[3] >= 0 && field_of[4] >= 0 && field_of[5] >= 0, intensity = field_of[6] >= 0;
  std::uint64_t record = 0, values_per_point = 0;
  for (const Field& f : h.fields) record += std::uint64_t(f.size) * f.count, values_per_point += f.count;
  if (record > kMaxPointBytes) {
    throw Error(what + ": a point of " + std::to_string(record) + " bytes is more than the " +
                std::to_string(kMaxPointBytes) + " this reader accepts; the header is corrupt");
  }

  ByteReader body(data, what, h.body_offset);
  // Before allocating: the body must be able to hold every point.
  if (h.data == "ascii") body.RequireRecords(h.points, values_per_point, "points");
  if (h.data == "binary") body.RequireRecords(h.points, record, "points");
  std::string unpacked;
  if (h.data == "binary_compressed") {
    const std::uint32_t packed_size = body.ReadLE<std::uint32_t>("the compressed size");
    const std::uint32_t unpacked_size = body.ReadLE<std::uint32_t>("the uncompressed size");
    if (unpacked_size != h.points * record) {
      throw Error(what + ": the uncompressed size " + std::to_string(unpacked_size) + " is not POINTS x point size = " +
                  std::to_string(h.points) + " x " + std::to_string(record) + "; the header or the data is wrong");
    }
    unpacked = LzfDecompress(body.Bytes(packed_size, "the compressed data"), unpacked_size, what);
  }

  PointCloud out;
  const Eigen::Index n = static_cast<Eigen::Index>(h.points);
  out.P.resize(n, 3);
  if (normals) out.N.resize(n, 3);
  if (intensity) out.intensity.resize(n);
  auto store = [&](Eigen::Index i, int field, double v) {
    for (int r = 0; r < 7; ++r) {
      if (field_of[r] != field) continue;
      if (r < 3) out.P(i, r) = v;
      else if (r < 6) { if (normals) out.N(i, r - 3) = v; }
      else out.intensity[i] = v;
    }
  };
  if (h.data == "ascii") {
    TextTokens tokens(data.substr(body.offset()), h.body_line);
    std::string_view token;
    for (Eigen::Index i = 0; i < n; ++i) {
      for (std::size_t k = 0; k < h.fields.size(); ++k) {
        for (int c = 0; c < h.fields[k].count; ++c) {
          if (!tokens.Next(&token)) {
            throw Error(what + " is truncated: it ends at point " + std::to_string(i) + " of " + std::to_string(n) +
                        "; is the file complete?");
          }
          double v = 0;
          if (!ParseDouble(token, &v)) {
            throw Error(what + " line " + std::to_string(tokens.line()) + ": '" + std::string(token.substr(0, 40)) +
                        "' is not a number (point " + std::to_string(i) + ", field '" + h.fields[k].name + "')");
          }
          if (c == 0) store(i, static_cast<int>(k), v);
        }
      }
    }
  } else if (h.data == "binary") {
    const std::string_view rows = body.Bytes(static_cast<std::size_t>(h.points * record), "the points");
    for (Eigen::Index i = 0; i < n; ++i) {
      std::size_t offset = static_cast<std::size_t>(i) * record;
      for (std::size_t k = 0; k < h.fields.size(); ++k) {
        store(i, static_cast<int>(k), Decode(rows.data() + offset, h.fields[k]));
        offset += std::size_t(h.fields[k].size) * h.fields[k].count;
      }
    }
  } else {  // field-major: all of field 0, then all of field 1, ...
    std::size_t start = 0;
    for (std::size_t k = 0; k < h.fields.size(); ++k) {
      const Field& f = h.fields[k];
      const std::size_t stride = std::size_t(f.size) * f.count;
      for (Eigen::Index i = 0; i < n; ++i) store(i, static_cast<int>(k), Decode(unpacked.data() + start + i * stride, f));
      start += stride * static_cast<std::size_t>(n);
    }
  }
  return out;
}

}  // namespace anamorph::scan
