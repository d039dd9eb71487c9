#include "anamorph/optics/view_images.h"

#include <opencv2/imgproc.hpp>

#include "anamorph/chart/chart.h"
#include "anamorph/mesh/atomic_file.h"
#include "anamorph/mesh/bounding_box.h"
#include "anamorph/mesh/image_file.h"
#include "anamorph/mesh/error.h"

namespace anamorph::optics {
namespace {

cv::Mat ShadeView(const mesh::Vertices& V, const mesh::Faces& faces, const ViewBuffer& view, const Camera& camera) {
  cv::Mat image(view.height, view.width, CV_8UC3, cv::Scalar(40, 40, 40));
  const Eigen::Vector3d light = (camera.spec().eye - camera.spec().look_at).normalized();
  for (int y = 0; y < view.height; ++y) {
    for (int x = 0; x < view.width; ++x) {
      const int i = view.Index(x, y);
      auto& pixel = image.at<cv::Vec3b>(y, x);
      if (view.face[i] >= 0) {
        const Eigen::RowVector3i f = faces.row(view.face[i]);
        const Eigen::Vector3d a = V.row(f(0)), b = V.row(f(1)), c = V.row(f(2));
        const double shade = 0.25 + 0.75 * std::abs((b - a).cross(c - a).normalized().dot(light));
        pixel = cv::Vec3b(static_cast<uchar>(200 * shade), static_cast<uchar>(215 * shade), static_cast<uchar>(235 * shade));
      } else if (!view.via_optics.empty() && view.via_optics[i]) {
        pixel = cv::Vec3b(120, 80, 50);  // BGR: optics without sculpture
      }
    }
  }
  return image;
}

}  // namespace

void WriteViewPng(const std::filesystem::path& path, const mesh::Vertices& V, const mesh::Faces& faces,
                  const ViewBuffer& view, const Camera& camera) {
  WritePng(path, ShadeView(V, faces, view, camera));
}

namespace {

cv::Mat ArtifactImage(const mesh::Vertices& V, const mesh::Faces& faces, const ViewBuffer& physical, const Camera& camera,
                      const ArtifactReport& report) {
  cv::Mat image = ShadeView(V, faces, physical, camera);
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      if (report.pixel_class[physical.Index(x, y)] != kNoArtifact) image.at<cv::Vec3b>(y, x) = cv::Vec3b(30, 30, 230);
    }
  }
  const double scale = std::max(0.35, image.cols / 1000.0);
  char legend[160];
  if (report.D > 0) {
    std::snprintf(legend, sizeof legend, "artifacts (red): R %d  O %d  P %d  D %d  E %.0f px", report.R, report.O, report.P,
                  report.D, report.E);
  } else {
    std::snprintf(legend, sizeof legend, "artifacts (red): R %d  O %d  P %d  E %.0f px", report.R, report.O, report.P, report.E);
  }
  // A small preview (256 px in the studio) with D and five-digit counts
  // would cut the legend off at the right: shrink it to fit.
  int baseline = 0;
  const int width = cv::getTextSize(legend, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &baseline).width;
  const double fitted = width > image.cols - 16 ? scale * (image.cols - 16) / width : scale;
  cv::putText(image, legend, cv::Point(8, image.rows - 10), cv::FONT_HERSHEY_SIMPLEX, fitted, cv::Scalar(255, 255, 255), 1,
              cv::LINE_AA);
  return image;
}

}  // namespace

void WriteArtifactPng(const std::filesystem::path& path, const mesh::Vertices& V, const mesh::Faces& faces,
                      const ViewBuffer& physical, const Camera& camera, const ArtifactReport& report) {
  WritePng(path, ArtifactImage(V, faces, physical, camera, report));
}

std::vector<unsigned char> EncodeArtifactPng(const mesh::Vertices& V, const mesh::Faces& faces, const ViewBuffer& physical,
                                             const Camera& camera, const ArtifactReport& report) {
  return EncodePng(ArtifactImage(V, faces, physical, camera, report));
}

void WriteSideViewPng(const std::filesystem::path& path, const CameraSpec& viewer,
                      const std::vector<const mesh::TriMesh*>& optics, const mesh::TriMesh& sculpture, int size,
                      const SideViewStereo* stereo) {
  Eigen::Vector3d forward = viewer.look_at - viewer.eye;
  forward.z() = 0;
  forward = forward.norm() > 0 ? forward.normalized() : Eigen::Vector3d::UnitX();
  auto plane = [&](const Eigen::Vector3d& p) { return Eigen::Vector2d(p.dot(forward), p.z()); };
  // Fit everything into the picture with a margin.
  Eigen::AlignedBox2d extent;
  extent.extend(plane(viewer.eye));
  for (const mesh::TriMesh* m : optics) {
    for (int v = 0; v < m->NumVertices(); ++v) extent.extend(plane(m->V.row(v).transpose()));
  }
  for (int v = 0; v < sculpture.NumVertices(); ++v) extent.extend(plane(sculpture.V.row(v).transpose()));
  if (stereo) {
    for (int v = 0; v < stereo->target.rows(); ++v) extent.extend(plane(stereo->target.row(v).transpose()));
  }
  const double span = std::max(extent.sizes().maxCoeff(), 1e-9) * 1.15;
  const Eigen::Vector2d centre = extent.center();
  auto pixel = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector2d q = (plane(p) - centre) / span;
    return cv::Point(static_cast<int>((0.5 + q.x()) * size), static_cast<int>((0.5 - q.y()) * size));
  };
  cv::Mat image(size, size, CV_8UC3, cv::Scalar(250, 250, 250));
  auto draw = [&](const mesh::TriMesh& m, const cv::Scalar& colour) {
    const int stride = std::max(1, m.NumFaces() / 200000);  // a picture, not a render: bound the cost
    for (int f = 0; f < m.NumFaces(); f += stride) {
      const cv::Point corners[3] = {pixel(m.V.row(m.F(f, 0))), pixel(m.V.row(m.F(f, 1))), pixel(m.V.row(m.F(f, 2)))};
      cv::fillConvexPoly(image, corners, 3, colour, cv::LINE_AA);
    }
  };
  for (const mesh::TriMesh* m : optics) draw(*m, cv::Scalar(170, 120, 60));
  draw(sculpture, cv::Scalar(120, 150, 190));
  // The sculpture's bounding box (its 12 edges) and its size.
  const Eigen::AlignedBox3d box = mesh::BoundingBox(sculpture.V);
  for (int a = 0; a < 8; ++a) {
    for (int bit = 1; bit < 8; bit <<= 1) {
      const int b = a | bit;
      if (b == a) continue;
      cv::line(image, pixel(box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(a))),
               pixel(box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(b))), cv::Scalar(40, 40, 40), 1, cv::LINE_AA);
    }
  }
  if (stereo) {
    // Exact colours (no antialiasing), so the picture can be read back.
    const cv::Scalar served(kSideViewServedBgr[0], kSideViewServedBgr[1], kSideViewServedBgr[2]),
        unserved(kSideViewUnservedBgr[0], kSideViewUnservedBgr[1], kSideViewUnservedBgr[2]);
    const int stride = std::max<int>(1, static_cast<int>(stereo->target.rows() / 50000));
    for (int v = 0; v < stereo->target.rows(); v += stride) {
      if (!stereo->realisable[v] && !stereo->unserved[v]) continue;
      cv::circle(image, pixel(stereo->target.row(v).transpose()), 1, stereo->realisable[v] ? served : unserved,
                 cv::FILLED, cv::LINE_8);
    }
    cv::putText(image, "target: green = placed for both eyes, magenta = no position serves both", cv::Point(10, 44),
                cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(20, 20, 20), 1, cv::LINE_AA);
  }
  cv::line(image, pixel(viewer.eye), pixel(viewer.look_at), cv::Scalar(60, 60, 220), 1, cv::LINE_AA);
  cv::circle(image, pixel(viewer.eye), 5, cv::Scalar(40, 40, 220), cv::FILLED, cv::LINE_AA);
  char text[160];
  const Eigen::Vector3d s = box.sizes();
  std::snprintf(text, sizeof text, "sculpture %.0f x %.0f x %.0f mm (x y z)", s.x(), s.y(), s.z());
  cv::putText(image, text, cv::Point(10, size - 14), cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(20, 20, 20), 1, cv::LINE_AA);
  cv::putText(image, "side view: eye (red), optics (blue), deformed sculpture (tan)", cv::Point(10, 22),
              cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(20, 20, 20), 1, cv::LINE_AA);
  WritePng(path, image);
}

void WriteEnergyPlotPng(const std::filesystem::path& path, const std::vector<EnergyCurve>& curves, int width,
                        int height) {
  if (curves.empty()) throw Error("energy plot '" + path.string() + "': no points to plot");
  static const chart::Rgb kColours[] = {{30, 120, 200}, {210, 40, 40}, {40, 160, 40}, {160, 40, 160}};
  chart::Chart energy;
  energy.x = {"search iteration", "count", {}, {}};
  energy.y = {"artifact energy E", "px", 0.0, {}};  // from 0, so a halving looks like one
  for (size_t c = 0; c < curves.size(); ++c) {
    if (curves[c].points.empty())
      throw Error("energy plot '" + path.string() + "': curve \"" + curves[c].label + "\" has no points");
    chart::Series s{curves[c].label, {}, {}, kColours[c % 4], chart::Style::kLinePoints};
    for (const Eigen::Vector2d& p : curves[c].points) {
      s.x.push_back(p.x());
      s.y.push_back(p.y());
    }
    energy.series.push_back(s);
  }
  char title[128];
  std::snprintf(title, sizeof title, "Placement optimisation: E %.0f → %.0f px (best so far)", curves.front().points.front().y(),
                curves.back().points.back().y());
  energy.title = title;
  chart::WriteChartsPng(path, {energy}, {width, height});
}

void WriteMaskPng(const std::filesystem::path& path, const ArtifactReport& report, ArtifactClass which) {
  cv::Mat mask(report.height, report.width, CV_8UC1);
  for (int i = 0; i < report.width * report.height; ++i) mask.data[i] = report.pixel_class[i] == which ? 255 : 0;
  WritePng(path, mask);
}

void WriteErrorPng(const std::filesystem::path& path, const VerificationStats& stats, const ViewBuffer& intended,
                   const ViewBuffer& physical) {
  cv::Mat image(stats.height, stats.width, CV_8UC3, cv::Scalar(0, 0, 0));
  for (int y = 0; y < stats.height; ++y) {
    for (int x = 0; x < stats.width; ++x) {
      const int i = intended.Index(x, y);
      const bool a = intended.face[i] >= 0, b = physical.face[i] >= 0;
      auto& pixel = image.at<cv::Vec3b>(y, x);
      if (a && b) {
        const double e = std::min(3.0, double(stats.error_px[i]));
        const double red = std::min(1.0, e), green = e <= 1 ? 1.0 : std::max(0.0, 1 - (e - 1) / 2);
        pixel = cv::Vec3b(0, static_cast<uchar>(255 * green), static_cast<uchar>(255 * red));
      } else if (a || b) {
        pixel = cv::Vec3b(255, 0, 255);
      }
    }
  }
  WritePng(path, image);
}

}  // namespace anamorph::optics
