// `anamorph studio PIECE...`: the editor and the press dashboard in the browser.
#include <csignal>
#include <atomic>
#include <chrono>
#include <iostream>
#include <thread>

#include "anamorph/studio/studio_server.h"
#include "command.h"

namespace anamorph::apps {
namespace {

std::atomic<bool> g_studio_stop{false};
extern "C" void OnStudioSignal(int) { g_studio_stop = true; }

const bool registered_studio = RegisterCommand(
    "studio", "Edit a piece in the browser (live preview, Save, Optimise, Export) and watch the press",
    [](CLI::App& cmd, CommonFlags& flags, int& exit_code) {
      static std::vector<std::string> pieces;
      static studio::StudioOptions options;
      static double max_upload_mb = 64;
      cmd.add_option("PIECE", pieces, "Piece folder(s) holding installation.json")->required()->check(CLI::ExistingDirectory);
      cmd.add_option("--port", options.port, "Port (0 picks a free one)")->capture_default_str();
      cmd.add_option("--bind", options.bind, "Address to listen on (loopback unless --allow-remote)")->capture_default_str();
      cmd.add_flag("--allow-remote", options.allow_remote,
                   "Allow a --bind address outside loopback; every request then needs the token");
      cmd.add_option("--token", options.token, "Token for --allow-remote (default: a random one, printed)");
      cmd.add_option("--preview-size", options.preview_size, "Preview render size in pixels (square)")->capture_default_str();
      cmd.add_option("--max-upload-mb", max_upload_mb, "Largest sculpture upload in MiB")->capture_default_str();
      cmd.add_flag("--press-simulator", options.press_simulator,
                   "The press dashboard runs against an in-process simulator (no hardware)");
      cmd.add_option("--press-time-scale", options.press_time_scale, "Simulator seconds per second")->capture_default_str();
      cmd.add_option("--press-watchdog-ms", options.press_watchdog_ms,
                     "The simulated PLC's watchdog timeout [ms] (as press simulate --watchdog-ms)")
          ->capture_default_str();
      cmd.add_option("--web", options.web_dir, "Folder of the built front-end (default: the build's)");
      AddCommonFlags(cmd, flags);
      cmd.footer("Example: anamorph studio examples/occluded --port 8080   (then open http://127.0.0.1:8080/)");
      cmd.callback([&] {
        options.max_upload_bytes = static_cast<long>(max_upload_mb * 1024 * 1024);
        std::vector<std::filesystem::path> folders(pieces.begin(), pieces.end());
        studio::StudioServer server(folders, options);
        server.Start();
        // Tests and scripts read this line to find the port.
        std::cout << "studio: " << server.url() << std::endl;
        struct sigaction sa {};
        sa.sa_handler = OnStudioSignal;
        sigemptyset(&sa.sa_mask);
        sigaction(SIGINT, &sa, nullptr);
        sigaction(SIGTERM, &sa, nullptr);
        while (!g_studio_stop) std::this_thread::sleep_for(std::chrono::milliseconds(100));
        if (!flags.quiet) std::cerr << "studio: stopping (a running press is vented)\n";
        server.Stop();
        exit_code = kOk;
      });
    });

}  // namespace
}  // namespace anamorph::apps
