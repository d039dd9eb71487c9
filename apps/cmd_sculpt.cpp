// `anamorph sculpt`: deform a sculpture for an installation and verify it.
#include <iostream>

#include "anamorph/mesh/error.h"
#include "anamorph/optics/sculpt.h"
#include "anamorph/piece/sculpt_step.h"
#include "command.h"

namespace anamorph::apps {
namespace {

const bool registered_sculpt = RegisterCommand(
    "sculpt", "Deform the sculpture of an installation so it looks right through its mirrors and lenses",
    [](CLI::App& cmd, CommonFlags& flags, int& exit_code) {
      static std::string installation, out_dir;
      static optics::SculptOptions options;
      cmd.add_option("INSTALLATION", installation, "Installation file (JSON, comments allowed), or a piece folder")
          ->required();
      cmd.add_option("--out", out_dir, "Output folder (default for a piece: PIECE/sculpt)");
      cmd.add_option("--width", options.width, "Verification render width in pixels (default: the installation's)");
      cmd.add_option("--height", options.height, "Verification render height in pixels");
      cmd.add_flag("--povray", options.povray,
                   "Also render the physical view with POV-Ray (independent check): povray/, verification.povray");
      AddCommonFlags(cmd, flags);
      cmd.footer("Example: anamorph sculpt examples/sphere-mirror/installation.json --out out/sphere-mirror\n"
                 "         anamorph sculpt my-piece");
      cmd.callback([&] {
        options.quiet = flags.quiet;
        const bool is_piece = piece::PieceLayout::IsPiece(installation) && out_dir.empty();
        if (!is_piece && out_dir.empty()) throw Error("--out is required unless INSTALLATION is a piece folder");
        if (is_piece) out_dir = piece::PieceLayout(installation).sculpt().string();
        const optics::SculptSummary summary =
            is_piece ? piece::RunSculptStep(piece::PieceLayout(installation), options, StepWarnings(flags))
                     : optics::RunSculpt(installation, out_dir, options);
        if (flags.json) std::cout << summary.json;
        else std::cout << "results in " << out_dir << " (summary.json, sculpture.ply, view_*.png)\n";
        exit_code = kOk;
      });
    });

}  // namespace
}  // namespace anamorph::apps
