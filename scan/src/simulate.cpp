#include "anamorph/scan/simulate.h"

#include <cmath>
#include <limits>
#include <random>

#include "anamorph/mesh/error.h"

namespace anamorph::scan {
namespace {

constexpr double kPi = 3.14159265358979323846;

double WrapAngle(double a) {  // to (-pi, pi]
  a = std::fmod(a + kPi, 2 * kPi);
  if (a < 0) a += 2 * kPi;
  return a - kPi;
}

}  // namespace

void SimulateOptions::Check() const {
  auto fail = [](const std::string& field, double value, const std::string& rule) {
    throw Error("simulate." + field + " = " + std::to_string(value) + ": " + rule);
  };
  if (shape != "dome" && shape != "saddle" && shape != "mesh")
    throw Error("simulate.shape = '" + shape + "': must be 'dome', 'saddle' or 'mesh'");
  if (shape == "mesh" && mesh.NumFaces() == 0) throw Error("simulate.shape = 'mesh': no mesh given (pass --mesh FILE)");
  if (mirror_shape != "round" && mirror_shape != "rectangle")
    throw Error("simulate.mirror_shape = '" + mirror_shape + "': must be 'round' or 'rectangle'");
  if (mirror_shape == "rectangle") {
    if (shape == "mesh") throw Error("simulate.mirror_shape = 'rectangle': only for the dome and saddle shapes");
    if (!(mirror_width_mm > 0)) fail("mirror_width_mm", mirror_width_mm, "must be > 0");
    if (!(mirror_depth_mm > 0)) fail("mirror_depth_mm", mirror_depth_mm, "must be > 0");
    if (!(std::hypot(mirror_width_mm, mirror_depth_mm) < aperture_mm))
      fail("mirror_width_mm", mirror_width_mm, "with mirror_depth_mm, the rectangle's diagonal must be < aperture_mm");
  }
  if (!(radius_mm > 0)) fail("radius_mm", radius_mm, "must be > 0");
  if (!(aperture_mm > 0)) fail("aperture_mm", aperture_mm, "must be > 0");
  if (shape == "dome" && !(aperture_mm < 2 * radius_mm)) fail("aperture_mm", aperture_mm, "must be < 2 * radius_mm");
  if (!(flange_mm >= 0)) fail("flange_mm", flange_mm, "must be >= 0");
  if (!(ring_step_mm >= 0)) fail("ring_step_mm", ring_step_mm, "must be >= 0");
  if (!(ring_outer_mm > aperture_mm + 2 * flange_mm + 2 * bolt_diameter_mm))
    fail("ring_outer_mm", ring_outer_mm, "must exceed aperture_mm + 2 * flange_mm + 2 * bolt_diameter_mm");
  if (!(ring_height_mm > 0)) fail("ring_height_mm", ring_height_mm, "must be > 0");
  if (bolts < 0) fail("bolts", bolts, "must be >= 0");
  if (blocks < 0) fail("blocks", blocks, "must be >= 0");
  if (!(block_height_mm > 0)) fail("block_height_mm", block_height_mm, "must be > 0");
  if (!(ring_outer_mm > aperture_mm + 2 * flange_mm + 60 + 2 * bolt_diameter_mm) && blocks > 0)
    fail("ring_outer_mm", ring_outer_mm,
         "must exceed aperture_mm + 2 * flange_mm + 60 + 2 * bolt_diameter_mm to hold the blocks");
  if (clutter < 0 || clutter > 20) fail("clutter", clutter, "must be in [0, 20]");
  if (!(noise_lateral_ratio >= 0 && noise_lateral_ratio <= 1))
    fail("noise_lateral_ratio", noise_lateral_ratio, "must be in [0, 1]");
  if (!(max_spin_deg <= 180)) fail("max_spin_deg", max_spin_deg, "must be <= 180 (< 0: a rotation about a random axis)");
  if (export_mode != "separate" && export_mode != "aligned" && export_mode != "fused")
    throw Error("simulate.export_mode = '" + export_mode + "': must be 'separate', 'aligned' or 'fused'");
  if (!(bench_size_mm > ring_outer_mm)) fail("bench_size_mm", bench_size_mm, "must exceed ring_outer_mm");
  if (scans < 1 || scans > 36) fail("scans", scans, "must be in [1, 36]");
  if (!(overlap >= 0 && overlap < 0.9)) fail("overlap", overlap, "must be in [0, 0.9)");
  if (points_per_scan < 1000) fail("points_per_scan", points_per_scan, "must be >= 1000");
  if (!(noise_mm >= 0)) fail("noise_mm", noise_mm, "must be >= 0");
  if (!(outlier_fraction >= 0 && outlier_fraction < 0.5)) fail("outlier_fraction", outlier_fraction, "must be in [0, 0.5)");
  if (holes_per_scan < 0) fail("holes_per_scan", holes_per_scan, "must be >= 0");
  if (!(ripple_period_mm > 0)) fail("ripple_period_mm", ripple_period_mm, "must be > 0");
  if (!(max_rotation_deg >= 0 && max_rotation_deg <= 180)) fail("max_rotation_deg", max_rotation_deg, "must be in [0, 180]");
  if (!(max_translation_mm >= 0)) fail("max_translation_mm", max_translation_mm, "must be >= 0");
  if (markers < 0 || markers > 1000) fail("markers", markers, "must be in [0, 1000]");
  if (!(marker_noise_mm >= 0)) fail("marker_noise_mm", marker_noise_mm, "must be >= 0");
  if (!(marker_dropout >= 0 && marker_dropout < 1)) fail("marker_dropout", marker_dropout, "must be in [0, 1)");
  if (markers > 0 && !(bench_size_mm / 2 - 15 > ring_outer_mm / 2 + 15))
    fail("bench_size_mm", bench_size_mm, "leaves no room for markers around the ring (needs > ring_outer_mm + 60)");
}

bool SimulatedScans::OnMirror(double x, double y) const {
  const SimulateOptions& o = options;
  if (o.mirror_shape != "rectangle") return std::hypot(x, y) <= o.aperture_mm / 2;
  const double a = o.mirror_angle_deg * kPi / 180, c = std::cos(a), s = std::sin(a);
  return std::abs(c * x + s * y) <= o.mirror_width_mm / 2 && std::abs(-s * x + c * y) <= o.mirror_depth_mm / 2;
}

double SimulatedScans::MirrorHeight(double x, double y) const {
  const SimulateOptions& o = options;
  const double r = std::hypot(x, y), ra = o.aperture_mm / 2, R = o.radius_mm;
  const double ripple = o.ripple_amplitude_mm * std::cos(2 * kPi * r / o.ripple_period_mm);
  if (o.shape == "dome") return o.ring_height_mm + std::sqrt(R * R - r * r) - std::sqrt(R * R - ra * ra) + ripple;
  if (o.shape == "saddle") return o.ring_height_mm + o.saddle_lift_mm + (x * x - y * y) / (2 * R) + ripple;
  return std::numeric_limits<double>::quiet_NaN();
}

Eigen::Vector3d SimulatedScans::MirrorNormal(double x, double y) const {
  const SimulateOptions& o = options;
  const double r = std::hypot(x, y), R = o.radius_mm;
  const double k = 2 * kPi / o.ripple_period_mm;
  const double dripple = -o.ripple_amplitude_mm * k * std::sin(k * r);
  Eigen::Vector2d g = Eigen::Vector2d::Zero();
  if (r > 0) g = dripple * Eigen::Vector2d(x / r, y / r);
  if (o.shape == "dome") g += -Eigen::Vector2d(x, y) / std::sqrt(R * R - r * r);
  else if (o.shape == "saddle") g += Eigen::Vector2d(x / R, -y / R);
  else return Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  return Eigen::Vector3d(-g.x(), -g.y(), 1).normalized();
}

SimulatedScans SimulateScans(const SimulateOptions& o) {
  o.Check();
  SimulatedScans out;
  out.options = o;
  std::mt19937 rng(o.seed);
  std::uniform_real_distribution<double> U(0, 1);
  std::normal_distribution<double> G(0, 1);
  const double ra = o.aperture_mm / 2, Ro = o.ring_outer_mm / 2, H = o.ring_height_mm;
  const double ri = ra + o.flange_mm, Ht = H + o.ring_step_mm;  // ring opening, ring top
  const double rb = o.bolt_diameter_mm / 2, rbc = (ri + Ro) / 2, hb = o.bolt_height_mm;
  // Bolt angles: even spacing with a fixed irregular jitter (breaks the symmetry).
  std::vector<double> bolt_angle(o.bolts);
  for (int j = 0; j < o.bolts; ++j)
    bolt_angle[j] = 2 * kPi * (j + 0.5 * (U(rng) - 0.5)) / std::max(o.bolts, 1);
  // Blocks: centre angle, radial centre rbk, 30 x 14 mm footprint.
  std::vector<double> block_angle(o.blocks);
  // Irregular angles (no rotation maps two of them onto two others).
  const double kBlockDeg[] = {0, 37, 101, 158, 199, 246, 290, 331, 17, 129, 222, 308};
  for (int j = 0; j < o.blocks; ++j) block_angle[j] = kBlockDeg[j % 12] * kPi / 180 + 2 * kPi * (j / 12) / 97.0;
  const double rbk = ri + 15;
  auto on_block = [&](double x, double y) {
    for (double a : block_angle) {
      const double t = -std::sin(a) * x + std::cos(a) * y, r = std::cos(a) * x + std::sin(a) * y;
      if (std::abs(t) < 15 && std::abs(r - rbk) < 7) return true;
    }
    return false;
  };
  // Mirror mesh placement: centred in the opening, lowest vertex at the ring top.
  mesh::TriMesh placed = o.mesh;
  std::vector<double> face_cdf;
  double mesh_area = 0;
  if (o.shape == "mesh") {
    const Eigen::RowVector3d lo = placed.V.colwise().minCoeff(), hi = placed.V.colwise().maxCoeff();
    Eigen::RowVector3d shift(-(lo.x() + hi.x()) / 2, -(lo.y() + hi.y()) / 2, H - lo.z());
    placed.V.rowwise() += shift;
    for (int f = 0; f < placed.NumFaces(); ++f) {
      const Eigen::Vector3d a = placed.V.row(placed.F(f, 0)), b = placed.V.row(placed.F(f, 1)),
                            c = placed.V.row(placed.F(f, 2));
      mesh_area += 0.5 * (b - a).cross(c - a).norm();
      face_cdf.push_back(mesh_area);
    }
  }
  const double area_mirror = o.shape == "mesh" ? mesh_area : kPi * ra * ra;
  const double area_flange = kPi * (ri * ri - ra * ra);
  const double area_top = kPi * (Ro * Ro - ri * ri);
  const double area_step = 2 * kPi * ri * o.ring_step_mm;
  const double area_wall = 2 * kPi * Ro * Ht;
  const double area_bolts = o.bolts * (2 * kPi * rb * hb + kPi * rb * rb);
  const double area_blocks = o.blocks * (30 * 14 + 2 * 44 * o.block_height_mm);
  const double area_bench = o.bench ? o.bench_size_mm * o.bench_size_mm - kPi * Ro * Ro : 0.0;
  // Clutter boxes on the bench beside the ring, from their own random stream.
  struct Box {
    double x, y, yaw, a, b, h;  // centre, yaw, half sides, height
  };
  std::vector<Box> boxes;
  double area_clutter = 0;
  {
    std::mt19937 box_rng(o.seed * 31u + 5u);
    std::uniform_real_distribution<double> BU(0, 1);
    for (int k = 0; k < o.clutter; ++k) {
      Box b;
      b.a = 10 + 30 * BU(box_rng), b.b = 10 + 30 * BU(box_rng), b.h = 10 + 50 * BU(box_rng);
      const double reach = std::hypot(b.a, b.b);
      const double r_lo = Ro + 10 + reach;
      const double r_hi = o.bench ? std::max(r_lo, o.bench_size_mm / 2 - reach) : r_lo + 150;
      const double r = r_lo + BU(box_rng) * (r_hi - r_lo), phi = 2 * kPi * BU(box_rng);
      b.x = r * std::cos(phi), b.y = r * std::sin(phi), b.yaw = kPi * BU(box_rng);
      area_clutter += 4 * b.a * b.b + 4 * (b.a + b.b) * b.h;
      boxes.push_back(b);
    }
  }
  auto in_box = [&](double x, double y) {
    for (const Box& b : boxes) {
      const double c = std::cos(b.yaw), s = std::sin(b.yaw), dx = x - b.x, dy = y - b.y;
      if (std::abs(c * dx + s * dy) < b.a && std::abs(-s * dx + c * dy) < b.b) return true;
    }
    return false;
  };
  const double total = area_mirror + area_flange + area_top + area_step + area_wall + area_bolts + area_blocks +
                       area_bench + area_clutter;
  // Markers: uniform over the bench annulus around the ring, own random stream.
  std::mt19937 marker_rng(o.seed * 7919u + 17u);
  std::uniform_real_distribution<double> MU(0, 1);
  std::normal_distribution<double> MG(0, 1);  // not G: a normal distribution caches draws of its engine
  {
    const double r_lo = Ro + 15, r_hi = o.bench_size_mm / 2 - 15;
    for (int m = 0; m < o.markers; ++m) {
      const double r = std::sqrt(r_lo * r_lo + MU(marker_rng) * (r_hi * r_hi - r_lo * r_lo));
      const double phi = 2 * kPi * MU(marker_rng);
      out.markers.push_back({std::to_string(m + 1), Eigen::Vector3d(r * std::cos(phi), r * std::sin(phi), 0.0)});
    }
  }
  const double sector = 2 * kPi / o.scans / (1 - o.overlap);
  const double half = std::min(kPi, sector / 2);
  const double density = o.points_per_scan / (total * std::min(1.0, sector / (2 * kPi)));
  // Scanner head of each view: above the sector, looking at the centre.
  const double reach = std::max(Ro, o.bench ? o.bench_size_mm / 2 : Ro);
  // One motion for every view when they are exported in one frame.
  Eigen::Isometry3d shared_motion = Eigen::Isometry3d::Identity();
  bool have_shared_motion = false;
  std::vector<PointCloud> fused_parts;

  for (int s = 0; s < o.scans; ++s) {
    const double centre = 2 * kPi * s / o.scans;
    auto in_sector = [&](double x, double y) { return std::abs(WrapAngle(std::atan2(y, x) - centre)) <= half; };
    auto count = [&](double area) { return static_cast<int>(std::lround(density * area * std::min(1.0, sector / (2 * kPi)))); };
    auto count_full = [&](double area) { return static_cast<int>(std::lround(density * area)); };
    auto polar = [&](double r_lo, double r_hi, double* x, double* y) {
      const double r = std::sqrt(r_lo * r_lo + U(rng) * (r_hi * r_hi - r_lo * r_lo));
      const double phi = centre + (2 * U(rng) - 1) * half;
      *x = r * std::cos(phi), *y = r * std::sin(phi);
    };
    // The fixture (flange, ring, bolts, blocks) in this view: its sector, or all of it.
    auto ring_polar = [&](double r_lo, double r_hi, double* x, double* y) {
      if (!o.fixture_in_every_view) return polar(r_lo, r_hi, x, y);
      const double r = std::sqrt(r_lo * r_lo + U(rng) * (r_hi * r_hi - r_lo * r_lo)), phi = 2 * kPi * U(rng);
      *x = r * std::cos(phi), *y = r * std::sin(phi);
    };
    auto ring_count = [&](double area) { return o.fixture_in_every_view ? count_full(area) : count(area); };
    auto ring_sees = [&](double x, double y) { return o.fixture_in_every_view || in_sector(x, y); };
    std::vector<Eigen::Vector3d> pts;
    // Specular drop-outs on the mirror.
    std::vector<Eigen::Vector3d> holes;  // x, y, radius
    for (int h = 0; h < o.holes_per_scan; ++h) {
      double x, y;
      polar(0, ra, &x, &y);
      holes.emplace_back(x, y, o.hole_radius_mm * (0.5 + U(rng)));
    }
    auto in_hole = [&](double x, double y) {
      for (const auto& h : holes)
        if (std::hypot(x - h.x(), y - h.y()) < h.z()) return true;
      return false;
    };
    auto on_bolt = [&](double x, double y) {
      for (double b : bolt_angle)
        if (std::hypot(x - rbc * std::cos(b), y - rbc * std::sin(b)) < rb) return true;
      return false;
    };
    // Mirror.
    if (o.shape == "mesh") {
      const int n = count_full(area_mirror);
      for (int i = 0; i < n; ++i) {
        const double t = U(rng) * mesh_area;
        const int f = static_cast<int>(std::lower_bound(face_cdf.begin(), face_cdf.end(), t) - face_cdf.begin());
        double u = U(rng), v = U(rng);
        if (u + v > 1) u = 1 - u, v = 1 - v;
        const Eigen::Vector3d a = placed.V.row(placed.F(f, 0)), b = placed.V.row(placed.F(f, 1)),
                              c = placed.V.row(placed.F(f, 2));
        const Eigen::Vector3d p = a + u * (b - a) + v * (c - a);
        if (in_sector(p.x(), p.y()) && !in_hole(p.x(), p.y())) pts.push_back(p);
      }
    } else {
      for (int i = 0, n = count(area_mirror); i < n; ++i) {
        double x, y;
        polar(0, ra, &x, &y);
        if (in_hole(x, y)) continue;
        if (o.mirror_shape == "rectangle" && !out.OnMirror(x, y)) pts.emplace_back(x, y, 0.0);  // bench in the opening
        else pts.emplace_back(x, y, out.MirrorHeight(x, y));
      }
    }
    for (int i = 0, n = ring_count(area_flange); i < n; ++i) {
      double x, y;
      ring_polar(ra, ri, &x, &y);
      pts.emplace_back(x, y, H);
    }
    for (int i = 0, n = ring_count(area_step); i < n; ++i) {
      double x, y;
      ring_polar(ri, ri, &x, &y);
      pts.emplace_back(x, y, H + U(rng) * o.ring_step_mm);
    }
    for (int i = 0, n = ring_count(area_top); i < n; ++i) {
      double x, y;
      ring_polar(ri, Ro, &x, &y);
      if (!on_bolt(x, y) && !on_block(x, y)) pts.emplace_back(x, y, Ht);
    }
    for (double a : block_angle) {
      const double bx = rbk * std::cos(a), by = rbk * std::sin(a);
      if (!ring_sees(bx, by)) continue;
      for (int i = 0, n = count_full(30 * 14 + 2 * 44 * o.block_height_mm); i < n; ++i) {
        const double t = (U(rng) - 0.5) * 30, r = rbk + (U(rng) - 0.5) * 14;
        double z = Ht + o.block_height_mm;
        double tt = t, rr = r;
        if (U(rng) < 2 * 44 * o.block_height_mm / (30 * 14 + 2 * 44 * o.block_height_mm)) {
          // a point on one of the four side faces
          z = Ht + U(rng) * o.block_height_mm;
          const int face = static_cast<int>(U(rng) * 4);
          if (face == 0) tt = -15;
          if (face == 1) tt = 15;
          if (face == 2) rr = rbk - 7;
          if (face == 3) rr = rbk + 7;
        }
        pts.emplace_back(rr * std::cos(a) - tt * std::sin(a), rr * std::sin(a) + tt * std::cos(a), z);
      }
    }
    for (int i = 0, n = ring_count(area_wall); i < n; ++i) {
      double x, y;
      ring_polar(Ro, Ro, &x, &y);
      pts.emplace_back(x, y, U(rng) * Ht);
    }
    for (double b : bolt_angle) {
      const double bx = rbc * std::cos(b), by = rbc * std::sin(b);
      if (!ring_sees(bx, by)) continue;
      for (int i = 0, n = count_full(2 * kPi * rb * hb + kPi * rb * rb); i < n; ++i) {
        if (U(rng) * (2 * hb + rb) < 2 * hb) {
          const double phi = 2 * kPi * U(rng);
          pts.emplace_back(bx + rb * std::cos(phi), by + rb * std::sin(phi), Ht + U(rng) * hb);
        } else {
          const double r = rb * std::sqrt(U(rng)), phi = 2 * kPi * U(rng);
          pts.emplace_back(bx + r * std::cos(phi), by + r * std::sin(phi), Ht + hb);
        }
      }
    }
    const int bench_n = o.bench ? static_cast<int>(std::lround(density * o.bench_size_mm * o.bench_size_mm)) : 0;
    for (int i = 0; i < bench_n; ++i) {
      const double x = (U(rng) - 0.5) * o.bench_size_mm, y = (U(rng) - 0.5) * o.bench_size_mm;
      if (std::hypot(x, y) > Ro && in_sector(x, y) && !in_box(x, y)) pts.emplace_back(x, y, 0.0);
    }
    for (const Box& b : boxes) {
      if (!in_sector(b.x, b.y)) continue;
      const double c = std::cos(b.yaw), sn = std::sin(b.yaw);
      const double top = 4 * b.a * b.b, sides = 4 * (b.a + b.b) * b.h;
      for (int i = 0, n = count_full(top + sides); i < n; ++i) {
        double u = (2 * U(rng) - 1) * b.a, v = (2 * U(rng) - 1) * b.b, z = b.h;
        if (U(rng) * (top + sides) < sides) {
          z = U(rng) * b.h;
          if (U(rng) * (b.a + b.b) < b.a) v = U(rng) < 0.5 ? -b.b : b.b;
          else u = U(rng) < 0.5 ? -b.a : b.a;
        }
        pts.emplace_back(b.x + c * u - sn * v, b.y + sn * u + c * v, z);
      }
    }
    // Noise and outliers.
    if (o.noise_lateral_ratio == 1) {
      for (auto& p : pts) p += o.noise_mm * Eigen::Vector3d(G(rng), G(rng), G(rng));
    } else {
      const Eigen::Vector3d head(1.2 * reach * std::cos(centre), 1.2 * reach * std::sin(centre), 1.5 * reach);
      for (auto& p : pts) {
        const Eigen::Vector3d ray = (p - head).normalized();
        const Eigen::Vector3d t1 = ray.unitOrthogonal(), t2 = ray.cross(t1);
        const double a = G(rng), b = G(rng), c = G(rng);
        p += o.noise_mm * (a * ray + o.noise_lateral_ratio * (b * t1 + c * t2));
      }
    }
    const int outliers = static_cast<int>(o.outlier_fraction * pts.size());
    for (int i = 0; i < outliers; ++i) {
      Eigen::Vector3d& p = pts[static_cast<std::size_t>(U(rng) * (pts.size() - 1))];
      if (U(rng) < 0.5) {
        p.z() += (U(rng) < 0.5 ? -1 : 1) * (1 + 19 * U(rng));  // spikes
      } else {
        double x, y;
        polar(0, o.bench_size_mm / 2, &x, &y);  // stray points in the air
        p = Eigen::Vector3d(x, y, -20 + 220 * U(rng));
      }
    }
    // Random rigid motion into the scanner frame.
    Eigen::Isometry3d scan_from_fixture = Eigen::Isometry3d::Identity();
    if (have_shared_motion) {
      scan_from_fixture = shared_motion;
    } else if (o.max_spin_deg < 0) {
      Eigen::Vector3d axis(G(rng), G(rng), G(rng));
      axis.normalize();
      const double angle = o.max_rotation_deg * kPi / 180 * U(rng);
      Eigen::Vector3d dir(G(rng), G(rng), G(rng));
      dir.normalize();
      scan_from_fixture.linear() = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
      scan_from_fixture.translation() = dir * o.max_translation_mm * U(rng);
    } else {
      const double spin = (2 * U(rng) - 1) * o.max_spin_deg * kPi / 180;
      const double tilt_axis = 2 * kPi * U(rng), tilt = (2 * U(rng) - 1) * o.max_rotation_deg * kPi / 180;
      const Eigen::Vector3d t((2 * U(rng) - 1), (2 * U(rng) - 1), (2 * U(rng) - 1));
      scan_from_fixture.linear() =
          (Eigen::AngleAxisd(tilt, Eigen::Vector3d(std::cos(tilt_axis), std::sin(tilt_axis), 0)) *
           Eigen::AngleAxisd(spin, Eigen::Vector3d::UnitZ()))
              .toRotationMatrix();
      scan_from_fixture.translation() = t * o.max_translation_mm;
    }
    if (o.export_mode != "separate" && !have_shared_motion) shared_motion = scan_from_fixture, have_shared_motion = true;
    PointCloud cloud;
    cloud.name = "simulated scan " + std::to_string(s);
    cloud.P.resize(static_cast<Eigen::Index>(pts.size()), 3);
    for (std::size_t i = 0; i < pts.size(); ++i) cloud.P.row(i) = (scan_from_fixture * pts[i]).transpose();
    for (const Marker& m : out.markers) {
      const bool seen = in_sector(m.p.x(), m.p.y()) && MU(marker_rng) >= o.marker_dropout;
      const Eigen::Vector3d noise = o.marker_noise_mm * Eigen::Vector3d(MG(marker_rng), MG(marker_rng), MG(marker_rng));
      if (seen) cloud.markers.push_back({m.id, scan_from_fixture * (m.p + noise)});
    }
    if (o.export_mode == "fused") {
      fused_parts.push_back(std::move(cloud));
      continue;
    }
    out.scans.push_back(std::move(cloud));
    out.scan_from_fixture.push_back(scan_from_fixture);
  }
  if (o.export_mode == "fused") {
    PointCloud fused = Merge(fused_parts);
    fused.name = "simulated fused scan";
    out.scans.push_back(std::move(fused));
    out.scan_from_fixture.push_back(shared_motion);
  }
  return out;
}

}  // namespace anamorph::scan
