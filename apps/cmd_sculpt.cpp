// `anamorph sculpt`: deform a sculpture for an installation and verify it.
#include <iostream>

#include "anamorph/optics/sculpt.h"
#include "command.h"

namespace anamorph::apps {
namespace {

const bool registered = RegisterCommand(
    "sculpt", "Deform the sculpture of an installation so it looks right through its mirrors and lenses",
    [](CLI::App& cmd, CommonFlags& flags, int& exit_code) {
      static std::string installation, out_dir;
      static optics::SculptOptions options;
      cmd.add_option("INSTALLATION", installation, "Installation file (JSON, comments allowed)")->required();
      cmd.add_option("--out", out_dir, "Output folder")->required();
      cmd.add_option("--width", options.width, "Verification render width in pixels (default: the installation's)");
      cmd.add_option("--height", options.height, "Verification render height in pixels");
      AddCommonFlags(cmd, flags);
      cmd.footer("Example: anamorph sculpt examples/sphere-mirror/installation.json --out out/sphere-mirror");
      cmd.callback([&] {
        options.quiet = flags.quiet;
        const optics::SculptSummary summary = optics::RunSculpt(installation, out_dir, options);
        if (flags.json) std::cout << summary.json;
        else std::cout << "results in " << out_dir << " (summary.json, sculpture.ply, view_*.png)\n";
        exit_code = kOk;
      });
    });

}  // namespace
}  // namespace anamorph::apps
