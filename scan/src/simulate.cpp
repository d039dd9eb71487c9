#include "anamorph/scan/simulate.h"

#include <cmath>
#include <algorithm>
#include <limits>
#include <optional>
#include <random>
#include <vector>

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

namespace {

// A random stream: an engine with its uniform [0, 1) and standard normal
// draws (one normal distribution per stream: it caches draws of its engine).
struct Stream {
  explicit Stream(unsigned seed) : engine(seed) {}
  double Uniform() { return uniform(engine); }
  double Normal() { return normal(engine); }
  std::mt19937 engine;
  std::uniform_real_distribution<double> uniform{0, 1};
  std::normal_distribution<double> normal{0, 1};
};

// A clutter box on the bench.
struct Box {
  double x, y, yaw, a, b, h;  // centre, yaw, half sides, height
};

// The scene in the fixture frame: the mirror, the clamp ring with its flange,
// step, bolts and blocks, the bench and the clutter, with the area of each.
struct Scene {
  double ra, Ro, H;   // aperture radius, ring outer radius, ring height
  double ri, Ht;      // ring opening, ring top
  double rb, rbc, hb; // bolt radius, bolt circle, bolt height
  double rbk;         // radial centre of the blocks (30 x 14 mm footprint)
  std::vector<double> bolt_angle, block_angle;
  mesh::TriMesh placed;  // shape "mesh": centred in the opening, lowest vertex at the ring top
  std::vector<double> face_cdf;
  double mesh_area = 0;
  std::vector<Box> boxes;
  double area_mirror, area_flange, area_top, area_step, area_wall, area_bolts, area_blocks, area_bench;
  double area_clutter = 0, total = 0;

  bool OnBlock(double x, double y) const {
    for (double a : block_angle) {
      const double t = -std::sin(a) * x + std::cos(a) * y, r = std::cos(a) * x + std::sin(a) * y;
      if (std::abs(t) < 15 && std::abs(r - rbk) < 7) return true;
    }
    return false;
  }
  bool OnBolt(double x, double y) const {
    for (double b : bolt_angle)
      if (std::hypot(x - rbc * std::cos(b), y - rbc * std::sin(b)) < rb) return true;
    return false;
  }
  bool InBox(double x, double y) const {
    for (const Box& b : boxes) {
      const double c = std::cos(b.yaw), s = std::sin(b.yaw), dx = x - b.x, dy = y - b.y;
      if (std::abs(c * dx + s * dy) < b.a && std::abs(-s * dx + c * dy) < b.b) return true;
    }
    return false;
  }
};

// Clutter boxes on the bench beside the ring, from their own random stream.
void PlaceBoxes(const SimulateOptions& o, Scene& sc) {
  Stream box(o.seed * 31u + 5u);
  for (int k = 0; k < o.clutter; ++k) {
    Box b;
    b.a = 10 + 30 * box.Uniform(), b.b = 10 + 30 * box.Uniform(), b.h = 10 + 50 * box.Uniform();
    const double reach = std::hypot(b.a, b.b);
    const double r_lo = sc.Ro + 10 + reach;
    const double r_hi = o.bench ? std::max(r_lo, o.bench_size_mm / 2 - reach) : r_lo + 150;
    const double r = r_lo + box.Uniform() * (r_hi - r_lo), phi = 2 * kPi * box.Uniform();
    b.x = r * std::cos(phi), b.y = r * std::sin(phi), b.yaw = kPi * box.Uniform();
    sc.area_clutter += 4 * b.a * b.b + 4 * (b.a + b.b) * b.h;
    sc.boxes.push_back(b);
  }
}

Scene MakeScene(const SimulateOptions& o, Stream& st) {
  Scene sc;
  sc.ra = o.aperture_mm / 2, sc.Ro = o.ring_outer_mm / 2, sc.H = o.ring_height_mm;
  sc.ri = sc.ra + o.flange_mm, sc.Ht = sc.H + o.ring_step_mm;
  sc.rb = o.bolt_diameter_mm / 2, sc.rbc = (sc.ri + sc.Ro) / 2, sc.hb = o.bolt_height_mm;
  // Bolt angles: even spacing with a fixed irregular jitter (breaks the symmetry).
  sc.bolt_angle.resize(o.bolts);
  for (int j = 0; j < o.bolts; ++j) sc.bolt_angle[j] = 2 * kPi * (j + 0.5 * (st.Uniform() - 0.5)) / std::max(o.bolts, 1);
  // Blocks at irregular angles (no rotation maps two of them onto two others).
  const double kBlockDeg[] = {0, 37, 101, 158, 199, 246, 290, 331, 17, 129, 222, 308};
  sc.block_angle.resize(o.blocks);
  for (int j = 0; j < o.blocks; ++j) sc.block_angle[j] = kBlockDeg[j % 12] * kPi / 180 + 2 * kPi * (j / 12) / 97.0;
  sc.rbk = sc.ri + 15;
  sc.placed = o.mesh;
  if (o.shape == "mesh") {
    const Eigen::RowVector3d lo = sc.placed.V.colwise().minCoeff(), hi = sc.placed.V.colwise().maxCoeff();
    Eigen::RowVector3d shift(-(lo.x() + hi.x()) / 2, -(lo.y() + hi.y()) / 2, sc.H - lo.z());
    sc.placed.V.rowwise() += shift;
    for (int f = 0; f < sc.placed.NumFaces(); ++f) {
      const Eigen::Vector3d a = sc.placed.V.row(sc.placed.F(f, 0)), b = sc.placed.V.row(sc.placed.F(f, 1)),
                            c = sc.placed.V.row(sc.placed.F(f, 2));
      sc.mesh_area += 0.5 * (b - a).cross(c - a).norm();
      sc.face_cdf.push_back(sc.mesh_area);
    }
  }
  const double ra = sc.ra, Ro = sc.Ro, ri = sc.ri, rb = sc.rb;
  sc.area_mirror = o.shape == "mesh" ? sc.mesh_area : kPi * ra * ra;
  sc.area_flange = kPi * (ri * ri - ra * ra);
  sc.area_top = kPi * (Ro * Ro - ri * ri);
  sc.area_step = 2 * kPi * ri * o.ring_step_mm;
  sc.area_wall = 2 * kPi * Ro * sc.Ht;
  sc.area_bolts = o.bolts * (2 * kPi * rb * sc.hb + kPi * rb * rb);
  sc.area_blocks = o.blocks * (30 * 14 + 2 * 44 * o.block_height_mm);
  sc.area_bench = o.bench ? o.bench_size_mm * o.bench_size_mm - kPi * Ro * Ro : 0.0;
  PlaceBoxes(o, sc);
  sc.total = sc.area_mirror + sc.area_flange + sc.area_top + sc.area_step + sc.area_wall + sc.area_bolts +
             sc.area_blocks + sc.area_bench + sc.area_clutter;
  return sc;
}

// Markers: uniform over the bench annulus around the ring.
std::vector<Marker> PlaceMarkers(const SimulateOptions& o, const Scene& sc, Stream& markers) {
  std::vector<Marker> placed;
  const double r_lo = sc.Ro + 15, r_hi = o.bench_size_mm / 2 - 15;
  for (int m = 0; m < o.markers; ++m) {
    const double r = std::sqrt(r_lo * r_lo + markers.Uniform() * (r_hi * r_hi - r_lo * r_lo));
    const double phi = 2 * kPi * markers.Uniform();
    placed.push_back({std::to_string(m + 1), Eigen::Vector3d(r * std::cos(phi), r * std::sin(phi), 0.0)});
  }
  return placed;
}

// One view: the sector of the scene it sees, at the scene's point density.
struct View {
  const SimulateOptions& o;
  const Scene& sc;
  Stream& st;
  double centre, half, sector, density;

  bool InSector(double x, double y) const { return std::abs(WrapAngle(std::atan2(y, x) - centre)) <= half; }
  int Count(double area) const { return static_cast<int>(std::lround(density * area * std::min(1.0, sector / (2 * kPi)))); }
  int CountFull(double area) const { return static_cast<int>(std::lround(density * area)); }
  void Polar(double r_lo, double r_hi, double* x, double* y) {
    const double r = std::sqrt(r_lo * r_lo + st.Uniform() * (r_hi * r_hi - r_lo * r_lo));
    const double phi = centre + (2 * st.Uniform() - 1) * half;
    *x = r * std::cos(phi), *y = r * std::sin(phi);
  }
  // The fixture (flange, ring, bolts, blocks) in this view: its sector, or all of it.
  void RingPolar(double r_lo, double r_hi, double* x, double* y) {
    if (!o.fixture_in_every_view) return Polar(r_lo, r_hi, x, y);
    const double r = std::sqrt(r_lo * r_lo + st.Uniform() * (r_hi * r_hi - r_lo * r_lo)), phi = 2 * kPi * st.Uniform();
    *x = r * std::cos(phi), *y = r * std::sin(phi);
  }
  int RingCount(double area) const { return o.fixture_in_every_view ? CountFull(area) : Count(area); }
  bool RingSees(double x, double y) const { return o.fixture_in_every_view || InSector(x, y); }
};

// The mirror in this view, less its specular drop-outs.
void SampleMirror(View& v, const SimulatedScans& out, std::vector<Eigen::Vector3d>& pts) {
  const SimulateOptions& o = v.o;
  const Scene& sc = v.sc;
  std::vector<Eigen::Vector3d> holes;  // x, y, radius
  for (int h = 0; h < o.holes_per_scan; ++h) {
    double x, y;
    v.Polar(0, sc.ra, &x, &y);
    holes.emplace_back(x, y, o.hole_radius_mm * (0.5 + v.st.Uniform()));
  }
  auto in_hole = [&](double x, double y) {
    for (const auto& h : holes)
      if (std::hypot(x - h.x(), y - h.y()) < h.z()) return true;
    return false;
  };
  if (o.shape == "mesh") {
    const mesh::TriMesh& placed = sc.placed;
    const int n = v.CountFull(sc.area_mirror);
    for (int i = 0; i < n; ++i) {
      const double t = v.st.Uniform() * sc.mesh_area;
      const int f = static_cast<int>(std::lower_bound(sc.face_cdf.begin(), sc.face_cdf.end(), t) - sc.face_cdf.begin());
      double u = v.st.Uniform(), w = v.st.Uniform();
      if (u + w > 1) u = 1 - u, w = 1 - w;
      const Eigen::Vector3d a = placed.V.row(placed.F(f, 0)), b = placed.V.row(placed.F(f, 1)), c = placed.V.row(placed.F(f, 2));
      const Eigen::Vector3d p = a + u * (b - a) + w * (c - a);
      if (v.InSector(p.x(), p.y()) && !in_hole(p.x(), p.y())) pts.push_back(p);
    }
    return;
  }
  for (int i = 0, n = v.Count(sc.area_mirror); i < n; ++i) {
    double x, y;
    v.Polar(0, sc.ra, &x, &y);
    if (in_hole(x, y)) continue;
    if (o.mirror_shape == "rectangle" && !out.OnMirror(x, y)) pts.emplace_back(x, y, 0.0);  // bench in the opening
    else pts.emplace_back(x, y, out.MirrorHeight(x, y));
  }
}

// The clamp ring in this view: flange, step, top, blocks, outer wall, bolts.
void SampleFixture(View& v, std::vector<Eigen::Vector3d>& pts) {
  const SimulateOptions& o = v.o;
  const Scene& sc = v.sc;
  Stream& st = v.st;
  for (int i = 0, n = v.RingCount(sc.area_flange); i < n; ++i) {
    double x, y;
    v.RingPolar(sc.ra, sc.ri, &x, &y);
    pts.emplace_back(x, y, sc.H);
  }
  for (int i = 0, n = v.RingCount(sc.area_step); i < n; ++i) {
    double x, y;
    v.RingPolar(sc.ri, sc.ri, &x, &y);
    pts.emplace_back(x, y, sc.H + st.Uniform() * o.ring_step_mm);
  }
  for (int i = 0, n = v.RingCount(sc.area_top); i < n; ++i) {
    double x, y;
    v.RingPolar(sc.ri, sc.Ro, &x, &y);
    if (!sc.OnBolt(x, y) && !sc.OnBlock(x, y)) pts.emplace_back(x, y, sc.Ht);
  }
  const double rbk = sc.rbk;
  for (double a : sc.block_angle) {
    if (!v.RingSees(rbk * std::cos(a), rbk * std::sin(a))) continue;
    for (int i = 0, n = v.CountFull(30 * 14 + 2 * 44 * o.block_height_mm); i < n; ++i) {
      const double t = (st.Uniform() - 0.5) * 30, r = rbk + (st.Uniform() - 0.5) * 14;
      double z = sc.Ht + o.block_height_mm;
      double tt = t, rr = r;
      if (st.Uniform() < 2 * 44 * o.block_height_mm / (30 * 14 + 2 * 44 * o.block_height_mm)) {
        // a point on one of the four side faces
        z = sc.Ht + st.Uniform() * o.block_height_mm;
        const int face = static_cast<int>(st.Uniform() * 4);
        if (face == 0) tt = -15;
        if (face == 1) tt = 15;
        if (face == 2) rr = rbk - 7;
        if (face == 3) rr = rbk + 7;
      }
      pts.emplace_back(rr * std::cos(a) - tt * std::sin(a), rr * std::sin(a) + tt * std::cos(a), z);
    }
  }
  for (int i = 0, n = v.RingCount(sc.area_wall); i < n; ++i) {
    double x, y;
    v.RingPolar(sc.Ro, sc.Ro, &x, &y);
    pts.emplace_back(x, y, st.Uniform() * sc.Ht);
  }
  const double rb = sc.rb, hb = sc.hb;
  for (double b : sc.bolt_angle) {
    const double bx = sc.rbc * std::cos(b), by = sc.rbc * std::sin(b);
    if (!v.RingSees(bx, by)) continue;
    for (int i = 0, n = v.CountFull(2 * kPi * rb * hb + kPi * rb * rb); i < n; ++i) {
      if (st.Uniform() * (2 * hb + rb) < 2 * hb) {
        const double phi = 2 * kPi * st.Uniform();
        pts.emplace_back(bx + rb * std::cos(phi), by + rb * std::sin(phi), sc.Ht + st.Uniform() * hb);
      } else {
        const double r = rb * std::sqrt(st.Uniform()), phi = 2 * kPi * st.Uniform();
        pts.emplace_back(bx + r * std::cos(phi), by + r * std::sin(phi), sc.Ht + hb);
      }
    }
  }
}

// The bench around the ring and the clutter boxes on it, in this view.
void SampleBenchAndClutter(View& v, std::vector<Eigen::Vector3d>& pts) {
  const SimulateOptions& o = v.o;
  const Scene& sc = v.sc;
  Stream& st = v.st;
  const int bench_n = o.bench ? static_cast<int>(std::lround(v.density * o.bench_size_mm * o.bench_size_mm)) : 0;
  for (int i = 0; i < bench_n; ++i) {
    const double x = (st.Uniform() - 0.5) * o.bench_size_mm, y = (st.Uniform() - 0.5) * o.bench_size_mm;
    if (std::hypot(x, y) > sc.Ro && v.InSector(x, y) && !sc.InBox(x, y)) pts.emplace_back(x, y, 0.0);
  }
  for (const Box& b : sc.boxes) {
    if (!v.InSector(b.x, b.y)) continue;
    const double c = std::cos(b.yaw), sn = std::sin(b.yaw);
    const double top = 4 * b.a * b.b, sides = 4 * (b.a + b.b) * b.h;
    for (int i = 0, n = v.CountFull(top + sides); i < n; ++i) {
      double u = (2 * st.Uniform() - 1) * b.a, w = (2 * st.Uniform() - 1) * b.b, z = b.h;
      if (st.Uniform() * (top + sides) < sides) {
        z = st.Uniform() * b.h;
        if (st.Uniform() * (b.a + b.b) < b.a) w = st.Uniform() < 0.5 ? -b.b : b.b;
        else u = st.Uniform() < 0.5 ? -b.a : b.a;
      }
      pts.emplace_back(b.x + c * u - sn * w, b.y + sn * u + c * w, z);
    }
  }
}

// Noise (along the view ray from the scanner head above the sector, and
// across it) and outliers: spikes and stray points in the air.
void AddNoiseAndOutliers(View& v, double reach, std::vector<Eigen::Vector3d>& pts) {
  const SimulateOptions& o = v.o;
  Stream& st = v.st;
  if (o.noise_lateral_ratio == 1) {
    for (auto& p : pts) p += o.noise_mm * Eigen::Vector3d(st.Normal(), st.Normal(), st.Normal());
  } else {
    const Eigen::Vector3d head(1.2 * reach * std::cos(v.centre), 1.2 * reach * std::sin(v.centre), 1.5 * reach);
    for (auto& p : pts) {
      const Eigen::Vector3d ray = (p - head).normalized();
      const Eigen::Vector3d t1 = ray.unitOrthogonal(), t2 = ray.cross(t1);
      const double a = st.Normal(), b = st.Normal(), c = st.Normal();
      p += o.noise_mm * (a * ray + o.noise_lateral_ratio * (b * t1 + c * t2));
    }
  }
  const int outliers = static_cast<int>(o.outlier_fraction * pts.size());
  for (int i = 0; i < outliers; ++i) {
    Eigen::Vector3d& p = pts[static_cast<std::size_t>(st.Uniform() * (pts.size() - 1))];
    if (st.Uniform() < 0.5) {
      p.z() += (st.Uniform() < 0.5 ? -1 : 1) * (1 + 19 * st.Uniform());  // spikes
    } else {
      double x, y;
      v.Polar(0, o.bench_size_mm / 2, &x, &y);  // stray points in the air
      p = Eigen::Vector3d(x, y, -20 + 220 * st.Uniform());
    }
  }
}

// A random rigid motion into the scanner frame: about a random axis, or a
// spin about the ring axis with a tilt.
Eigen::Isometry3d DrawMotion(const SimulateOptions& o, Stream& st) {
  Eigen::Isometry3d scan_from_fixture = Eigen::Isometry3d::Identity();
  if (o.max_spin_deg < 0) {
    Eigen::Vector3d axis(st.Normal(), st.Normal(), st.Normal());
    axis.normalize();
    const double angle = o.max_rotation_deg * kPi / 180 * st.Uniform();
    Eigen::Vector3d dir(st.Normal(), st.Normal(), st.Normal());
    dir.normalize();
    scan_from_fixture.linear() = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
    scan_from_fixture.translation() = dir * o.max_translation_mm * st.Uniform();
  } else {
    const double spin = (2 * st.Uniform() - 1) * o.max_spin_deg * kPi / 180;
    const double tilt_axis = 2 * kPi * st.Uniform(), tilt = (2 * st.Uniform() - 1) * o.max_rotation_deg * kPi / 180;
    const Eigen::Vector3d t((2 * st.Uniform() - 1), (2 * st.Uniform() - 1), (2 * st.Uniform() - 1));
    scan_from_fixture.linear() = (Eigen::AngleAxisd(tilt, Eigen::Vector3d(std::cos(tilt_axis), std::sin(tilt_axis), 0)) *
                                  Eigen::AngleAxisd(spin, Eigen::Vector3d::UnitZ()))
                                     .toRotationMatrix();
    scan_from_fixture.translation() = t * o.max_translation_mm;
  }
  return scan_from_fixture;
}

}  // namespace

SimulatedScans SimulateScans(const SimulateOptions& o) {
  o.Check();
  SimulatedScans out;
  out.options = o;
  Stream st(o.seed);
  const Scene sc = MakeScene(o, st);
  Stream markers(o.seed * 7919u + 17u);
  out.markers = PlaceMarkers(o, sc, markers);
  const double sector = 2 * kPi / o.scans / (1 - o.overlap);
  const double half = std::min(kPi, sector / 2);
  const double density = o.points_per_scan / (sc.total * std::min(1.0, sector / (2 * kPi)));
  // Scanner head of each view: above the sector, looking at the centre.
  const double reach = std::max(sc.Ro, o.bench ? o.bench_size_mm / 2 : sc.Ro);
  // One motion for every view when they are exported in one frame.
  std::optional<Eigen::Isometry3d> shared_motion;
  std::vector<PointCloud> fused_parts;
  for (int s = 0; s < o.scans; ++s) {
    View view{o, sc, st, 2 * kPi * s / o.scans, half, sector, density};
    std::vector<Eigen::Vector3d> pts;
    SampleMirror(view, out, pts);
    SampleFixture(view, pts);
    SampleBenchAndClutter(view, pts);
    AddNoiseAndOutliers(view, reach, pts);
    const Eigen::Isometry3d scan_from_fixture = shared_motion ? *shared_motion : DrawMotion(o, st);
    if (o.export_mode != "separate" && !shared_motion) shared_motion = scan_from_fixture;
    PointCloud cloud;
    cloud.name = "simulated scan " + std::to_string(s);
    cloud.P.resize(static_cast<Eigen::Index>(pts.size()), 3);
    for (std::size_t i = 0; i < pts.size(); ++i) cloud.P.row(i) = (scan_from_fixture * pts[i]).transpose();
    for (const Marker& m : out.markers) {
      const bool seen = view.InSector(m.p.x(), m.p.y()) && markers.Uniform() >= o.marker_dropout;
      const Eigen::Vector3d noise = o.marker_noise_mm * Eigen::Vector3d(markers.Normal(), markers.Normal(), markers.Normal());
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
    out.scan_from_fixture.push_back(shared_motion.value_or(Eigen::Isometry3d::Identity()));
  }
  return out;
}

}  // namespace anamorph::scan
