#include "anamorph/mesh/ply_reader.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "anamorph/mesh/byte_reader.h"
#include "anamorph/mesh/error.h"

namespace anamorph::mesh {
namespace {

enum class Format { kAscii, kBinaryLittleEndian, kBinaryBigEndian };
enum class Type { kInt8, kUInt8, kInt16, kUInt16, kInt32, kUInt32, kFloat32, kFloat64 };

bool TypeFromName(std::string_view name, Type* type) {
  static const std::pair<std::string_view, Type> kNames[] = {
      {"char", Type::kInt8},     {"int8", Type::kInt8},       {"uchar", Type::kUInt8},   {"uint8", Type::kUInt8},
      {"short", Type::kInt16},   {"int16", Type::kInt16},     {"ushort", Type::kUInt16}, {"uint16", Type::kUInt16},
      {"int", Type::kInt32},     {"int32", Type::kInt32},     {"uint", Type::kUInt32},   {"uint32", Type::kUInt32},
      {"float", Type::kFloat32}, {"float32", Type::kFloat32}, {"double", Type::kFloat64}, {"float64", Type::kFloat64}};
  for (const auto& [n, t] : kNames) {
    if (n == name) {
      *type = t;
      return true;
    }
  }
  return false;
}

std::size_t SizeOf(Type type) {
  switch (type) {
    case Type::kInt8:
    case Type::kUInt8: return 1;
    case Type::kInt16:
    case Type::kUInt16: return 2;
    case Type::kInt32:
    case Type::kUInt32:
    case Type::kFloat32: return 4;
    case Type::kFloat64: return 8;
  }
  return 8;
}

struct Property {
  std::string name;
  Type type = Type::kFloat32;  // of the values
  bool list = false;
  Type count_type = Type::kUInt8;
};

struct Element {
  std::string name;
  std::uint64_t count = 0;
  std::vector<Property> properties;
};

struct Header {
  Format format = Format::kAscii;
  std::vector<Element> elements;
  std::size_t body_offset = 0;
  int body_line = 1;  // line number of the first body line (ASCII messages)
};

Header ParseHeader(std::string_view data, const std::string& what) {
  ByteReader reader(data, what);
  std::string_view line;
  if (!reader.Line(&line) || line != "ply") {
    throw Error(what + " is not a PLY file: it does not start with the line 'ply'");
  }
  Header header;
  bool have_format = false;
  int line_no = 1;
  while (true) {
    if (!reader.Line(&line)) {
      throw Error(what + ": the header has no 'end_header' line; the file is truncated or not a PLY file");
    }
    ++line_no;
    const std::vector<std::string_view> w = Words(line);
    const std::string at = what + " header line " + std::to_string(line_no);
    if (w.empty()) continue;
    if (w[0] == "comment" || w[0] == "obj_info") continue;
    if (w[0] == "end_header") break;
    if (w[0] == "format") {
      if (w.size() != 3) throw Error(at + ": expected 'format ascii|binary_little_endian|binary_big_endian 1.0'");
      if (w[1] == "ascii") header.format = Format::kAscii;
      else if (w[1] == "binary_little_endian") header.format = Format::kBinaryLittleEndian;
      else if (w[1] == "binary_big_endian") header.format = Format::kBinaryBigEndian;
      else throw Error(at + ": unknown format '" + std::string(w[1]) + "'; expected ascii, binary_little_endian or binary_big_endian");
      have_format = true;
    } else if (w[0] == "element") {
      std::int64_t count = 0;
      if (w.size() != 3 || !ParseInteger(w[2], 0, INT32_MAX, &count)) {
        throw Error(at + ": expected 'element NAME COUNT' with a COUNT from 0 to " + std::to_string(INT32_MAX));
      }
      for (const Element& e : header.elements) {
        if (e.name == w[1]) throw Error(at + ": element '" + std::string(w[1]) + "' is declared twice");
      }
      header.elements.push_back({std::string(w[1]), static_cast<std::uint64_t>(count), {}});
    } else if (w[0] == "property") {
      if (header.elements.empty()) throw Error(at + ": a property before any element");
      Property p;
      const bool list = w.size() >= 2 && w[1] == "list";
      if (list ? w.size() != 5 : w.size() != 3) {
        throw Error(at + ": expected 'property TYPE NAME' or 'property list COUNT_TYPE TYPE NAME'");
      }
      p.list = list;
      const std::string_view type = list ? w[3] : w[1];
      if (!TypeFromName(type, &p.type)) throw Error(at + ": unknown property type '" + std::string(type) + "'");
      if (list) {
        if (!TypeFromName(w[2], &p.count_type) || p.count_type == Type::kFloat32 || p.count_type == Type::kFloat64) {
          throw Error(at + ": list count type '" + std::string(w[2]) + "' must be an integer type");
        }
      }
      p.name = std::string(list ? w[4] : w[2]);
      header.elements.back().properties.push_back(p);
    } else {
      throw Error(at + ": unknown header keyword '" + std::string(w[0]) + "'");
    }
  }
  if (!have_format) throw Error(what + ": the header has no 'format' line");
  for (const Element& e : header.elements) {
    if (e.count > 0 && e.properties.empty()) {
      throw Error(what + ": element '" + e.name + "' declares " + std::to_string(e.count) + " items but no properties");
    }
  }
  header.body_offset = reader.offset();
  header.body_line = line_no + 1;
  return header;
}

// Values of the body, in file order, from text tokens or binary bytes.
class Body {
 public:
  Body(std::string_view data, const Header& header, const std::string& what)
      : data_(data), offset_(header.body_offset), format_(header.format), what_(what),
        tokens_(data.substr(header.body_offset), header.body_line) {}

  // Throws unless `count` items of `element` could still fit in the file.
  void RequireItems(const Element& element) const {
    std::uint64_t bytes_each = 0;
    for (const Property& p : element.properties) {
      bytes_each += format_ == Format::kAscii ? 1 : SizeOf(p.list ? p.count_type : p.type);
    }
    const std::size_t left = format_ == Format::kAscii ? tokens_left_bound() : data_.size() - offset_;
    if (bytes_each != 0 && element.count > left / bytes_each) {
      throw Error(what_ + ": the header declares " + std::to_string(element.count) + " '" + element.name +
                  "' items of at least " + std::to_string(bytes_each) + " bytes each, but only " +
                  std::to_string(left) + " bytes follow; the count is wrong or the file is truncated");
    }
  }

  double Value(Type type, const Element& e, std::uint64_t item, const Property& p) {
    if (format_ == Format::kAscii) {
      std::string_view token;
      if (!tokens_.Next(&token)) Truncated(e, item, p);
      double v = 0;
      if (!ParseDouble(token, &v)) {
        throw Error(what_ + " line " + std::to_string(tokens_.line()) + ": '" + std::string(token.substr(0, 40)) +
                    "' is not a number (element '" + e.name + "' item " + std::to_string(item) + ", property '" +
                    p.name + "')");
      }
      return v;
    }
    const std::size_t size = SizeOf(type);
    if (data_.size() - offset_ < size) Truncated(e, item, p);
    unsigned char b[8];
    std::memcpy(b, data_.data() + offset_, size);
    offset_ += size;
    if (format_ == Format::kBinaryBigEndian) std::reverse(b, b + size);
    switch (type) {
      case Type::kInt8: return static_cast<std::int8_t>(b[0]);
      case Type::kUInt8: return b[0];
      case Type::kInt16: return Get<std::int16_t>(b);
      case Type::kUInt16: return Get<std::uint16_t>(b);
      case Type::kInt32: return Get<std::int32_t>(b);
      case Type::kUInt32: return Get<std::uint32_t>(b);
      case Type::kFloat32: return Get<float>(b);
      case Type::kFloat64: return Get<double>(b);
    }
    return 0;
  }

  // A list length: a whole number the rest of the file can hold.
  std::uint64_t ListCount(const Element& e, std::uint64_t item, const Property& p) {
    const double n = Value(p.count_type, e, item, p);
    const std::size_t left = format_ == Format::kAscii ? tokens_left_bound() : data_.size() - offset_;
    const std::size_t each = format_ == Format::kAscii ? 1 : SizeOf(p.type);
    if (!(n >= 0) || n != std::floor(n) || n > static_cast<double>(left / each)) {
      throw Error(what_ + ": element '" + e.name + "' item " + std::to_string(item) + " property '" + p.name +
                  "' has a list length of " + Str(n) + ", but only " + std::to_string(left) +
                  " bytes are left; the file is truncated or corrupt");
    }
    return static_cast<std::uint64_t>(n);
  }

 private:
  template <typename T>
  static double Get(const unsigned char* b) {
    T v;
    std::memcpy(&v, b, sizeof v);
    return static_cast<double>(v);
  }
  // An upper bound of the tokens left: no more than the characters left.
  std::size_t tokens_left_bound() const { return data_.size() - offset_ - tokens_.position(); }

  [[noreturn]] void Truncated(const Element& e, std::uint64_t item, const Property& p) const {
    throw Error(what_ + " is truncated: it ends inside element '" + e.name + "' item " + std::to_string(item) + " of " +
                std::to_string(e.count) + " (property '" + p.name + "'); is the file complete?");
  }

  std::string_view data_;
  std::size_t offset_;
  Format format_;
  const std::string& what_;
  TextTokens tokens_;
};

int FindProperty(const Element& e, std::initializer_list<std::string_view> names) {
  for (std::string_view name : names) {
    for (std::size_t i = 0; i < e.properties.size(); ++i) {
      if (e.properties[i].name == name) return static_cast<int>(i);
    }
  }
  return -1;
}

std::string PropertyNames(const Element& e) {
  std::string out;
  for (const Property& p : e.properties) out += (out.empty() ? "" : ", ") + p.name;
  return out.empty() ? "none" : out;
}

std::uint8_t ColorByte(double v, Type type) {
  if (type == Type::kFloat32 || type == Type::kFloat64) v *= 255.0;
  if (!(v >= 0)) return 0;  // NaN too
  return static_cast<std::uint8_t>(std::lround(std::min(v, 255.0)));
}

void ReadVertices(Body& body, const Element& e, const std::string& what, PlyContents* out) {
  const int x = FindProperty(e, {"x"}), y = FindProperty(e, {"y"}), z = FindProperty(e, {"z"});
  if (x < 0 || y < 0 || z < 0) {
    throw Error(what + ": element 'vertex' has no x, y and z properties (it has: " + PropertyNames(e) + ")");
  }
  const int nx = FindProperty(e, {"nx", "normal_x"}), ny = FindProperty(e, {"ny", "normal_y"}),
            nz = FindProperty(e, {"nz", "normal_z"});
  const int r = FindProperty(e, {"red", "diffuse_red"}), g = FindProperty(e, {"green", "diffuse_green"}),
            b = FindProperty(e, {"blue", "diffuse_blue"});
  const int in = FindProperty(e, {"intensity", "scalar_intensity"});
  std::array<int, 10> role;
  role.fill(-1);
  const int columns[10] = {x, y, z, nx, ny, nz, r, g, b, in};
  for (int k = 0; k < 10; ++k) {
    if (columns[k] >= 0 && e.properties[columns[k]].list) {
      throw Error(what + ": vertex property '" + e.properties[columns[k]].name + "' is a list; expected one number");
    }
  }
  const bool normals = nx >= 0 && ny >= 0 && nz >= 0, colors = r >= 0 && g >= 0 && b >= 0;
  body.RequireItems(e);
  const Eigen::Index n = static_cast<Eigen::Index>(e.count);
  TriMesh& m = out->mesh;
  m.V.resize(n, 3);
  if (normals) m.N.resize(n, 3);
  if (colors) m.C.resize(n, 3);
  if (in >= 0) out->intensity.resize(n);
  std::vector<double> row(e.properties.size());
  for (std::uint64_t i = 0; i < e.count; ++i) {
    for (std::size_t k = 0; k < e.properties.size(); ++k) {
      const Property& p = e.properties[k];
      if (p.list) {
        const std::uint64_t len = body.ListCount(e, i, p);
        for (std::uint64_t j = 0; j < len; ++j) body.Value(p.type, e, i, p);
      } else {
        row[k] = body.Value(p.type, e, i, p);
      }
    }
    const Eigen::Index v = static_cast<Eigen::Index>(i);
    m.V.row(v) << row[x], row[y], row[z];
    if (normals) m.N.row(v) << row[nx], row[ny], row[nz];
    if (colors) {
      m.C.row(v) << ColorByte(row[r], e.properties[r].type), ColorByte(row[g], e.properties[g].type),
          ColorByte(row[b], e.properties[b].type);
    }
    if (in >= 0) out->intensity[v] = row[in];
  }
}

// A vertex index: a whole number naming one of the file's vertices.
int VertexIndex(double value, std::uint64_t vertex_count, const Element& e, std::uint64_t item,
                const std::string& what) {
  if (!(value >= 0) || value != std::floor(value) || value >= static_cast<double>(vertex_count)) {
    throw Error(what + ": element '" + e.name + "' item " + std::to_string(item) + " refers to vertex " + Str(value) +
                ", but the file has " + std::to_string(vertex_count) + " vertices (valid: 0.." +
                (vertex_count == 0 ? std::string("none") : std::to_string(vertex_count - 1)) + ")");
  }
  return static_cast<int>(value);
}

void ReadFaces(Body& body, const Element& e, std::uint64_t vertex_count, bool strips, const std::string& what,
               std::vector<std::array<int, 3>>* triangles) {
  if (e.count == 0) return;  // PCL writes "element face 0" without properties
  const int list = FindProperty(e, {"vertex_indices", "vertex_index"});
  if (list < 0 || !e.properties[list].list) {
    throw Error(what + ": element '" + e.name + "' has no list property 'vertex_indices' (it has: " +
                PropertyNames(e) + "); this reader cannot take its faces, convert the file to triangles");
  }
  const Property& indices = e.properties[list];
  if (indices.type == Type::kFloat32 || indices.type == Type::kFloat64) {
    throw Error(what + ": element '" + e.name + "' stores its vertex indices as floating point; expected integers");
  }
  body.RequireItems(e);
  std::vector<double> values;
  for (std::uint64_t i = 0; i < e.count; ++i) {
    for (std::size_t k = 0; k < e.properties.size(); ++k) {
      const Property& p = e.properties[k];
      if (!p.list) {
        body.Value(p.type, e, i, p);
        continue;
      }
      const std::uint64_t len = body.ListCount(e, i, p);
      if (static_cast<int>(k) != list) {
        for (std::uint64_t j = 0; j < len; ++j) body.Value(p.type, e, i, p);
        continue;
      }
      values.resize(static_cast<std::size_t>(len));
      for (std::uint64_t j = 0; j < len; ++j) values[j] = body.Value(p.type, e, i, p);
      if (!strips) {
        if (len < 3) {
          throw Error(what + ": face " + std::to_string(i) + " has " + std::to_string(len) +
                      " corners; a face needs at least 3");
        }
        int corner[3];
        corner[0] = VertexIndex(values[0], vertex_count, e, i, what);
        corner[1] = VertexIndex(values[1], vertex_count, e, i, what);
        for (std::size_t j = 2; j < len; ++j) {
          corner[2] = VertexIndex(values[j], vertex_count, e, i, what);
          triangles->push_back({corner[0], corner[1], corner[2]});
          corner[1] = corner[2];
        }
        continue;
      }
      // A strip a b c d e ... gives (a b c), (c b d), (c d e), ...: odd
      // triangles swap their first two corners to keep the winding.
      std::vector<int> strip;
      auto flush = [&] {
        for (std::size_t t = 0; t + 2 < strip.size(); ++t) {
          int a = strip[t], b = strip[t + 1];
          const int c = strip[t + 2];
          if (t % 2 == 1) std::swap(a, b);
          if (a == b || b == c || a == c) continue;  // joins two strips
          triangles->push_back({a, b, c});
        }
        strip.clear();
      };
      for (std::size_t j = 0; j < len; ++j) {
        if (values[j] == -1) {
          flush();
          continue;
        }
        strip.push_back(VertexIndex(values[j], vertex_count, e, i, what));
      }
      flush();
    }
  }
}

void SkipElement(Body& body, const Element& e) {
  body.RequireItems(e);
  for (std::uint64_t i = 0; i < e.count; ++i) {
    for (const Property& p : e.properties) {
      if (!p.list) {
        body.Value(p.type, e, i, p);
        continue;
      }
      const std::uint64_t len = body.ListCount(e, i, p);
      for (std::uint64_t j = 0; j < len; ++j) body.Value(p.type, e, i, p);
    }
  }
}

}  // namespace

PlyContents ReadPly(std::string_view data, const std::string& what, const PlyReadOptions& options) {
  const Header header = ParseHeader(data, what);
  std::uint64_t vertex_count = 0;
  bool have_vertices = false;
  for (const Element& e : header.elements) {
    if (e.name == "vertex") vertex_count = e.count, have_vertices = true;
  }
  if (!have_vertices) throw Error(what + ": the header declares no 'vertex' element");
  PlyContents out;
  Body body(data, header, what);
  std::vector<std::array<int, 3>> triangles;
  for (const Element& e : header.elements) {
    if (e.name == "vertex") {
      ReadVertices(body, e, what, &out);
    } else if (options.read_faces && (e.name == "face" || e.name == "tristrips")) {
      ReadFaces(body, e, vertex_count, e.name == "tristrips", what, &triangles);
    } else {
      const bool surface = std::any_of(e.properties.begin(), e.properties.end(), [](const Property& p) { return p.list; });
      if (options.read_faces && surface && e.count > 0 && e.name != "face" && e.name != "tristrips") {
        out.unknown_surface_elements.push_back(e.name + " (" + std::to_string(e.count) + ")");
      }
      SkipElement(body, e);
    }
  }
  out.mesh.F.resize(static_cast<Eigen::Index>(triangles.size()), 3);
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    out.mesh.F.row(static_cast<Eigen::Index>(t)) << triangles[t][0], triangles[t][1], triangles[t][2];
  }
  return out;
}

}  // namespace anamorph::mesh
