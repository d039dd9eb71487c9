// `anamorph deflect`: phase-measuring deflectometry of a polished mirror.
#include <fstream>
#include <iostream>
#include <sstream>

#include "anamorph/deflect/calibrate.h"
#include "anamorph/deflect/decode.h"
#include "anamorph/deflect/dome.h"
#include "anamorph/deflect/patterns.h"
#include "anamorph/deflect/simulate.h"
#include "anamorph/mesh/atomic_file.h"
#include "anamorph/mesh/error.h"
#include "anamorph/mesh/io.h"
#include "anamorph/piece/deflect_step.h"
#include "command.h"

namespace anamorph::apps {
namespace {

std::function<void(const std::string&)> Progress(const CommonFlags& flags, const std::string& tag) {
  if (flags.quiet) return {};
  return [tag](const std::string& s) { std::cerr << tag << ": " << s << "\n"; };
}

const bool registered_deflect = RegisterCommand(
    "deflect", "Deflectometry: measure a polished mirror's slopes from fringe photos, correcting the scanned shape",
    [](CLI::App& cmd, CommonFlags& flags, int& exit_code) {
      static std::string rig_folder, prior, out;
      static deflect::DecodeOptions options;
      cmd.add_option("RIG", rig_folder, "Rig folder: rig.json, measure/, reference/ (see docs/deflect.md); or a piece folder: "
                     "PIECE/rig/ with PIECE/scan/mirror.ply as the prior -> PIECE/deflect/");
      cmd.add_option("--shape", prior, "Height prior: the scanned mirror (anamorph scan's mirror.ply), in the rig's fixture frame");
      cmd.add_option("--out", out, "Output folder (mirror.ply, slope and height maps, summary.json)");
      cmd.add_option("--grid", options.grid_mm, "Slope integration grid spacing (mm)")->capture_default_str();
      cmd.add_option("--iterations", options.max_iterations, "Most height <-> normal iterations")->capture_default_str();
      cmd.add_option("--min-modulation", options.phase.min_modulation, "Fringe modulation below which a pixel is dropped (0..1)")
          ->capture_default_str();
      AddCommonFlags(cmd, flags);
      cmd.footer(
          "Example: anamorph deflect dome --ripple 0.1 --dent 0.005 --out rippled.ply\n"
          "         anamorph deflect dome --out sphere.ply\n"
          "         anamorph deflect simulate rippled.ply --out rig\n"
          "         anamorph deflect calibrate rig\n"
          "         anamorph deflect rig --shape sphere.ply --out measured");

      // deflect dome
      auto* dome = cmd.add_subcommand("dome", "Write a test mirror: a concave dome with an optional polishing ripple and dent");
      static deflect::DomeOptions dome_options;
      static std::string dome_out;
      static std::vector<double> dent_at;
      dome->add_option("--out", dome_out, "Mesh file to write (.ply)")->required();
      dome->add_option("--diameter", dome_options.diameter_mm, "Dome diameter (mm)")->capture_default_str();
      dome->add_option("--depth", dome_options.depth_mm, "Dome depth at the rim (mm)")->capture_default_str();
      dome->add_option("--spacing", dome_options.spacing_mm, "Mesh grid spacing (mm)")->capture_default_str();
      dome->add_option("--ripple", dome_options.ripple_amplitude_mm, "Polishing ripple amplitude (mm)")->capture_default_str();
      dome->add_option("--wavelength", dome_options.ripple_wavelength_mm, "Ripple wavelength (mm)")->capture_default_str();
      dome->add_option("--ripple-angle", dome_options.ripple_angle_deg, "Ripple direction from +x (deg)")->capture_default_str();
      dome->add_option("--dent", dome_options.dent_depth_mm, "Local dent depth (mm)")->capture_default_str();
      dome->add_option("--dent-at", dent_at, "Dent centre x,y (mm)")->delimiter(',')->expected(2);
      dome->add_option("--dent-sigma", dome_options.dent_sigma_mm, "Dent Gaussian sigma (mm)")->capture_default_str();
      AddCommonFlags(*dome, flags);
      dome->footer("Example: anamorph deflect dome --ripple 0.1 --wavelength 150 --dent 0.005 --out rippled.ply");
      dome->callback([&] {
        if (!dent_at.empty()) dome_options.dent_center_mm = Eigen::Vector2d(dent_at[0], dent_at[1]);
        const auto m = deflect::MakeDome(dome_options);
        mesh::SaveMesh(dome_out, m);
        if (!flags.quiet) std::cerr << "deflect dome: wrote " << dome_out << " (" << m.NumVertices() << " vertices, R = " << dome_options.SphereRadius() << " mm)\n";
        exit_code = kOk;
      });

      // deflect patterns
      auto* patterns = cmd.add_subcommand("patterns", "Write the screen's fringe and grey-level PNGs for a rig");
      static std::string patterns_rig, patterns_out;
      patterns->add_option("RIG_JSON", patterns_rig, "rig.json (its screen size and fringes)")->required();
      patterns->add_option("--out", patterns_out, "Output folder")->required();
      AddCommonFlags(*patterns, flags);
      patterns->footer("Example: anamorph deflect patterns rig/rig.json --out screen");
      patterns->callback([&] {
        const deflect::Rig rig = deflect::LoadRig(patterns_rig);
        deflect::WritePatterns(patterns_out, rig);
        if (!flags.quiet) std::cerr << "deflect patterns: wrote " << patterns_out << "/ (show them in sequence.txt's order)\n";
        exit_code = kOk;
      });

      // deflect simulate
      auto* sim = cmd.add_subcommand("simulate", "Render the photos a deflectometry rig takes of a mirror (true rig beside them)");
      static std::string mirror, sim_out;
      static deflect::SimulateOptions so;
      sim->add_option("MIRROR", mirror, "Mirror mesh (height field, reflective side +Z, mm)")->required();
      sim->add_option("--out", sim_out, "Rig folder to write")->required();
      sim->add_option("--noise", so.noise_dn, "Camera read noise (8-bit DN, 1 sigma)")->capture_default_str();
      sim->add_option("--blur", so.blur_sigma_px, "Defocus blur sigma (px)")->capture_default_str();
      sim->add_option("--exposure", so.exposure, "Camera exposure (1 = a white screen seen directly fills the range)")->capture_default_str();
      sim->add_option("--screen-gamma", so.screen_gamma, "Display gamma")->capture_default_str();
      sim->add_option("--camera-gamma", so.camera_gamma, "Camera response exponent")->capture_default_str();
      sim->add_option("--supersample", so.supersample, "Sub-pixels per axis")->capture_default_str();
      sim->add_option("--seed", so.seed, "Noise seed")->capture_default_str();
      AddCommonFlags(*sim, flags);
      sim->footer("Example: anamorph deflect simulate rippled.ply --noise 3 --out rig");
      sim->callback([&] {
        so.progress = Progress(flags, "deflect simulate");
        deflect::Simulate(mesh::LoadMesh(mirror), sim_out, so);
        exit_code = kOk;
      });

      // deflect calibrate
      auto* cal = cmd.add_subcommand("calibrate", "Calibrate the rig from its ChArUco, marker and reference-mirror photos (rewrites RIG/rig.json)");
      static std::string cal_rig;
      static deflect::CalibrateOptions co;
      cal->add_option("RIG", cal_rig, "Rig folder")->required();
      AddCommonFlags(*cal, flags);
      cal->footer("Example: anamorph deflect calibrate rig");
      cal->callback([&] {
        co.progress = Progress(flags, "deflect calibrate");
        deflect::CalibrationReport report;
        const deflect::Rig rig = deflect::Calibrate(cal_rig, co, &report);
        deflect::SaveRig(std::filesystem::path(cal_rig) / "rig.json", rig);
        const std::string summary = deflect::CalibrationReportJson(report);
        WriteTextAtomically(std::filesystem::path(cal_rig) / "calibration.json", summary);
        if (flags.json) std::cout << summary;
        if (!flags.quiet)
          std::cerr << "deflect calibrate: rms ChArUco " << report.refined_charuco_rms_px << " px, marker edges " << report.refined_edge_rms_px
                    << " px, reflected screen " << report.refined_screen_rms_px << " px; wrote "
                    << (std::filesystem::path(cal_rig) / "rig.json").string() << " and calibration.json (" << report.seconds << " s)\n";
        exit_code = kOk;
      });

      cmd.callback([&] {
        if (!cmd.get_subcommands().empty()) return;
        if (rig_folder.empty()) throw Error("deflect: give a rig folder (or a sub-command: dome, patterns, simulate, calibrate)");
        if (piece::PieceLayout::IsPiece(rig_folder) && (!prior.empty() || !out.empty())) {
          throw Error("deflect: " + rig_folder + " is a piece folder, whose prior (scan/mirror.ply) and output (deflect/) "
                      "are fixed; drop --shape and --out, or give a rig folder instead");
        }
        if (piece::PieceLayout::IsPiece(rig_folder)) {
          const auto result = piece::RunDeflectStep(piece::PieceLayout(rig_folder), options, Progress(flags, "deflect"));
          if (!flags.quiet)
            std::cerr << "deflect: slope rms vs the scan " << result.slope_rms_urad << " urad, coverage " << 100 * result.coverage
                      << "%; wrote " << (std::filesystem::path(rig_folder) / "deflect").string() << "/\n";
          exit_code = kOk;
          return;
        }
        if (prior.empty()) throw Error("deflect: --shape PRIOR.ply is required (the scanned mirror, the height prior)");
        if (out.empty()) throw Error("deflect: --out DIR is required");
        options.progress = Progress(flags, "deflect");
        const auto result = deflect::Decode(rig_folder, mesh::LoadMesh(prior), options);
        deflect::WriteDecode(out, result, deflect::LoadRig(std::filesystem::path(rig_folder) / "rig.json"));
        if (flags.json) {
          std::ifstream in(std::filesystem::path(out) / "summary.json");
          std::cout << in.rdbuf();
        }
        if (!flags.quiet)
          std::cerr << "deflect: slope rms vs prior " << result.slope_rms_urad << " urad, height rms " << result.height_rms_um
                    << " um, coverage " << 100 * result.coverage << "%, " << result.iterations << " iterations; wrote " << out << "/\n";
        exit_code = kOk;
      });
    });

}  // namespace
}  // namespace anamorph::apps
