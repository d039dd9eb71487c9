// `anamorph optimize`: search a placement with fewer optical artifacts.
#include <iostream>

#include "anamorph/mesh/error.h"
#include "anamorph/optics/optimize.h"
#include "anamorph/piece/sculpt_step.h"
#include "command.h"

namespace anamorph::apps {
namespace {

const bool registered_optimize = RegisterCommand(
    "optimize", "Search delta, mu and the allowed moves of an installation for fewer optical artifacts (lower E)",
    [](CLI::App& cmd, CommonFlags& flags, int& exit_code) {
      static std::string installation, out_dir;
      static optics::OptimizeOptions options;
      static int size = 0;
      cmd.add_option("INSTALLATION", installation,
                     "Installation file (JSON; its \"optimize\" key sets the limits), or a piece folder")
          ->required();
      cmd.add_option("--out", out_dir,
                     "Output folder: installation.json, optimize.json, the sculpt outputs (default for a piece: PIECE/optimize)");
      cmd.add_option("--budget", options.budget, "Evaluations of E (default: optimize.budget, else 200)")
          ->check(CLI::Range(1, 100000));
      cmd.add_option("--seed", options.seed, "Seed of the random kicks (default: optimize.seed, else 1)")
          ->check(CLI::NonNegativeNumber);
      cmd.add_option("--size", size, "Square render size of each evaluation, pixels (default: the installation's)")
          ->check(CLI::Range(8, 16384));
      AddCommonFlags(cmd, flags);
      cmd.footer("Example: anamorph optimize examples/occluded/installation.json --out out/occluded\n"
                 "         anamorph optimize my-piece");
      cmd.callback([&] {
        options.quiet = flags.quiet;
        options.width = options.height = size;
        const bool is_piece = piece::PieceLayout::IsPiece(installation) && out_dir.empty();
        if (!is_piece && out_dir.empty()) throw Error("--out is required unless INSTALLATION is a piece folder");
        if (is_piece) out_dir = piece::PieceLayout(installation).optimize().string();
        const optics::OptimizeSummary summary =
            is_piece ? piece::RunOptimizeStep(piece::PieceLayout(installation), options, StepWarnings(flags))
                     : optics::RunOptimize(installation, out_dir, options);
        if (flags.json) {
          std::cout << summary.json;
        } else {
          std::cout << "E " << summary.E_before << " -> " << summary.E_after << " after " << summary.evaluations
                    << " evaluations; results in " << out_dir << " (installation.json, optimize.json, sculpture.ply)\n";
        }
        exit_code = kOk;
      });
    });

}  // namespace
}  // namespace anamorph::apps
