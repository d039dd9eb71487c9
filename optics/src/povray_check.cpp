#include "anamorph/optics/povray_check.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>

#include "anamorph/mesh/atomic_file.h"
#include "anamorph/mesh/error.h"
#include "anamorph/mesh/image_file.h"
#include "anamorph/mesh/run_program.h"
#include "anamorph/mesh/statistics.h"
#include "anamorph/optics/verification.h"

namespace anamorph::optics {
namespace {

std::string V3(const Eigen::Vector3d& v) {
  char text[128];
  std::snprintf(text, sizeof text, "<%.17g, %.17g, %.17g>", v.x(), v.y(), v.z());
  return text;
}

// POV-Ray's `matrix` keyword: the 3x3 linear part row by row (as it maps
// row vectors), then the translation.
std::string Matrix(const Eigen::Affine3d& t) {
  const Eigen::Matrix3d m = t.linear();
  std::ostringstream s;
  s.precision(17);
  s << "matrix <";
  for (int col = 0; col < 3; ++col) {
    for (int row = 0; row < 3; ++row) s << m(row, col) << ", ";
  }
  s << t.translation().x() << ", " << t.translation().y() << ", " << t.translation().z() << ">";
  return s.str();
}

std::string PovMaterial(const ElementSpec& e) {
  if (e.material == Material::kMirror) {
    return "texture { pigment { rgb 0 } finish { ambient 0 diffuse 0 specular 0 reflection 1 } }";
  }
  // Fully transparent and colourless: a refracted ray carries all of its light.
  char text[256];
  std::snprintf(text, sizeof text,
                "texture { pigment { rgbf <1, 1, 1, 1> } finish { ambient 0 diffuse 0 specular 0 reflection 0 } } "
                "interior { ior %.17g }",
                e.ior);
  return text;
}

// A closed element as an exact POV-Ray primitive where one exists.
bool WritePrimitive(std::ostream& out, const ElementSpec& e) {
  if (!e.analytic || !e.shape) return false;
  const ShapeSpec& s = *e.shape;
  std::string body;
  char text[256];
  switch (s.type) {
    case ShapeType::kSphere:
      std::snprintf(text, sizeof text, "sphere { <0, 0, 0>, %.17g", s.radius);
      break;
    case ShapeType::kCylinder:
      std::snprintf(text, sizeof text, "cylinder { <0, 0, 0>, <0, 0, %.17g>, %.17g%s", s.height, s.radius,
                    s.capped ? "" : " open");
      break;
    case ShapeType::kCone:
      std::snprintf(text, sizeof text, "cone { <0, 0, 0>, %.17g, <0, 0, %.17g>, 0%s", s.radius, s.height,
                    s.capped ? "" : " open");
      break;
    default: return false;  // open surfaces: mirrors only, written as meshes
  }
  out << "// " << e.name << "\n" << text << "\n  " << PovMaterial(e) << "\n  " << Matrix(e.placement.WorldFromLocal()) << "\n}\n";
  return true;
}

void WriteMesh(std::ostream& out, const mesh::TriMesh& m, const std::string& name, const std::string& material,
               bool closed) {
  out << "// " << name << "\nmesh2 {\n  vertex_vectors { " << m.NumVertices();
  for (int i = 0; i < m.NumVertices(); ++i) out << ",\n    " << V3(m.V.row(i).transpose());
  out << " }\n";
  if (m.HasNormals()) {
    out << "  normal_vectors { " << m.NumVertices();
    for (int i = 0; i < m.NumVertices(); ++i) out << ",\n    " << V3(m.N.row(i).transpose());
    out << " }\n";
  }
  out << "  face_indices { " << m.NumFaces();
  for (int f = 0; f < m.NumFaces(); ++f) out << ",\n    <" << m.F(f, 0) << ", " << m.F(f, 1) << ", " << m.F(f, 2) << ">";
  out << " }\n";
  if (closed) out << "  inside_vector <0.2718, 0.5772, 0.7071>\n";
  out << "  " << material << "\n}\n";
}

std::string Glow(double r, double g, double b) {
  char text[160];
  std::snprintf(text, sizeof text, "texture { pigment { rgb <%.17g, %.17g, %.17g> } finish { ambient 0 diffuse 0 emission 1 } }",
                r, g, b);
  return text;
}

// Face f glows in the colour (f + 1) written in base 256: R, G, B. Or, for
// barycentric colouring, corner i of every face in the i-th primary, which
// POV-Ray interpolates across the face.
void WriteSculptureMesh(std::ostream& out, const mesh::TriMesh& m, PovrayColouring colouring) {
  if (m.NumFaces() >= (1 << 24) - 1) throw Error("POV-Ray check: more than 2^24 - 2 faces cannot be told apart by colour");
  const bool ids = colouring == PovrayColouring::kFaceIds;
  out << "// the deformed sculpture, glowing: " << (ids ? "one colour per face" : "barycentric colours")
      << "\nmesh2 {\n  vertex_vectors { " << m.NumVertices();
  for (int i = 0; i < m.NumVertices(); ++i) out << ",\n    " << V3(m.V.row(i).transpose());
  out << " }\n  texture_list { " << (ids ? m.NumFaces() : 3);
  if (ids) {
    for (int f = 0; f < m.NumFaces(); ++f) {
      const int id = f + 1;
      out << ",\n    " << Glow((id >> 16) / 255.0, ((id >> 8) & 255) / 255.0, (id & 255) / 255.0);
    }
  } else {
    out << ",\n    " << Glow(1, 0, 0) << ",\n    " << Glow(0, 1, 0) << ",\n    " << Glow(0, 0, 1);
  }
  out << " }\n  face_indices { " << m.NumFaces();
  for (int f = 0; f < m.NumFaces(); ++f) {
    out << ",\n    <" << m.F(f, 0) << ", " << m.F(f, 1) << ", " << m.F(f, 2) << ">, ";
    if (ids) out << f;
    else out << "0, 1, 2";
  }
  out << " }\n}\n";
}

// Renders `scene` in `dir` as NAME.pov to NAME.png and reads the image back.
cv::Mat RenderPng(const std::string& scene, const CameraSpec& camera, const std::filesystem::path& work_dir,
                  const std::string& name, const PovrayOptions& options) {
  options.Check();
  std::filesystem::create_directories(work_dir);
  const std::filesystem::path dir = std::filesystem::absolute(work_dir);
  const std::string pov = name + ".pov", png = name + ".png";
  WriteTextAtomically(dir / pov, scene);
  std::filesystem::remove(dir / png);
  // No anti-aliasing, no dithering, linear output: every pixel is one ray's exact colour.
  const std::vector<std::string> command = {options.program, "-D", "-A", "+FN8", "File_Gamma=1.0", "+I" + pov,
                                            "+O" + png,      "+W" + std::to_string(camera.width),
                                            "+H" + std::to_string(camera.height)};
  const std::filesystem::path log = dir / (name + ".log");
  const int status = RunProgram(command, {dir, log, {}});
  if (status != 0 || !std::filesystem::exists(dir / png)) {
    throw Error("POV-Ray check: '" + options.program + "' failed (exit " + std::to_string(status) + ") in " +
                dir.string() + "; the end of " + log.string() + ":\n" + LastLines(log, 8) +
                "(is POV-Ray installed? scripts/setup.sh installs it)");
  }
  const cv::Mat image = ReadColourImage(dir / png);
  if (image.rows != camera.height || image.cols != camera.width) {
    throw Error("POV-Ray check: " + (dir / png).string() + " is not " + std::to_string(camera.width) + "x" +
                std::to_string(camera.height));
  }
  return image;
}

std::vector<int> FaceIdsOf(const cv::Mat& image) {
  std::vector<int> ids(static_cast<size_t>(image.cols) * image.rows);
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      const cv::Vec3b bgr = image.at<cv::Vec3b>(y, x);
      ids[static_cast<size_t>(y) * image.cols + x] = (bgr[2] << 16 | bgr[1] << 8 | bgr[0]) - 1;
    }
  }
  return ids;
}

double DistanceToSegment(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double t = ab.squaredNorm() > 0 ? std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

// 0 inside the triangle (either winding), else the distance to its nearest edge.
double DistanceToTriangle(const Eigen::Vector2d& p, const Eigen::Vector2d q[3]) {
  const auto side = [&](int i) {
    const Eigen::Vector2d e = q[(i + 1) % 3] - q[i], r = p - q[i];
    return e.x() * r.y() - e.y() * r.x();
  };
  const double s0 = side(0), s1 = side(1), s2 = side(2);
  if ((s0 >= 0 && s1 >= 0 && s2 >= 0) || (s0 <= 0 && s1 <= 0 && s2 <= 0)) return 0;
  return std::min({DistanceToSegment(p, q[0], q[1]), DistanceToSegment(p, q[1], q[2]), DistanceToSegment(p, q[2], q[0])});
}

}  // namespace

void PovrayOptions::Check() const {
  if (program.empty()) throw Error("POV-Ray check: program is empty; give the povray executable");
  if (max_trace_level < 1 || max_trace_level > 256) {
    throw Error("POV-Ray check: max_trace_level = " + std::to_string(max_trace_level) + ": must be in 1..256");
  }
}

std::string PovrayScene(const Installation& installation, const std::vector<OpticalElement>& optics,
                        const mesh::TriMesh& sculpture, const CameraSpec& camera, const PovrayOptions& options) {
  options.Check();
  if (optics.size() != installation.optics.size()) throw Error("POV-Ray check: one optical element per installation element");
  const Camera cam(camera);
  // Our camera's basis, given to POV-Ray explicitly (no look_at: that would
  // recompute it in POV-Ray's left-handed convention): screen x in [-0.5,
  // 0.5] along `right`, y along `up`, as Camera::PixelRay spans the image.
  const Eigen::Vector3d forward = (camera.look_at - camera.eye).normalized();
  const Ray centre = cam.PixelRay(camera.width / 2.0, camera.height / 2.0);
  const Ray right_edge = cam.PixelRay(camera.width, camera.height / 2.0);
  const Ray top_edge = cam.PixelRay(camera.width / 2.0, 0);
  const Eigen::Vector3d d = centre.direction / centre.direction.dot(forward);
  const Eigen::Vector3d right = 2 * (right_edge.direction / right_edge.direction.dot(forward) - d);
  const Eigen::Vector3d up = 2 * (top_edge.direction / top_edge.direction.dot(forward) - d);
  std::ostringstream out;
  out << "// Written by anamorph: an independent face-id render of the physical view.\n"
      << "#version 3.7;\nglobal_settings { assumed_gamma 1.0 max_trace_level " << options.max_trace_level
      << " adc_bailout 0 ambient_light 0 }\nbackground { rgb 0 }\n"
      << "camera { perspective location " << V3(camera.eye) << "\n  direction " << V3(d) << "\n  right " << V3(right)
      << "\n  up " << V3(up) << " }\n";
  for (size_t i = 0; i < optics.size(); ++i) {
    const ElementSpec& spec = installation.optics[i];
    if (WritePrimitive(out, spec)) continue;
    WriteMesh(out, optics[i].mesh, spec.name, PovMaterial(spec), spec.material == Material::kDielectric);
  }
  WriteSculptureMesh(out, sculpture, options.colouring);
  return out.str();
}

std::vector<int> RenderFaceIdsWithPovray(const std::string& scene, const CameraSpec& camera,
                                         const std::filesystem::path& work_dir, const PovrayOptions& options) {
  return FaceIdsOf(RenderPng(scene, camera, work_dir, "scene", options));
}

PovrayView RenderPhysicalViewWithPovray(const Installation& installation, const std::vector<OpticalElement>& optics,
                                        const mesh::TriMesh& sculpture, const CameraSpec& camera,
                                        const std::filesystem::path& work_dir, const PovrayOptions& options) {
  PovrayOptions by = options;
  by.colouring = PovrayColouring::kFaceIds;
  PovrayView view;
  view.width = camera.width;
  view.height = camera.height;
  view.face = FaceIdsOf(RenderPng(PovrayScene(installation, optics, sculpture, camera, by), camera, work_dir, "ids", by));
  by.colouring = PovrayColouring::kBarycentric;
  const cv::Mat weights =
      RenderPng(PovrayScene(installation, optics, sculpture, camera, by), camera, work_dir, "barycentric", by);
  view.barycentric.assign(view.face.size(), Eigen::Vector3f::Zero());
  for (int y = 0; y < weights.rows; ++y) {
    for (int x = 0; x < weights.cols; ++x) {
      const size_t k = static_cast<size_t>(y) * weights.cols + x;
      const cv::Vec3b bgr = weights.at<cv::Vec3b>(y, x);
      const Eigen::Vector3f b(bgr[2], bgr[1], bgr[0]);
      // Rounded to 8 bits each, the three may not sum to 255 exactly.
      if (view.face[k] >= 0 && b.sum() > 0) view.barycentric[k] = b / b.sum();
    }
  }
  return view;
}

ImageErrors PovrayImageErrors(const std::vector<int>& intended, const PovrayView& physical, const mesh::TriMesh& target,
                              const mesh::Faces& physical_faces, const CameraSpec& camera) {
  const size_t n = static_cast<size_t>(camera.width) * camera.height;
  if (intended.size() != n || physical.face.size() != n || physical.barycentric.size() != n) {
    throw Error("PovrayImageErrors: the images are not the camera's size");
  }
  const Camera cam(camera);
  std::vector<double> errors;
  for (int y = 0; y < camera.height; ++y) {
    for (int x = 0; x < camera.width; ++x) {
      const size_t k = static_cast<size_t>(y) * camera.width + x;
      const int f = physical.face[k];
      if (intended[k] < 0 || f < 0 || f >= physical_faces.rows()) continue;
      const Eigen::Vector3f& b = physical.barycentric[k];
      const Eigen::Vector3d p = PointOnFace(target.V, physical_faces.row(f), b.y(), b.z());
      const auto projected = cam.Project(p);
      errors.push_back(projected ? (*projected - Eigen::Vector2d(x + 0.5, y + 0.5)).norm()
                                 : std::numeric_limits<double>::infinity());
    }
  }
  ImageErrors e;
  e.both_pixels = static_cast<int>(errors.size());
  if (errors.empty()) return e;
  e.max_px = *std::max_element(errors.begin(), errors.end());
  e.median_px = Quantile(errors, 0.5);
  e.p95_px = Quantile(std::move(errors), 0.95);
  return e;
}

double ImageAgreement(const std::vector<int>& intended, const std::vector<int>& physical, const mesh::TriMesh& target,
                      const mesh::Faces& physical_faces, const CameraSpec& camera, double tolerance_px) {
  const size_t n = static_cast<size_t>(camera.width) * camera.height;
  if (intended.size() != n || physical.size() != n) throw Error("ImageAgreement: the images are not the camera's size");
  const Camera cam(camera);
  long agree = 0, any = 0;
  for (int y = 0; y < camera.height; ++y) {
    for (int x = 0; x < camera.width; ++x) {
      const size_t k = static_cast<size_t>(y) * camera.width + x;
      const bool in_intended = intended[k] >= 0, in_physical = physical[k] >= 0 && physical[k] < physical_faces.rows();
      if (!in_intended && !in_physical) continue;
      ++any;
      if (!in_intended || !in_physical) continue;
      // Where the target triangle of the face seen here falls in the image.
      Eigen::Vector2d q[3];
      bool in_front = true;
      for (int i = 0; i < 3; ++i) {
        const auto p = cam.Project(target.V.row(physical_faces(physical[k], i)).transpose());
        if (!p) in_front = false;
        else q[i] = *p;
      }
      if (in_front && DistanceToTriangle(Eigen::Vector2d(x + 0.5, y + 0.5), q) <= tolerance_px) ++agree;
    }
  }
  return any == 0 ? 1.0 : double(agree) / any;
}

}  // namespace anamorph::optics
