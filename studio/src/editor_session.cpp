#include "anamorph/studio/editor_session.h"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <fstream>

#include <nlohmann/json.hpp>
#include <utility>

#include "anamorph/fab/fab.h"
#include "anamorph/mesh/atomic_file.h"
#include "anamorph/mesh/encode.h"
#include "anamorph/mesh/io.h"
#include "anamorph/mesh/json_eigen.h"
#include "anamorph/optics/optimize.h"
#include "anamorph/optics/sculpt.h"
#include "anamorph/optics/view_images.h"
#include "anamorph/piece/step_record.h"
#include "anamorph/studio/piece_files.h"
#include "anamorph/studio/request_error.h"

namespace anamorph::studio {
namespace {

using nlohmann::json;


json BoxJson(const Eigen::AlignedBox3d& b) {
  if (b.isEmpty()) return nullptr;
  return {{"min", ToJson(b.min())}, {"max", ToJson(b.max())}, {"size_mm", ToJson(b.sizes())}};
}

// An empty body means "no options".
json OptionalBody(const std::string& body) {
  if (body.find_first_not_of(" \t\r\n") == std::string::npos) return json::object();
  json j = json::parse(body, nullptr, false);
  if (j.is_discarded() || !j.is_object()) throw RequestError(400, "the request body is not a JSON object: " + body.substr(0, 80));
  return j;
}

int IntOption(const json& j, const std::string& key, int fallback, int min, int max) {
  if (!j.contains(key)) return fallback;
  const json& value = j[key];
  if (!value.is_number_integer()) throw RequestError(400, key + ": expected an integer, got " + value.dump());
  // Compared as 64-bit numbers: converting a larger number to int first would wrap it into range.
  const bool in_range = value.is_number_unsigned() ? std::cmp_less_equal(value.get<std::uint64_t>(), max)
                                                   : value.get<std::int64_t>() >= min && value.get<std::int64_t>() <= max;
  if (!in_range)
    throw RequestError(400, key + " = " + value.dump() + ": must be in " + std::to_string(min) + ".." + std::to_string(max));
  return value.get<int>();
}

double Seconds(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

// Each optic and what is traced for it; a predicted one says so, and what it
// was predicted from, so the page never shows a prediction as the scan.
json OpticsJson(const optics::Installation& inst, const piece::PieceLayout& layout,
                const std::optional<piece::PredictedDome>& dome) {
  json optics = json::array();
  for (const optics::ElementSpec& e : inst.optics) {
    json o = {{"name", e.name}, {"material", e.material == optics::Material::kMirror ? "mirror" : "glass"},
              {"predicted", e.predicted}, {"measured", e.measured}, {"mesh", nullptr}, {"traced", nullptr}};
    std::string source = std::string("built-in ") + (e.shape ? optics::ToString(e.shape->type) : "shape");
    if (!e.mesh.empty()) {
      o["mesh"] = piece::PathInPiece(layout, e.mesh);
      o["traced"] = piece::PathInPiece(layout, e.TracedMesh());
      source = "mesh " + o["mesh"].get<std::string>();
    }
    if (e.measured) {
      source = "MEASURED by deflectometry: " + o["traced"].get<std::string>() + " (the scan " + o["mesh"].get<std::string>() +
               " corrected by the polished mirror's measured slopes)";
    }
    if (e.predicted) {
      const bool from_press = dome && std::filesystem::absolute(dome->mesh).lexically_normal() ==
                                          std::filesystem::absolute(e.predicted_mesh).lexically_normal();
      source = "PREDICTED, not scanned: " + o["mesh"].get<std::string>() + " does not exist yet; " +
               (from_press ? dome->Describe() : "its stand-in " + o["traced"].get<std::string>()) + " is traced instead";
    }
    o["source"] = source;
    optics.push_back(o);
  }
  return optics;
}

// "#rrggbb" of a colour of optics' pictures (blue, green, red bytes), so the
// page draws what side_view.png does in the same colours.
std::string HexColour(const unsigned char bgr[3]) {
  char text[8];
  std::snprintf(text, sizeof text, "#%02x%02x%02x", bgr[2], bgr[1], bgr[0]);
  return text;
}

// Both eyes' placement in the summary: the counts, the box with full stereo
// placement, and the version of the per-vertex flags (GET .../stereo).
json StereoJson(const optics::ArtifactEnergy::Preview& p, long flags_version) {
  if (!p.stereo) return {{"unavailable", p.stereo_unavailable}};
  return {{"placed", p.stereo->realisable_count},
          {"unrealisable", p.stereo->unrealisable},
          {"box", BoxJson(p.stereo_box)},
          {"flags_version", flags_version},
          {"colours", {{"placed", HexColour(optics::kSideViewServedBgr)}, {"unrealisable", HexColour(optics::kSideViewUnservedBgr)}}}};
}

optics::EnergyConstraints ConstraintsOf(const optics::Installation& inst) {
  optics::EnergyConstraints c;
  c.workspace = inst.optimize.workspace;
  c.max_size_mm = inst.optimize.max_size_mm;
  return c;
}

}  // namespace

std::string StereoFlags(const optics::StereoPlacement& stereo) {
  std::string flags(stereo.realisable.size(), '\0');
  for (size_t v = 0; v < flags.size(); ++v) flags[v] = stereo.realisable[v] ? 1 : stereo.unserved[v] ? 2 : 0;
  return flags;
}

void SessionOptions::Check() const {
  if (preview_size < 32 || preview_size > 2048)
    throw Error("preview size " + std::to_string(preview_size) + ": must be in 32..2048 pixels");
}

EditorSession::EditorSession(const std::filesystem::path& piece, const SessionOptions& options)
    : layout_(piece), name_(PieceName(piece)), options_(options), queue_([this](const Request& r) { return Compute(r); }) {
  options_.Check();
  if (!piece::PieceLayout::IsPiece(piece))
    throw Error(piece.string() + ": not a piece folder (it needs installation.json; see docs/piece.md)");
  predicted_dome_ = piece::UpdatePredictedDome(layout_);
  base_ = optics::LoadInstallation(layout_.installation());
  energy_ = std::make_shared<const optics::ArtifactEnergy>(base_, options_.preview_size, options_.preview_size);
  state_ = saved_state_ = EditorStateFromInstallation(base_);
}

EditorSession::~EditorSession() {
  optimize_.Cancel();
  WaitForJobs();
}

void EditorSession::WaitForJobs() {
  optimize_.Wait();
  export_.Wait();
}

void EditorSession::UseMeshesMadeSince() {
  std::lock_guard<std::mutex> lock(mutex_);
  optics::Installation updated = base_;
  bool changed = false;
  for (optics::ElementSpec& e : updated.optics) {
    const bool scanned_now = e.predicted && std::filesystem::exists(e.mesh);
    const bool measured_now = !e.measured && !e.measured_mesh.empty() && std::filesystem::exists(e.measured_mesh);
    if (!scanned_now && !measured_now) continue;
    e.predicted = e.predicted && !scanned_now && !measured_now;
    e.measured = e.measured || measured_now;
    changed = true;
  }
  if (!changed) return;
  try {
    energy_ = std::make_shared<const optics::ArtifactEnergy>(updated, options_.preview_size, options_.preview_size);
  } catch (const Error& e) {
    throw RequestError(422, std::string("the mirror made since the studio started cannot be used: ") + e.what());
  }
  base_ = std::move(updated);
}

std::string EditorSession::StateJson() {
  try {
    UseMeshesMadeSince();
  } catch (const RequestError&) {
    // A mirror that cannot be used yet: the state stays as it was, and the next preview says why.
  }
  std::lock_guard<std::mutex> lock(mutex_);
  const json optics = OpticsJson(base_, layout_, predicted_dome_);
  json workspace = nullptr;
  if (base_.optimize.workspace) workspace = BoxJson(*base_.optimize.workspace);
  const long version = queue_.Latest().ticket;
  return json{{"piece", name_},
              {"state", json::parse(EditorStateToJson(state_))},
              {"saved", state_ == saved_state_ && !base_changed_},
              {"sculpture", base_.sculpture.mesh.empty() ? "generated" : base_.sculpture.mesh.filename().string()},
              {"optics", optics},
              {"workspace", workspace},
              {"max_size_mm", base_.optimize.max_size_mm ? json(*base_.optimize.max_size_mm) : json()},
              {"fov_deg", base_.viewer.fov_deg},
              {"preview_size", options_.preview_size},
              {"version", version},
              {"previews_computed", queue_.computed()},
              {"previews_replaced", queue_.replaced()}}
      .dump();
}

PreviewResult EditorSession::Compute(const Request& request) {
  const auto t0 = std::chrono::steady_clock::now();
  const optics::Installation candidate = ApplyEditorState(request.base, request.state);
  const optics::ArtifactEnergy::Preview p = request.energy->EvaluatePreview(candidate);
  const auto t_evaluated = std::chrono::steady_clock::now();
  PreviewResult r;
  r.state = request.state;
  const std::vector<unsigned char> png =
      optics::EncodeArtifactPng(p.target.V, p.deformed.mesh.F, p.physical, optics::Camera(p.camera), p.artifacts);
  r.png.assign(png.begin(), png.end());
  const auto t_png = std::chrono::steady_clock::now();
  // Every face may be torn off at an extreme state: then there is no deformed
  // mesh to show (PLY needs faces), and the numbers and image still are.
  if (p.deformed.mesh.NumFaces() > 0)
    r.deformed_mesh = std::make_shared<const std::string>(mesh::EncodeBinaryPly(p.deformed.mesh, "the deformed sculpture"));
  // The target and the optics move only with their placements: reuse their buffers otherwise.
  const bool same_energy = last_energy_ == request.energy.get();
  if (!same_energy || !last_target_ || !(last_state_.sculpture == request.state.sculpture))
    last_target_ = std::make_shared<const std::string>(mesh::EncodeBinaryPly(p.target, "the target sculpture"));
  if (!same_energy || !last_optics_ || !(last_state_.optics == request.state.optics)) {
    auto optic_meshes = std::make_shared<std::vector<std::string>>();
    for (const optics::OpticalElement& e : optics::BuildOpticalElements(candidate))
      optic_meshes->push_back(mesh::EncodeBinaryPly(e.mesh, "optic '" + e.name + "'"));
    last_optics_ = optic_meshes;
  }
  // The flags change only with the traces from both eyes, which the energy caches.
  if (p.stereo != last_stereo_) {
    last_stereo_ = p.stereo;
    last_stereo_flags_ = p.stereo ? std::make_shared<const std::string>(StereoFlags(*p.stereo)) : nullptr;
    ++stereo_flags_version_;
  }
  r.stereo_flags = last_stereo_flags_;
  const auto t_meshes = std::chrono::steady_clock::now();
  last_energy_ = request.energy.get();
  last_state_ = request.state;
  r.target_mesh = last_target_;
  r.optic_meshes = last_optics_;

  const optics::Evaluation& e = p.evaluation;
  std::string why;
  const double violation = optics::ConstraintViolation(e, ConstraintsOf(candidate), &why);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double delta_used = request.state.delta ? *request.state.delta : (e.diagonal > 0 ? e.d_min / e.diagonal : 0.0);
  r.summary_json = json{{"state", json::parse(EditorStateToJson(request.state))},
                        {"R", e.R},
                        {"O", e.O},
                        {"P", e.P},
                        {"D", e.D},
                        {"E", e.E},
                        {"mapped", e.mapped},
                        {"total", e.total},
                        {"intended_pixels", e.intended_pixels},
                        {"box", BoxJson(e.box)},
                        {"stereo", StereoJson(p, stereo_flags_version_)},
                        {"delta_used", delta_used},
                        {"d_min_mm", e.d_min},
                        {"diagonal_mm", e.diagonal},
                        {"vertices", p.deformed.mesh.NumVertices()},
                        {"faces", p.deformed.mesh.NumFaces()},
                        {"torn_faces", p.deformed.torn_faces},
                        {"optics", OpticsJson(request.base, layout_, predicted_dome_)},
                        {"constraints_ok", violation == 0.0},
                        {"constraint", why},
                        {"seconds", r.seconds},
                        {"timing_s",
                         {{"evaluate", Seconds(t0, t_evaluated)}, {"png", Seconds(t_evaluated, t_png)}, {"meshes", Seconds(t_png, t_meshes)}}}}
                       .dump();
  return r;
}

std::string EditorSession::Preview(const std::string& json_body) {
  UseMeshesMadeSince();
  Request request;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const EditorState merged = MergeEditorState(state_, json_body);
    try {
      ApplyEditorState(base_, merged);
    } catch (const RequestError&) {
      throw;
    } catch (const Error& e) {
      throw RequestError(400, e.what());
    }
    state_ = merged;
    request = {merged, base_, energy_};
  }
  const long ticket = queue_.Submit(std::move(request));
  const auto done = queue_.WaitFor(ticket);
  if (done.error) {
    try {
      std::rethrow_exception(done.error);
    } catch (const Error& e) {
      throw RequestError(422, std::string("this state cannot be previewed: ") + e.what());
    }
  }
  if (!done.result) throw RequestError(503, "the studio is shutting down");
  return "{\"version\":" + std::to_string(done.ticket) + ",\"requested\":" + std::to_string(ticket) + "," +
         done.result->summary_json.substr(1);
}

std::shared_ptr<const PreviewResult> EditorSession::LatestPreview() const {
  const auto done = queue_.Latest();
  if (!done.result)
    throw RequestError(404, done.error ? "the latest state could not be previewed; change it and try again"
                                       : "no preview yet: POST /api/pieces/" + name_ + "/preview first");
  return done.result;
}

std::string EditorSession::Save() {
  std::lock_guard<std::mutex> files(file_mutex_);
  optics::Installation inst;
  EditorState state;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    inst = ApplyEditorState(base_, state_);
    state = state_;
  }
  const std::string text = InstallationToJson(inst, layout_.root());
  // Never write a file the next run could not read.
  optics::ParseInstallation(text, layout_.installation());
  WriteTextAtomically(layout_.installation(), text);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    saved_state_ = state;
    base_changed_ = false;  // uploads wait for file_mutex_, so the saved base is the current one
  }
  return json{{"saved", layout_.installation().string()}, {"state", json::parse(EditorStateToJson(state))}}.dump();
}

void EditorSession::StartOptimize(const std::string& json_body) {
  const json body = OptionalBody(json_body);
  optics::OptimizeOptions o;
  o.budget = IntOption(body, "budget", 0, 0, 100000);
  o.seed = IntOption(body, "seed", -1, -1, 1 << 30);
  o.quiet = true;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!(state_ == saved_state_) || base_changed_)
      throw RequestError(409, "the piece has unsaved changes: Save first (Optimise starts from PIECE/installation.json)");
  }
  const piece::PieceLayout layout = layout_;
  optimize_.Start([layout, o](const BackgroundJob::Progress& progress, const BackgroundJob::Cancelled& cancelled) {
    optics::OptimizeOptions options = o;
    options.progress = progress;
    options.cancelled = cancelled;
    return optics::RunOptimize(layout.installation(), layout.optimize(), options).json;
  });
}

std::string EditorSession::ApplyOptimized() {
  const std::filesystem::path file = layout_.optimize() / "installation.json";
  if (!std::filesystem::is_regular_file(file)) throw RequestError(404, "no optimised installation yet: run Optimise first");
  if (optimize_.running()) throw RequestError(409, "Optimise is still running: wait for it or cancel it");
  const EditorState optimised = EditorStateFromInstallation(optics::LoadInstallation(file));
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (optimised.optics.size() != state_.optics.size())
      throw RequestError(409, file.string() + " has a different number of optics than the piece");
    state_ = optimised;
  }
  return StateJson();
}

void EditorSession::StartExport(const std::string& json_body) {
  const json body = OptionalBody(json_body);
  fab::FabOptions f;
  if (body.contains("wall_mm")) {
    if (!body["wall_mm"].is_number()) throw RequestError(400, "wall_mm: expected a number, got " + body["wall_mm"].dump());
    const double wall = body["wall_mm"].get<double>();
    if (!(wall >= 0 && wall <= 100)) throw RequestError(400, "wall_mm = " + Str(wall) + ": must be in [0, 100]");
    f.hollow = wall > 0;
    if (wall > 0) f.hollow_options.wall_mm = wall;
  }
  if (body.contains("images")) f.images = body["images"].is_boolean() && body["images"].get<bool>();
  f.Check();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!(state_ == saved_state_) || base_changed_)
      throw RequestError(409, "the piece has unsaved changes: Save first (Export fabricates the saved piece)");
  }
  if (optimize_.running()) throw RequestError(409, "Optimise is running: wait for it to finish, then Export");
  const piece::PieceLayout layout = layout_;
  export_.Start([layout, f](const BackgroundJob::Progress& progress, const BackgroundJob::Cancelled&) {
    namespace fs = std::filesystem;
    const auto saved = fs::last_write_time(layout.installation());
    const fs::path optimised = layout.optimize() / "sculpture.ply", sculpted = layout.sculpt() / "sculpture.ply";
    fs::path input = optimised;
    if (!fs::exists(optimised) || fs::last_write_time(optimised) < saved) {
      input = sculpted;
      if (!fs::exists(sculpted) || fs::last_write_time(sculpted) < saved) {
        progress("sculpt: deforming the saved installation into " + layout.sculpt().string());
        optics::SculptOptions so;
        so.quiet = true;
        optics::RunSculpt(layout.installation(), layout.sculpt(), so);
      }
    }
    progress("fab: " + input.string() + " -> " + layout.fab().string());
    return fab::RunFab(input, layout.fab(), f, [&](const std::string& line) { progress("fab: " + line); }).report_json;
  });
}

std::string EditorSession::UploadSculpture(const std::string& file_name, const std::string& bytes) {
  CheckFileName(file_name);
  std::string ext = std::filesystem::path(file_name).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext != ".ply" && ext != ".obj" && ext != ".stl")
    throw RequestError(400, "file name '" + file_name + "': a sculpture must be .ply, .obj or .stl");
  if (bytes.empty()) throw RequestError(400, "the uploaded file '" + file_name + "' is empty");
  std::lock_guard<std::mutex> files(file_mutex_);
  const std::filesystem::path dir = layout_.root() / "meshes";
  const std::filesystem::path target = dir / file_name;
  if (std::filesystem::exists(target))
    throw RequestError(409, "meshes/" + file_name + " already exists in the piece; upload under another name");
  std::filesystem::create_directories(dir);
  // Hidden until checked; the extension stays last so the loader knows the format.
  const std::filesystem::path staged = dir / (".upload-" + file_name);
  optics::Installation candidate;
  std::shared_ptr<const optics::ArtifactEnergy> energy;
  try {
    {
      std::ofstream out(staged, std::ios::binary | std::ios::trunc);
      out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
      out.close();
      if (!out) throw Error("cannot write " + staged.string());
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      candidate = base_;
    }
    candidate.sculpture.mesh = staged;
    candidate.sculpture.torus_knot.reset();
    energy = std::make_shared<const optics::ArtifactEnergy>(candidate, options_.preview_size, options_.preview_size);
    std::filesystem::rename(staged, target);
  } catch (const std::exception& e) {
    std::error_code ignored;
    std::filesystem::remove(staged, ignored);
    throw RequestError(400, "uploaded sculpture '" + file_name + "' refused: " + e.what());
  }
  candidate.sculpture.mesh = target;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    base_ = candidate;
    energy_ = energy;
    base_changed_ = true;
  }
  return StateJson();
}

}  // namespace anamorph::studio
