// Outputs of `anamorph scan`: mirror.ply, summary.json, deviation maps.
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "anamorph/mesh/atomic_file.h"
#include "anamorph/mesh/error.h"
#include "anamorph/mesh/image_file.h"
#include "anamorph/mesh/io.h"
#include "anamorph/mesh/json_eigen.h"
#include "anamorph/scan/pipeline.h"

namespace anamorph::scan {
namespace fs = std::filesystem;
namespace {

// Per scan: its pose and how it was found.
nlohmann::json RegistrationJson(const RegistrationSummary& g, const std::vector<std::string>& inputs) {
  nlohmann::json reg = nlohmann::json::array();
  for (std::size_t i = 0; i < g.first_from_scan.size(); ++i) {
    nlohmann::json e;
    e["scan"] = i < inputs.size() ? inputs[i] : std::to_string(i);
    e["rms_mm"] = g.rms_mm[i];
    e["constraint"] = g.constraint[i];
    e["coarse"] = g.coarse_method[i];
    e["coarse_angle_deg"] = g.coarse_angle_deg[i];
    e["coarse_contrast"] = g.coarse_contrast[i];
    e["coarse_matched_cells"] = g.coarse_matched[i];
    e["first_from_scan"] = ToJson(g.first_from_scan[i]);
    reg.push_back(e);
  }
  return reg;
}

// Per registered pair: the quality test's evidence.
nlohmann::json RegistrationPairsJson(const RegistrationSummary& g) {
  nlohmann::json pairs = nlohmann::json::array();
  for (const auto& p : g.pairs)
    pairs.push_back({{"i", p.i},
                     {"j", p.j},
                     {"rms_mm", p.rms_mm},
                     {"overlap", p.overlap},
                     {"reverse_overlap", p.reverse_overlap},
                     {"correspondences", p.correspondences},
                     {"fixture_cells_agree", p.fixture_agree},
                     {"fixture_cells_disagree", p.fixture_disagree},
                     {"markers", p.markers},
                     {"marker_rms_mm", p.marker_rms_mm},
                     {"links", p.links},
                     {"evidence", p.evidence}});
  return pairs;
}

// Every segmentation decision with its evidence.
nlohmann::json SegmentationJson(const Segmentation& g, double fit_radius_mm) {
  nlohmann::json seg = {{"noise_mm", g.noise_mm},
                        {"spacing_mm", g.spacing_mm},
                        {"plane_band_mm", g.plane_band_mm},
                        {"link_mm", g.link_mm},
                        {"surface_spacing_mm", g.surface_spacing_mm},
                        {"surface_link_mm", g.surface_link_mm},
                        {"points", {{"mirror", g.mirror_points}, {"planes", g.plane_points}, {"clutter", g.clutter_points}}}};
  nlohmann::json planes = nlohmann::json::array();
  for (const auto& p : g.planes)
    planes.push_back({{"role", p.role},
                      {"normal", ToJson(p.normal)},
                      {"offset_mm", p.offset},
                      {"points_analysed", p.points},
                      {"bend_mm", p.bend_mm},
                      {"extent_mm", p.extent_mm},
                      {"mirror_contacts", p.mirror_contacts}});
  seg["planes"] = planes;
  seg["rim"] = {{"found", g.has_rim},
                {"method", g.rim_method},
                {"center_mm", ToJson(g.rim_center)},
                {"axis", ToJson(g.axis)},
                {"radius_mm", g.rim_radius_mm},
                {"boundary_radius_mm", g.rim_boundary_radius_mm},
                {"sphere_plane_radius_mm", g.rim_sphere_radius_mm},
                {"boundary_fit_rms_mm", g.rim_fit_rms_mm}};
  seg["fit_radius_mm"] = fit_radius_mm;
  seg["decisions"] = g.decisions;
  seg["map"] = "segmentation.png";
  return seg;
}

nlohmann::json FitJson(const FitSummary& f, const SurfaceModel& model) {
  nlohmann::json fit;
  fit["model"] = f.model + (f.residual_order >= 0 ? "+" + f.basis : "");
  fit["base"] = f.model;
  fit["rms_mm"] = f.rms_mm;
  fit["base_rms_mm"] = f.base_rms_mm;
  fit["sphere_radius_mm"] = std::isfinite(f.sphere_radius_mm) ? nlohmann::json(f.sphere_radius_mm) : nlohmann::json(nullptr);
  fit["sphere_center_mm"] = f.sphere_center_mm.allFinite() ? ToJson(f.sphere_center_mm) : nlohmann::json(nullptr);
  fit["focal_length_mm"] = std::isfinite(f.focal_length_mm) ? nlohmann::json(f.focal_length_mm) : nlohmann::json(nullptr);
  fit["conic_constant"] = f.conic_constant;
  fit["aperture"] = f.aperture;
  fit["aperture_size_mm"] = {f.aperture_size_mm.x(), f.aperture_size_mm.y()};
  fit["aperture_angle_deg"] = f.aperture_angle_deg;
  fit["aperture_coverage"] = {{"disk", f.disk_coverage}, {"rectangle", f.rect_coverage}};
  fit["basis"] = f.basis;
  fit["residual_order"] = f.residual_order;
  fit["residual_ordering"] =
      f.basis == "zernike"
          ? "Zernike, OSA/ANSI j = (n(n+2)+m)/2, RMS-normalised on the unit disk (Noll normalisation), "
            "u = (x - xc) / r, v = (y - yc) / r"
          : "Legendre tensor product, k = n(n+1)/2 + j for P_i(u) P_j(v), n = i + j, RMS-normalised on the unit "
            "square (sqrt((2i+1)(2j+1))), (u hx, v hy) = Rot(-angle) (x - xc, y - yc)";
  fit["residual_coefficients_mm"] = model.residual;
  nlohmann::json cv = nlohmann::json::array();
  for (std::size_t k = 0; k < f.cv_orders.size(); ++k) cv.push_back({{"order", f.cv_orders[k]}, {"rms_mm", f.cv_rms_mm[k]}});
  fit["cross_validation"] = cv;
  fit["points_used"] = f.points_used;
  fit["points_rejected"] = f.points_rejected;
  fit["slope_error_mrad"] = f.slope_error_mrad;
  fit["slope_error_urad"] = f.slope_error_mrad * 1e3;
  fit["slope_error_deg"] = f.slope_error_mrad * 1e-3 * 180 / M_PI;
  fit["normal_error_predicted_deg"] = f.normal_error_predicted_deg;
  fit["max_slope_deg"] = f.max_slope_deg;
  fit["height_field"] = f.height_field;
  fit["folded_fraction"] = f.folded_fraction;
  fit["frame_tilt_deg"] = f.frame_tilt_deg;
  fit["points_folded"] = f.points_folded;
  const Eigen::Isometry3d& W = model.world_from_mirror;
  fit["world_from_mirror"] = ToJson(W);
  fit["vertex_mm"] = {model.x0, model.y0, model.z0};
  fit["aperture_center_mm"] = {model.xc, model.yc};
  return fit;
}

}  // namespace

void WriteDeviationMap(const fs::path& path, const SurfaceModel& model, const Points& xyd, const std::string& title) {
  const int size = 480, margin = 40, bar = 90;
  const double ra = model.aperture_radius;
  cv::Mat sum(size, size, CV_64F, cv::Scalar(0)), cnt(size, size, CV_64F, cv::Scalar(0));
  std::vector<double> mags;
  for (Eigen::Index i = 0; i < xyd.rows(); ++i) {
    if (!std::isfinite(xyd(i, 2))) continue;
    const int px = static_cast<int>((xyd(i, 0) - model.xc + ra) / (2 * ra) * size);
    const int py = static_cast<int>((ra - (xyd(i, 1) - model.yc)) / (2 * ra) * size);
    if (px < 0 || py < 0 || px >= size || py >= size) continue;
    sum.at<double>(py, px) += xyd(i, 2);
    cnt.at<double>(py, px) += 1;
    mags.push_back(std::abs(xyd(i, 2)));
  }
  double scale = 0.01;
  if (!mags.empty()) {
    auto at = mags.begin() + static_cast<std::ptrdiff_t>(0.98 * (mags.size() - 1));
    std::nth_element(mags.begin(), at, mags.end());
    scale = std::max(*at, 1e-4);
  }
  // Fill small gaps: average over a 5 x 5 window where data is sparse.
  cv::Mat sum_b, cnt_b;
  cv::boxFilter(sum, sum_b, -1, cv::Size(5, 5), cv::Point(-1, -1), false);
  cv::boxFilter(cnt, cnt_b, -1, cv::Size(5, 5), cv::Point(-1, -1), false);
  cv::Mat grey(size, size, CV_8U, cv::Scalar(0)), valid(size, size, CV_8U, cv::Scalar(0));
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const double dx = (x + 0.5) / size * 2 - 1, dy = (y + 0.5) / size * 2 - 1;
      if (!model.InAperture(model.xc + dx * ra, model.yc - dy * ra) || cnt_b.at<double>(y, x) < 0.5) continue;
      const double v = sum_b.at<double>(y, x) / cnt_b.at<double>(y, x);
      grey.at<uchar>(y, x) = static_cast<uchar>(std::clamp(127.5 + 127.5 * v / scale, 0.0, 255.0));
      valid.at<uchar>(y, x) = 255;
    }
  cv::Mat colour;
  cv::applyColorMap(grey, colour, cv::COLORMAP_JET);
  cv::Mat canvas(size + 2 * margin, size + 2 * margin + bar, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::Mat roi = canvas(cv::Rect(margin, margin, size, size));
  roi.setTo(cv::Scalar(200, 200, 200));
  // Aperture outline in pixels: the disk, or the rectangle's corners.
  std::vector<cv::Point> outline;
  for (const auto& [u, v] : std::vector<std::pair<double, double>>{{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}) {
    const Eigen::Vector2d p = model.FromUnit(u, v);
    outline.emplace_back(static_cast<int>((p.x() - model.xc + ra) / (2 * ra) * size),
                         static_cast<int>((ra - (p.y() - model.yc)) / (2 * ra) * size));
  }
  if (model.Round()) cv::circle(roi, cv::Point(size / 2, size / 2), size / 2, cv::Scalar(230, 230, 230), cv::FILLED);
  else cv::fillConvexPoly(roi, outline, cv::Scalar(230, 230, 230));
  colour.copyTo(roi, valid);
  if (model.Round()) cv::circle(roi, cv::Point(size / 2, size / 2), size / 2, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  else cv::polylines(roi, outline, true, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::putText(canvas, title, cv::Point(margin, 26), cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  const std::string aperture = model.Round() ? "aperture " + Fixed(2 * ra, 1) + " mm"
                                             : "aperture " + Fixed(2 * model.half_x, 1) + " x " +
                                                   Fixed(2 * model.half_y, 1) + " mm";
  cv::putText(canvas, aperture, cv::Point(margin, size + margin + 28),
              cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  // Colour bar in mm.
  const int bx = size + 2 * margin + 10, bw = 20;
  for (int y = 0; y < size; ++y) {
    cv::Mat one(1, 1, CV_8U, cv::Scalar(static_cast<uchar>(255 - y * 255 / (size - 1)))), c;
    cv::applyColorMap(one, c, cv::COLORMAP_JET);
    cv::line(canvas, cv::Point(bx, margin + y), cv::Point(bx + bw, margin + y), cv::Scalar(c.at<cv::Vec3b>(0, 0)));
  }
  for (int k = 0; k <= 4; ++k) {
    const double v = scale * (1 - k / 2.0);
    const int y = margin + k * (size - 1) / 4;
    cv::putText(canvas, Fixed(v, 4), cv::Point(bx + bw + 4, y + 4), cv::FONT_HERSHEY_SIMPLEX, 0.4,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  cv::putText(canvas, "mm", cv::Point(bx, margin - 8), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  WritePng(path, canvas);
}

std::string SummaryJson(const ScanResult& r, const std::vector<std::string>& inputs, const ScanOptions& o) {
  nlohmann::json j;
  j["inputs"] = inputs;
  j["points_in"] = r.points_in;
  j["points_used"] = r.points_used;
  nlohmann::json counts = nlohmann::json::array();
  for (const auto& c : r.counts) counts.push_back({{"step", c.step}, {"points", c.points}});
  j["points_per_step"] = counts;
  j["registration"] = RegistrationJson(r.registration, inputs);
  j["registration_pairs"] = RegistrationPairsJson(r.registration);
  j["segmentation"] = SegmentationJson(r.segmentation, r.fit_radius_mm);
  j["fit"] = FitJson(r.fit, r.model);
  j["aperture_diameter_mm"] = r.fit.aperture_diameter_mm;
  j["mesh"] = {{"file", "mirror.ply"},
               {"vertices", r.mirror.NumVertices()},
               {"faces", r.mirror.NumFaces()},
               {"resolution_mm", o.mesh.resolution_mm},
               {"frame", o.mesh.canonical ? "mirror" : "first scan"},
               {"normals", "analytic, from the fitted model"}};
  if (r.has_reference)
    j["reference"] = {{"file", o.reference}, {"rms_mm", r.reference_rms_mm}, {"pv_mm", r.reference_pv_mm},
                      {"map", "reference_deviation.png"}};
  j["deviation_map"] = "deviation.png";
  nlohmann::json secs = nlohmann::json::object();
  for (const auto& [k, v] : r.seconds) secs[k] = v;
  j["seconds"] = secs;
  j["threads"] = r.threads;
  j["warnings"] = r.warnings;
  return j.dump(2) + "\n";
}

void WriteScanOutputs(const fs::path& dir, const ScanResult& r, const std::vector<std::string>& inputs,
                      const ScanOptions& o) {
  mesh::SaveMesh(dir / "mirror.ply", r.mirror);
  // Deviation of the points against the fit, in the mirror frame.
  const Eigen::Isometry3d mirror_from_world = r.model.world_from_mirror.inverse();
  Points xyd(r.mirror_points.rows(), 3);
  const Eigen::VectorXd dev = Residuals(r.model, r.mirror_points);
  for (Eigen::Index i = 0; i < xyd.rows(); ++i) {
    const Eigen::Vector3d q = mirror_from_world * Eigen::Vector3d(r.mirror_points.row(i).transpose());
    xyd.row(i) << q.x(), q.y(), dev[i];
  }
  WriteDeviationMap(dir / "deviation.png", r.model, xyd, "scan - fit (rms " + Fixed(r.fit.rms_mm, 4) + " mm)");
  if (r.has_reference) {
    Points rd(r.reference_points.rows(), 3);
    rd.leftCols(2) = r.reference_points.leftCols(2);
    rd.col(2) = -r.reference_deviation;  // fit minus reference
    WriteDeviationMap(dir / "reference_deviation.png", r.model, rd,
                      "fit - reference (rms " + Fixed(r.reference_rms_mm, 4) + " mm)");
  }
  WriteSegmentationMap(dir / "segmentation.png", r);
  WriteTextAtomically(dir / "summary.json", SummaryJson(r, inputs, o));
}

void WriteSegmentationMap(const fs::path& path, const ScanResult& r) {
  // View along the rim axis: mirror blue, planes grey (the clamp region
  // green), clutter red; the rim circle and the fit radius drawn.
  const int size = 640;
  const Segmentation& g = r.segmentation;
  const Eigen::Vector3d ez = g.axis, ex = ez.unitOrthogonal(), ey = ez.cross(ex);
  const Points& P = r.scene_preview;
  cv::Mat img(size, size, CV_8UC3, cv::Scalar(255, 255, 255));
  if (P.rows() > 0) {
    std::vector<double> us(P.rows()), vs(P.rows());
    double lo_u = 1e300, hi_u = -1e300, lo_v = 1e300, hi_v = -1e300;
    for (Eigen::Index i = 0; i < P.rows(); ++i) {
      const Eigen::Vector3d d = P.row(i).transpose() - g.rim_center;
      us[i] = d.dot(ex), vs[i] = d.dot(ey);
      lo_u = std::min(lo_u, us[i]), hi_u = std::max(hi_u, us[i]), lo_v = std::min(lo_v, vs[i]), hi_v = std::max(hi_v, vs[i]);
    }
    const double half = std::max({std::abs(lo_u), std::abs(hi_u), std::abs(lo_v), std::abs(hi_v), 1.0}) * 1.02;
    auto px = [&](double u, double v) {
      return cv::Point(static_cast<int>((u + half) / (2 * half) * (size - 1)),
                       static_cast<int>((half - v) / (2 * half) * (size - 1)));
    };
    for (int pass = 0; pass < 3; ++pass)  // planes below, then clutter, then the mirror on top
      for (Eigen::Index i = 0; i < P.rows(); ++i) {
        const PointClass c = r.scene_preview_class[i];
        if ((pass == 0) != (c == PointClass::kPlane) || (pass == 2) != (c == PointClass::kMirror)) continue;
        const cv::Scalar colour = c == PointClass::kMirror ? cv::Scalar(200, 90, 30)
                                  : c == PointClass::kClutter ? cv::Scalar(30, 30, 220)
                                                              : cv::Scalar(170, 170, 170);
        const cv::Point q = px(us[i], vs[i]);
        if (q.x >= 0 && q.y >= 0 && q.x < size && q.y < size) img.at<cv::Vec3b>(q) = cv::Vec3b(colour[0], colour[1], colour[2]);
      }
    const double scale = (size - 1) / (2 * half);
    if (g.has_rim) cv::circle(img, px(0, 0), static_cast<int>(g.rim_radius_mm * scale), cv::Scalar(0, 160, 0), 1, cv::LINE_AA);
    if (r.fit_radius_mm > 0)
      cv::circle(img, px(0, 0), static_cast<int>(r.fit_radius_mm * scale), cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  cv::putText(img, "mirror (blue) planes (grey) clutter (red) rim (green) fit radius (black)", cv::Point(8, 18),
              cv::FONT_HERSHEY_SIMPLEX, 0.42, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  WritePng(path, img);
}

}  // namespace anamorph::scan
