// `anamorph scan photos` on rendered photo sets (tests/scan/photo_scene.h):
// the COLMAP timings with the default options, and the scale and radius
// errors against the truth.
//
//   photos_bench [--views 16] [--width 1600] [--seeds 0] [--first-seed 100]
//                [--matcher exhaustive] [--max-image-size N] [--max-features N]
//                [--max-point-error RATIO] [--link-spacings K] [--model-dir DIR (no COLMAP run)]
//
// --seeds 0 renders the scene of issue 20 (1000 mm dome, R 1101.67 mm, 40 mm
// markers); --seeds N renders N random scenes (RandomPhotoScene) from --first-seed.
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>

#include "anamorph/mesh/error.h"
#include "anamorph/scan/photos.h"
#include "anamorph/scan/pipeline.h"
#include "photo_scene.h"

namespace {
namespace fs = std::filesystem;
using namespace anamorph::scan;

void RunOne(const test::PhotoScene& scene, PhotoOptions po, const fs::path& root, const fs::path& model_dir,
            double link_spacings) {
  std::printf("%s\n", test::Describe(scene).c_str());
  fs::remove_all(root / "images");
  if (model_dir.empty()) fs::remove_all(root);
  const auto t0 = std::chrono::steady_clock::now();
  const test::RenderedPhotos truth = test::RenderPhotoScene(scene, root / "images");
  const double render = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  po.marker_size_mm = scene.marker_mm;
  try {
    const PhotoResult pr = model_dir.empty() ? ReconstructPhotos(root / "images", root / "colmap", po)
                                             : ImportPhotoModel(model_dir, root / "images", po);
    std::printf("  render %.1f s; colmap", render);
    double total = 0;
    for (const auto& [step, s] : pr.seconds) std::printf(" %s %.1f s", step.c_str(), s), total += s;
    std::printf(" (total %.1f s); %d/%d images, %lld points, %d markers, %.5f +- %.5f mm/unit, side spread %.3f %%\n", total,
                pr.images_registered, pr.images, static_cast<long long>(pr.cloud.size()), pr.markers, pr.mm_per_unit,
                pr.mm_per_unit_error, 100 * pr.marker_side_spread);
    // The true scale: COLMAP's camera centres onto the true ones (similarity).
    Eigen::Matrix3Xd from(3, pr.model.images.size()), to(3, pr.model.images.size());
    for (std::size_t k = 0; k < pr.model.images.size(); ++k) {
      const ColmapImage& im = pr.model.images[k];
      const auto it = std::find(truth.names.begin(), truth.names.end(), im.name);
      const Eigen::Isometry3d& T = truth.camera_from_world[static_cast<std::size_t>(it - truth.names.begin())];
      from.col(static_cast<Eigen::Index>(k)) = -(im.camera_from_world.linear().transpose() * im.camera_from_world.translation());
      to.col(static_cast<Eigen::Index>(k)) = -(T.linear().transpose() * T.translation());
    }
    const double true_scale = Eigen::umeyama(from, to, true).topLeftCorner<3, 3>().col(0).norm();
    std::printf("  true %.5f mm/unit: scale error %+.3f %% (%.1f of its standard errors)\n", true_scale,
                100 * (pr.mm_per_unit / true_scale - 1), (pr.mm_per_unit - true_scale) / pr.mm_per_unit_error);
    ScanOptions o;
    o.registration.assume_aligned = true;
    o.die_diameter_mm = 2 * scene.rim_radius_mm;  // the prior a piece folder gives
    o.fit.max_order = 4;
    o.segment.link_spacings = link_spacings > 0 ? link_spacings : po.link_spacings;
    const ScanResult r = ProcessScans({pr.cloud}, o);
    CheckPhotoScan(pr, r, o);
    std::printf("  R = %.2f mm (truth %.2f, %+.3f %%), fit rms %.3f mm\n", r.fit.sphere_radius_mm, scene.radius_mm,
                100 * (r.fit.sphere_radius_mm / scene.radius_mm - 1), r.fit.rms_mm);
  } catch (const std::exception& e) {
    std::printf("  refused: %s\n", e.what());
  }
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  int views = 16, width = 1600, seeds = 0;
  unsigned first = 100;
  PhotoOptions po;
  std::string model_dir;
  double link_spacings = 0;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i], v = argv[i + 1];
    if (a == "--views") views = std::atoi(v.c_str());
    else if (a == "--width") width = std::atoi(v.c_str());
    else if (a == "--seeds") seeds = std::atoi(v.c_str());
    else if (a == "--first-seed") first = static_cast<unsigned>(std::atoi(v.c_str()));
    else if (a == "--matcher") po.matcher = v;
    else if (a == "--max-image-size") po.max_image_size = std::atoi(v.c_str());
    else if (a == "--max-features") po.max_features = std::atoi(v.c_str());
    else if (a == "--max-point-error") po.max_point_error = std::atof(v.c_str());
    else if (a == "--link-spacings") link_spacings = std::atof(v.c_str());
    else if (a == "--model-dir") model_dir = v;
    else {
      std::fprintf(stderr, "photos_bench: unknown option %s\n", a.c_str());
      return 2;
    }
  }
  const fs::path root = fs::temp_directory_path() / "anamorph_photos_bench";
  if (seeds == 0) {
    test::PhotoScene s;  // the defaults: the scene of issue 20
    s.views = views, s.width = width, s.height = width * 3 / 4, s.focal_px = width;
    RunOne(s, po, root, model_dir, link_spacings);
  }
  for (int k = 0; k < seeds; ++k) RunOne(test::RandomPhotoScene(first + k, views, width), po, root, model_dir, link_spacings);
  return 0;
}
