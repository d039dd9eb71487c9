// `anamorph scan`: raw scans of a polished mirror -> smooth mirror mesh.
#include <iostream>

#include "anamorph/mesh/atomic_file.h"
#include "anamorph/mesh/byte_reader.h"
#include "anamorph/mesh/error.h"
#include "anamorph/mesh/io.h"
#include "anamorph/scan/io.h"
#include "anamorph/scan/markers.h"
#include "anamorph/scan/photos.h"
#include "anamorph/scan/pipeline.h"
#include "anamorph/scan/simulate.h"
#include "anamorph/piece/scan_step.h"
#include "command.h"

namespace anamorph::apps {
namespace {

Eigen::Vector3d Vec3(const std::vector<double>& v, const std::string& flag) {
  if (v.size() != 3) throw Error(flag + ": expected 3 numbers x,y,z");
  return Eigen::Vector3d(v[0], v[1], v[2]);
}

struct PipelineFlags {
  std::string units = "auto";
  std::vector<double> crop_box, crop_center;
  double crop_radius = 0, die = 0, aperture = 0, voxel = 0, resolution = 2.0, margin = 3;
  std::string model = "sphere", reference, aperture_shape = "auto";
  std::vector<std::string> markers;
  int max_order = 20;
  bool canonical = false, aligned = false, no_outliers = false, keep_bench = false;
};

void AddPipelineFlags(CLI::App& c, PipelineFlags& f) {
  c.add_option("--units", f.units, "Length unit of the files: auto, mm, cm, m, in")->capture_default_str();
  c.add_option("--crop-box", f.crop_box, "Keep points inside x0,y0,z0,x1,y1,z1 (each scan's own frame, mm)")->delimiter(',')->expected(6);
  c.add_option("--crop-radius", f.crop_radius, "Keep points within this distance of --crop-center (mm)");
  c.add_option("--crop-center", f.crop_center, "Centre of --crop-radius: x,y,z (mm)")->delimiter(',')->expected(3);
  c.add_option("--die-diameter", f.die, "Press die diameter: the mirror is this circle about the clamp-ring axis (mm)");
  c.add_option("--aperture-diameter", f.aperture, "Polished aperture of the fit and mesh (mm; default: from the ring/die/data)");
  c.add_option("--edge-margin", f.margin, "Dropped inside the ring opening before fitting (mm)")->capture_default_str();
  c.add_option("--voxel", f.voxel, "Voxel downsampling of the cleaned scans (mm; 0 = off)")->capture_default_str();
  c.add_flag("--no-outlier-removal", f.no_outliers, "Skip the statistical outlier removal");
  c.add_flag("--keep-bench", f.keep_bench, "Do not remove the bench plane");
  c.add_flag("--aligned", f.aligned, "The scans already share one frame: skip the coarse alignment");
  c.add_option("--model", f.model, "Base surface: sphere or conic")->capture_default_str();
  c.add_option("--max-order", f.max_order,
               "Largest residual order (Zernike radial order / Legendre degree) tried by cross-validation (-1: none)")
      ->capture_default_str();
  c.add_option("--aperture-shape", f.aperture_shape,
               "Aperture: auto (from the points' footprint), round (Zernike residual) or rectangle (Legendre)")
      ->capture_default_str();
  c.add_option("--resolution", f.resolution, "Edge length of the output mesh (mm)")->capture_default_str();
  c.add_flag("--canonical", f.canonical, "Write the mesh in the mirror's own frame instead of the first scan's");
  c.add_option("--reference", f.reference, "Reference surface mesh (press prediction, CAD) to compare against");
  c.add_option("--markers", f.markers,
               "Reference-marker files (id,x,y,z per line, the scan's frame and unit), one per scan in the scans' "
               "order, comma separated; '-' for a scan without markers")
      ->delimiter(',');
}

scan::ScanOptions ToOptions(const PipelineFlags& f, const CommonFlags& common) {
  scan::ScanOptions o;
  o.import.units = f.units;
  if (!f.crop_box.empty()) {
    o.crop.box_min = Eigen::Vector3d(f.crop_box[0], f.crop_box[1], f.crop_box[2]);
    o.crop.box_max = Eigen::Vector3d(f.crop_box[3], f.crop_box[4], f.crop_box[5]);
  }
  o.crop.radius_mm = f.crop_radius;
  if (!f.crop_center.empty()) o.crop.center = Vec3(f.crop_center, "--crop-center");
  o.die_diameter_mm = f.die;
  o.aperture_diameter_mm = f.aperture;
  o.edge_margin_mm = f.margin;
  o.voxel_mm = f.voxel;
  o.remove_outliers = !f.no_outliers;
  o.remove_bench = !f.keep_bench;
  o.registration.assume_aligned = f.aligned;
  o.fit.model = f.model;
  o.fit.max_order = f.max_order;
  o.fit.aperture = f.aperture_shape;
  o.mesh.resolution_mm = f.resolution;
  o.mesh.canonical = f.canonical;
  o.reference = f.reference;
  o.threads = common.threads;
  o.marker_files.assign(f.markers.begin(), f.markers.end());
  if (!common.quiet) o.progress = [](const std::string& s) { std::cerr << "scan: " << s << "\n"; };
  return o;
}

void PrintResult(const scan::ScanResult& r, const std::filesystem::path& out, const CommonFlags& flags) {
  if (flags.json) std::cout << ReadFileBytes(out / "summary.json", "the scan summary");
  if (!flags.quiet) {
    std::cerr << "scan: fit rms " << r.fit.rms_mm << " mm, best-fit sphere R = " << r.fit.sphere_radius_mm << " mm, "
              << r.fit.aperture << " aperture " << r.fit.aperture_size_mm.x() << " x " << r.fit.aperture_size_mm.y()
              << " mm (" << r.fit.basis << " order " << r.fit.residual_order << "), slope error "
              << r.fit.slope_error_mrad << " mrad\n";
    for (const auto& w : r.warnings) std::cerr << "warning: " << w << "\n";
    std::cerr << "scan: wrote " << (out / "mirror.ply").string() << ", summary.json, deviation.png\n";
  }
}

const bool registered_scan = RegisterCommand(
    "scan", "Turn raw scans (or photos) of a polished mirror into a smooth mirror mesh with trusted normals",
    [](CLI::App& cmd, CommonFlags& flags, int& exit_code) {
      static std::vector<std::string> inputs;
      static std::string out;
      static PipelineFlags pf;
      cmd.add_option("SCAN", inputs, "Scan files: PLY, PCD, OBJ, STL, XYZ/CSV/TXT");
      cmd.add_option("--out", out, "Output folder (mirror.ply, summary.json, deviation.png)");
      AddPipelineFlags(cmd, pf);
      AddCommonFlags(cmd, flags);
      cmd.footer("Example: anamorph scan a.ply b.ply c.ply --out out/scan --die-diameter 300\n"
                 "         anamorph scan my-piece   (the scans in my-piece/scans/, results in my-piece/scan/)\n"
                 "         anamorph scan simulate --out out/sim && anamorph scan out/sim/scan_*.ply --out out/scan");

      // scan simulate
      auto* sim = cmd.add_subcommand("simulate", "Virtual scanner: partial scans of a dome, saddle or mirror mesh");
      static scan::SimulateOptions so;
      static std::string sim_out, sim_mesh;
      sim->add_option("--out", sim_out, "Output folder (scan_<i>.ply, truth.json)")->required();
      sim->add_option("--shape", so.shape, "dome, saddle or mesh")->capture_default_str();
      sim->add_option("--mesh", sim_mesh, "Mirror mesh to scan (sets --shape mesh)");
      sim->add_option("--radius", so.radius_mm, "Dome sphere radius / saddle curvature radius (mm)")->capture_default_str();
      sim->add_option("--aperture", so.aperture_mm, "Mirror aperture = ring opening (mm)")->capture_default_str();
      sim->add_option("--mirror-shape", so.mirror_shape, "round (fills the ring opening) or rectangle (inside it)")
          ->capture_default_str();
      sim->add_option("--mirror-width", so.mirror_width_mm, "Rectangle side along its x (mm)")->capture_default_str();
      sim->add_option("--mirror-depth", so.mirror_depth_mm, "Rectangle side along its y (mm)")->capture_default_str();
      sim->add_option("--mirror-angle", so.mirror_angle_deg, "Rectangle x side from the fixture x axis (deg)")
          ->capture_default_str();
      sim->add_option("--ripple", so.ripple_amplitude_mm, "Polishing ripple amplitude (mm)")->capture_default_str();
      sim->add_option("--ripple-period", so.ripple_period_mm, "Polishing ripple period (mm)")->capture_default_str();
      sim->add_option("--scans", so.scans, "Number of partial scans")->capture_default_str();
      sim->add_option("--overlap", so.overlap, "Overlap fraction between neighbouring scans")->capture_default_str();
      sim->add_option("--points", so.points_per_scan, "Points per scan")->capture_default_str();
      sim->add_option("--noise", so.noise_mm, "Gaussian noise per coordinate (mm)")->capture_default_str();
      sim->add_option("--outliers", so.outlier_fraction, "Outlier fraction")->capture_default_str();
      sim->add_option("--holes", so.holes_per_scan, "Specular drop-out holes per scan")->capture_default_str();
      sim->add_option("--bolts", so.bolts, "Bolt heads on the clamp ring")->capture_default_str();
      sim->add_option("--blocks", so.blocks, "Blocks on the clamp ring")->capture_default_str();
      sim->add_option("--max-rotation", so.max_rotation_deg, "Largest random rotation of a scan (deg)")->capture_default_str();
      sim->add_option("--max-translation", so.max_translation_mm, "Largest random translation of a scan (mm)")->capture_default_str();
      sim->add_option("--markers", so.markers, "Reference markers on the bench (written as scan_<i>.markers.csv)")
          ->capture_default_str();
      sim->add_option("--seed", so.seed, "Random seed")->capture_default_str();
      static unsigned random_scene = 0;
      static double random_density = 1.0;
      static bool no_bench = false;
      sim->add_option("--export", so.export_mode,
                      "separate (each scan in its own frame), aligned (one frame) or fused (one cloud)")
          ->capture_default_str();
      sim->add_option("--flange", so.flange_mm, "Flat sheet flange between the rim and the ring (mm)")->capture_default_str();
      sim->add_option("--ring-step", so.ring_step_mm, "Ring top above the rim (mm)")->capture_default_str();
      sim->add_flag("--no-bench", no_bench, "No bench in view");
      sim->add_option("--clutter", so.clutter, "Boxes on the bench beside the ring")->capture_default_str();
      sim->add_flag("--fixture-in-every-view", so.fixture_in_every_view, "Every view sees the whole ring");
      sim->add_option("--noise-lateral", so.noise_lateral_ratio,
                      "Lateral / axial noise (1: isotropic; below 1: mostly along the view ray)")
          ->capture_default_str();
      sim->add_option("--max-spin", so.max_spin_deg,
                      "Spin about the ring axis of each scan's motion, up to this (deg); then --max-rotation is a tilt "
                      "(< 0: --max-rotation about a random axis)")
          ->capture_default_str();
      sim->add_option("--random-scene", random_scene,
                      "Draw the whole scene from wide random ranges with this seed (other scene flags are ignored)");
      sim->add_option("--density", random_density, "With --random-scene: share of its 100k-1M points a view")
          ->capture_default_str();
      AddCommonFlags(*sim, flags);
      sim->footer("Example: anamorph scan simulate --shape saddle --radius 1500 --out out/sim");
      sim->callback([&] {
        if (!sim_mesh.empty()) {
          so.shape = "mesh";
          so.mesh = mesh::LoadMesh(sim_mesh);
        }
        if (random_scene > 0) so = scan::RandomScene(random_scene, random_density);
        if (no_bench) so.bench = false;
        const std::string truth = scan::SaveSimulatedScans(sim_out, scan::SimulateScans(so), [&](const auto& file, std::size_t n) {
          if (!flags.quiet) std::cerr << "simulate: wrote " << file.string() << " (" << n << " points)\n";
        });
        if (flags.json) std::cout << truth;
        exit_code = kOk;
      });

      // scan photos
      auto* ph = cmd.add_subcommand("photos", "Photogrammetry: COLMAP sparse model + ArUco scale -> mirror mesh");
      static std::string images, ph_out, workspace, colmap_model;
      static scan::PhotoOptions po;
      static PipelineFlags ppf;
      ph->add_option("IMAGES", images,
                     "Folder of photos of the mirror with ArUco markers on the clamp ring, or a piece folder (its photos/)");
      ph->add_option("--out", ph_out, "Output folder (required unless IMAGES is a piece folder)");
      ph->add_option("--model-dir", colmap_model, "Use an existing COLMAP model folder (text or binary) instead of running COLMAP");
      ph->add_option("--marker-size", po.marker_size_mm, "Printed ArUco marker side (mm); 0: use --die-diameter")->capture_default_str();
      ph->add_option("--colmap", po.colmap_executable, "The colmap program")->capture_default_str();
      ph->add_option("--dictionary", po.dictionary, "ArUco dictionary: 4X4_50, 5X5_100 or 6X6_250")->capture_default_str();
      ph->add_option("--min-markers", po.min_markers, "Fewest markers measured in two photos for the scale")
          ->capture_default_str();
      ph->add_option("--max-point-error", po.max_point_error,
                     "Model points with a reprojection error above this times the median are dropped")
          ->capture_default_str();
      ph->add_option("--max-scale-error", po.max_scale_error,
                     "Largest relative standard error of the marker scale accepted (0.001: 0.1 %)")
          ->capture_default_str();
      ph->add_option("--camera-model", po.camera_model, "COLMAP camera model (SIMPLE_RADIAL, PINHOLE, OPENCV, ...)")
          ->capture_default_str();
      ph->add_option("--camera-params", po.camera_params,
                     "Known intrinsics in COLMAP's order for --camera-model, comma separated (kept fixed), "
                     "e.g. f,cx,cy,k for SIMPLE_RADIAL");
      ph->add_option("--matcher", po.matcher,
                     "exhaustive (every pair), sequential (neighbours in file-name order) or vocab_tree (--vocab-tree)")
          ->capture_default_str();
      ph->add_option("--sequential-overlap", po.sequential_overlap, "sequential: photos matched on each side")
          ->capture_default_str();
      ph->add_option("--vocab-tree", po.vocab_tree_file, "COLMAP vocabulary tree file for --matcher vocab_tree");
      ph->add_option("--max-image-size", po.max_image_size, "Longer side the photos are scaled to for features (px)")
          ->capture_default_str();
      ph->add_option("--max-features", po.max_features, "SIFT features kept per photo")->capture_default_str();
      ph->add_flag("--upsample", po.upsample, "Also detect features on the photos doubled in size (slower)");
      AddPipelineFlags(*ph, ppf);
      AddCommonFlags(*ph, flags);
      ph->footer("Example: anamorph scan photos shots/ --marker-size 40 --out out/photo-scan\n"
                 "         anamorph scan photos my-piece --marker-size 40   (my-piece/photos/ -> my-piece/scan/, die from press.json)");
      ph->callback([&] {
        po.die_diameter_mm = ppf.die;
        po.threads = flags.threads;
        if (!flags.quiet) po.progress = [](const std::string& s) { std::cerr << "photos: " << s << "\n"; };
        if (ph_out.empty() && piece::PieceLayout::IsPiece(images)) {
          const piece::PieceLayout p(images);
          const scan::PhotoScanResult r =
              piece::RunPhotoScanStep(p, po, ToOptions(ppf, flags), StepWarnings(flags), colmap_model);
          PrintResult(r.scan, p.scan().string(), flags);
          exit_code = kOk;
          return;
        }
        if (ph_out.empty()) throw Error("scan photos: --out DIR is required (unless IMAGES is a piece folder)");
        const scan::PhotoScanResult r = scan::RunPhotoScan(images, colmap_model, ph_out, po, ToOptions(ppf, flags));
        PrintResult(r.scan, ph_out, flags);
        exit_code = kOk;
      });

      cmd.callback([&] {
        if (!cmd.get_subcommands().empty()) return;
        if (inputs.empty()) throw Error("scan: give one or more scan files (or a sub-command: simulate, photos)");
        if (inputs.size() == 1 && out.empty() && piece::PieceLayout::IsPiece(inputs[0])) {
          const piece::PieceLayout p(inputs[0]);
          const scan::ScanResult r = piece::RunScanStep(p, ToOptions(pf, flags), StepWarnings(flags));
          PrintResult(r, p.scan().string(), flags);
          exit_code = kOk;
          return;
        }
        if (out.empty()) throw Error("scan: --out DIR is required (unless the one argument is a piece folder)");
        std::vector<std::filesystem::path> paths(inputs.begin(), inputs.end());
        const scan::ScanResult r = scan::RunScan(paths, out, ToOptions(pf, flags));
        PrintResult(r, out, flags);
        exit_code = kOk;
      });
    });

}  // namespace
}  // namespace anamorph::apps
