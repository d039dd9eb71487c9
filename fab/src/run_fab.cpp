#include <chrono>

#include "anamorph/fab/export.h"
#include "anamorph/fab/fab.h"
#include "anamorph/mesh/atomic_file.h"
#include "anamorph/mesh/error.h"
#include "anamorph/mesh/io.h"
#include "anamorph/mesh/staging_dir.h"
#include "report.h"

namespace anamorph::fab {

std::string ReportJson(const FabResult& result, const FabOptions& options, const std::string& input_name) {
  return internal::ReportToJson(result, options, input_name).dump(2);
}

FabOutput RunFab(const std::filesystem::path& input, const std::filesystem::path& out_dir, const FabOptions& options,
                 const Progress& progress) {
  options.Check();
  if (out_dir.empty()) throw Error("--out: give an output folder");
  if (std::filesystem::exists(out_dir) && !std::filesystem::is_directory(out_dir)) {
    throw Error("--out '" + out_dir.string() + "' exists and is not a folder");
  }
  auto say = [&](const std::string& text) {
    if (progress) progress(text);
  };
  say("loading " + input.string());
  const mesh::TriMesh mesh = mesh::LoadMesh(input);
  FabOutput out;
  out.result = Fabricate(mesh, options, progress);
  const FabResult& r = out.result;

  // Everything is complete in memory; now write into a staging folder.
  StagingDir staging(out_dir);
  std::vector<std::string> names;
  auto start = std::chrono::steady_clock::now();
  for (const std::string& format : options.formats) {
    const std::string name = "casting." + format;
    say("writing " + name);
    const std::filesystem::path path = staging.path() / name;
    if (format == "stl") WriteStl(path, r.casting);
    else if (format == "3mf") Write3mf(path, r.casting);
    else mesh::SaveMesh(path, r.casting);
    names.push_back(name);
  }
  std::vector<std::string> images;
  if (options.images) {
    say("drawing the report images");
    internal::WriteViewsPng(staging.path() / "views.png", r.casting, r.overhanging);
    images.push_back("views.png");
    if (r.wall_measured) {
      internal::WriteWallHistogramPng(staging.path() / "wall_histogram.png", r.wall, options.hollow_options.wall_mm);
      images.push_back("wall_histogram.png");
    }
  }
  nlohmann::json report = internal::ReportToJson(r, options, input.string());
  report["seconds"]["export"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  names.insert(names.end(), images.begin(), images.end());
  names.push_back("report.html");
  names.push_back("report.json");
  report["files"] = names;
  out.report_json = report.dump(2);
  WriteTextAtomically(staging.path() / "report.html", internal::ReportHtml(report, images));
  WriteTextAtomically(staging.path() / "report.json", out.report_json + "\n");
  staging.Commit();
  for (const std::string& name : names) out.files.push_back(out_dir / name);
  return out;
}

}  // namespace anamorph::fab
