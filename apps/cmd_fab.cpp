// `anamorph fab MESH --out DIR`: make a deformed sculpture castable or printable.
#include <array>
#include <iostream>

#include "anamorph/fab/fab.h"
#include "anamorph/mesh/error.h"
#include "anamorph/piece/fab_step.h"
#include "command.h"

namespace anamorph::apps {
namespace {

const bool registered_fab = RegisterCommand(
    "fab", "Make a sculpture castable or printable: repair, hollow, drain holes, shrink, STL/3MF, report",
    [](CLI::App& cmd, CommonFlags& flags, int& exit_code) {
      struct Args {
        std::string mesh, out;
        double wall = 4.0, voxel = 0.0, shrink = 2.0, density = 0.0, tolerance = 0.3, base = 0.0;
        double hole_diameter = 6.0, overhang = 45.0;
        std::string alloy = "silicon-bronze", holes = "auto";
        std::vector<std::string> formats = {"stl", "3mf"};
        std::array<double, 3> build_dir = {0, 0, 1};
        std::vector<std::array<double, 3>> hole_at;
        bool no_repair = false, no_images = false;
      };
      static Args a;
      AddCommonFlags(cmd, flags);
      cmd.add_option("MESH", a.mesh, "Input mesh (PLY, OBJ or STL), e.g. from anamorph sculpt, or a piece folder")->required();
      cmd.add_option("--out", a.out, "Output folder (default for a piece: PIECE/fab)");
      cmd.add_option("--wall", a.wall, "Wall thickness in mm; 0 casts solid (default 4)")->check(CLI::Range(0.0, 100.0));
      cmd.add_option("--voxel", a.voxel, "Voxel size of the hollowing in mm (default wall/4)")->check(CLI::Range(0.0, 50.0));
      cmd.add_option("--shrink", a.shrink, "Shrink allowance in percent (default 2.0; use the foundry's figure)");
      cmd.add_option("--alloy", a.alloy, "silicon-bronze (8.5 g/cm3) or tin-bronze (8.8 g/cm3)")
          ->check(CLI::IsMember({"silicon-bronze", "tin-bronze"}));
      cmd.add_option("--density", a.density, "Alloy density in g/cm3 (overrides --alloy)");
      cmd.add_option("--holes", a.holes, "Drain holes: auto (lowest point of each cavity) or none (default auto)")
          ->check(CLI::IsMember({"auto", "none"}));
      cmd.add_option("--hole-at", a.hole_at, "Extra drain hole at x,y,z (mm), repeatable")->delimiter(',');
      cmd.add_option("--hole-diameter", a.hole_diameter, "Drain hole diameter in mm (default 6)");
      cmd.add_option("--base", a.base, "Cut a flat base this many mm above the lowest point (default 0 = none)")
          ->check(CLI::Range(0.0, 10000.0));
      cmd.add_option("--tolerance", a.tolerance, "Detail tolerance of the repair in mm (default 0.3)");
      cmd.add_option("--formats", a.formats, "Comma-separated: stl,3mf,ply,obj (default stl,3mf)")->delimiter(',');
      cmd.add_option("--build-dir", a.build_dir, "Printer's up direction x,y,z for overhangs (default 0,0,1)")
          ->delimiter(',');
      cmd.add_option("--overhang", a.overhang, "Overhang angle from vertical in degrees (default 45)");
      cmd.add_flag("--no-repair", a.no_repair, "Skip the repair step");
      cmd.add_flag("--no-images", a.no_images, "Skip the PNG images of the report");
      cmd.footer(
          "Writes DIR/casting.stl, DIR/casting.3mf, DIR/report.json, DIR/report.html (+ PNG images).\n"
          "Example: anamorph fab sculpture.ply --out out/fab --wall 4 --shrink 1.8 --base 2\n"
          "         anamorph fab my-piece");
      cmd.callback([&] {
        fab::FabOptions options;
        options.repair = !a.no_repair;
        options.repair_options.tolerance_mm = a.tolerance;
        options.hollow = a.wall > 0.0;
        options.hollow_options.wall_mm = a.wall > 0.0 ? a.wall : options.hollow_options.wall_mm;
        options.hollow_options.voxel_mm = a.voxel;
        options.drain_holes = true;
        options.hole_options.at_lowest_points = a.holes == "auto";
        options.hole_options.diameter_mm = a.hole_diameter;
        for (const auto& [x, y, z] : a.hole_at) options.hole_options.positions.emplace_back(x, y, z);
        options.base.height_mm = a.base;
        options.shrink.percent = a.shrink;
        if (a.alloy == "tin-bronze") {
          options.alloy = fab::kTinBronze.name;
          options.density_g_cm3 = fab::kTinBronze.density_g_cm3;
        }
        if (a.density > 0.0 || cmd.count("--density") > 0) {
          options.alloy = "custom";
          options.density_g_cm3 = a.density;
        }
        options.formats = a.formats;
        options.overhang.build_direction = Eigen::Vector3d(a.build_dir[0], a.build_dir[1], a.build_dir[2]);
        options.overhang.angle_deg = a.overhang;
        options.images = !a.no_images;
        options.threads = flags.threads;
        fab::Progress progress;
        if (!flags.quiet) progress = [](const std::string& text) { std::cerr << "fab: " << text << "\n"; };
        const bool is_piece = piece::PieceLayout::IsPiece(a.mesh) && a.out.empty();
        if (!is_piece && a.out.empty()) throw Error("--out is required unless MESH is a piece folder");
        if (is_piece) a.out = piece::PieceLayout(a.mesh).fab().string();
        const fab::FabOutput out = is_piece ? piece::RunFabStep(piece::PieceLayout(a.mesh), options, progress)
                                            : fab::RunFab(a.mesh, a.out, options, progress);
        if (flags.json) std::cout << out.report_json << "\n";
        if (!flags.quiet) {
          const fab::FabResult& r = out.result;
          std::cerr << "fab: " << r.casting.NumFaces() << " triangles, "
                    << (r.output_check.IsSolid() ? "valid solid" : "NOT a valid solid") << ", volume " << r.volume_mm3
                    << " mm3, mass " << r.mass_g << " g (" << options.alloy << ")";
          if (r.wall_measured) std::cerr << ", wall min " << r.wall.min_mm << " / median " << r.wall.median_mm << " mm";
          std::cerr << "\n";
          for (const std::string& w : r.warnings) std::cerr << "fab: warning: " << w << "\n";
          std::cerr << "fab: wrote " << out.files.size() << " files to " << a.out << "\n";
        }
        exit_code = out.result.output_check.IsSolid() ? kOk : kRuntimeFailure;
      });
    });

}  // namespace
}  // namespace anamorph::apps
