#include "anamorph/studio/studio_server.h"

#include <atomic>
#include <chrono>
#include <map>
#include <random>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "anamorph/mesh/byte_reader.h"
#include "anamorph/mesh/error.h"
#include "anamorph/studio/access.h"
#include "anamorph/studio/editor_session.h"
#include "anamorph/studio/fringe_frames.h"
#include "anamorph/studio/press_dashboard.h"
#include "anamorph/studio/request_error.h"
// Last: <resolv.h>, which httplib.h includes, defines a macro `_res` that Eigen uses as a name.
#include <httplib.h>

#ifndef ANAMORPH_STUDIO_WEB_DIR
#define ANAMORPH_STUDIO_WEB_DIR ""
#endif

namespace anamorph::studio {
namespace {

using nlohmann::json;

constexpr int kMaxEventStreams = 8;  // leaves request threads free for the stop button

struct Piece {
  std::unique_ptr<EditorSession> editor;
  std::unique_ptr<PressDashboard> press;
  std::unique_ptr<FringeFrames> fringes;
};

void SendJson(httplib::Response& res, const std::string& body, int status = 200) {
  res.status = status;
  res.set_header("Cache-Control", "no-store");
  res.set_content(body, "application/json");
}

void SendError(httplib::Response& res, int status, const std::string& message) {
  SendJson(res, json{{"error", message}, {"status", status}}.dump(), status);
}

}  // namespace

bool IsLoopbackAddress(const std::string& address) {
  return address == "localhost" || address == "::1" || address.rfind("127.", 0) == 0;
}

std::string RandomToken() {
  std::random_device device;
  std::ostringstream out;
  for (int i = 0; i < 4; ++i) {
    char part[9];
    std::snprintf(part, sizeof(part), "%08x", static_cast<unsigned>(device()));
    out << part;
  }
  return out.str();
}

void StudioOptions::Check() const {
  if (port < 0 || port > 65535) throw Error("--port " + std::to_string(port) + ": must be in 0..65535 (0 picks a free port)");
  if (bind.empty()) throw Error("--bind: give an address, e.g. 127.0.0.1");
  if (!IsLoopbackAddress(bind) && !allow_remote)
    throw Error("--bind " + bind +
                " is not a loopback address: anyone who can reach it could edit the piece and run the press. "
                "Add --allow-remote to mean it (every request then needs the printed token)");
  if (!token.empty() && token.size() < 16) throw Error("--token: use at least 16 characters");
  if (max_upload_bytes <= 0) throw Error("--max-upload-mb: must be > 0");
  if (!(press_time_scale > 0 && press_time_scale <= 100)) throw Error("--press-time-scale " + Str(press_time_scale) + ": must be in (0, 100]");
  if (!(press_watchdog_ms >= 10 && press_watchdog_ms <= 60000))
    throw Error("--press-watchdog-ms " + Str(press_watchdog_ms) + ": must be in [10, 60000]");
  if (threads < 4 || threads > 256) throw Error("--http-threads " + std::to_string(threads) + ": must be in 4..256");
  SessionOptions{preview_size}.Check();
}

struct StudioServer::Impl {
  StudioOptions options;
  std::filesystem::path web_dir;
  std::string token;
  std::vector<std::string> order;
  std::map<std::string, Piece> pieces;
  httplib::Server server;
  std::thread thread;
  int port = 0;
  std::atomic<bool> stopping{false};
  std::atomic<int> streams{0};

  Piece& Find(const std::string& name) {
    const auto found = pieces.find(name);
    if (found == pieces.end()) {
      std::string list;
      for (const std::string& n : order) list += (list.empty() ? "" : ", ") + n;
      throw RequestError(404, "no piece named '" + name + "' (this studio serves: " + list + ")");
    }
    return found->second;
  }

  // Every handler: errors become {"error": message} with their status.
  using Body = std::function<void(const httplib::Request&, httplib::Response&)>;
  httplib::Server::Handler Guard(Body body) {
    return [body = std::move(body)](const httplib::Request& req, httplib::Response& res) {
      try {
        body(req, res);
      } catch (const RequestError& e) {
        SendError(res, e.status(), e.what());
      } catch (const Error& e) {
        SendError(res, 400, e.what());
      } catch (const std::exception& e) {
        SendError(res, 500, std::string("internal error: ") + e.what());
      }
    };
  }

  // The pages have URLs of their own (editor.js reads the piece from /piece/NAME/),
  // so their routes send them; the rest of the web folder is the /static/ mount.
  void SendPage(httplib::Response& res, const std::string& file) {
    std::string html;
    try {
      html = ReadFileBytes(web_dir / file, "the studio's page " + (web_dir / file).string());
    } catch (const Error& e) {
      throw RequestError(500, e.what());  // the build's web folder changed under the studio
    }
    res.set_header("Cache-Control", "no-cache");
    res.set_content(html, "text/html; charset=utf-8");
  }

  void Mount(const std::string& at, const std::filesystem::path& dir, const std::string& cache_control) {
    if (!server.set_mount_point(at, dir.string(), {{"Cache-Control", cache_control}}))
      throw Error("studio: cannot serve " + dir.string() + " at " + at + ": it is not a folder");
  }

  void Mounts();
  void Routes();
  void EditorRoutes();
  void PressRoutes();
  void FringeRoutes();
};

// Files are served by cpp-httplib: it refuses paths that climb out of the
// folder ("..", also percent-encoded), names the content type from the
// extension, and runs the pre-routing access check (Routes) first.
void StudioServer::Impl::Mounts() {
  // Extensions httplib's own table lacks (it has html, js, css, json, png, svg, csv, txt...).
  for (const char* mesh_file : {"ply", "stl", "obj", "3mf"})
    server.set_file_extension_and_mimetype_mapping(mesh_file, "application/octet-stream");
  Mount("/static/", web_dir, "no-cache");  // revalidated: a rebuilt page is seen at once
  for (const std::string& name : order)
    Mount("/api/pieces/" + name + "/files/", pieces.at(name).editor->layout().root(), "no-store");
}

void StudioServer::Impl::Routes() {
  server.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
    AccessRequest a{req.method, req.path, req.get_header_value("Host"), req.get_header_value("Origin"),
                    req.get_header_value("Content-Type"), req.get_header_value("X-Studio-Token")};
    if (a.token.empty()) a.token = req.get_param_value("token");
    const AccessResult r = CheckAccess({IsLoopbackAddress(options.bind), port, options.bind, token}, a);
    if (r.status == 0) return httplib::Server::HandlerResponse::Unhandled;
    SendError(res, r.status, r.message);
    return httplib::Server::HandlerResponse::Handled;
  });
  // Refusals made by the library itself (413 oversized body, 404 no route) get a message too.
  server.set_error_handler([this](const httplib::Request& req, httplib::Response& res) {
    if (!res.body.empty()) return;
    if (res.status == 413)
      SendError(res, 413, "the request body is larger than the studio accepts (" +
                              std::to_string(options.max_upload_bytes >> 20) + " MiB; see --max-upload-mb)");
    else if (res.status == 404)
      SendError(res, 404, "no such file, page or API: " + req.method + " " + req.path);
    else
      SendError(res, res.status, "request refused (" + std::to_string(res.status) + ")");
  });

  server.Get("/", Guard([this](const httplib::Request& req, httplib::Response& res) {
    // The token travels on to the page, which sends it with every request.
    const std::string query = req.has_param("token") ? "?token=" + req.get_param_value("token") : "";
    if (order.size() == 1) return res.set_redirect("/piece/" + order.front() + "/" + query);
    SendPage(res, "index.html");
  }));
  server.Get(R"(/piece/([^/]+))", Guard([](const httplib::Request& req, httplib::Response& res) {
    res.set_redirect("/piece/" + std::string(req.matches[1]) + "/");
  }));
  server.Get(R"(/piece/([^/]+)/)", Guard([this](const httplib::Request& req, httplib::Response& res) {
    Find(req.matches[1]);
    SendPage(res, "editor.html");
  }));
  server.Get(R"(/piece/([^/]+)/press)", Guard([this](const httplib::Request& req, httplib::Response& res) {
    Find(req.matches[1]);
    SendPage(res, "press.html");
  }));
  server.Get(R"(/piece/([^/]+)/fringes)", Guard([this](const httplib::Request& req, httplib::Response& res) {
    Find(req.matches[1]);
    SendPage(res, "fringes.html");
  }));
  server.Get("/api/pieces", Guard([this](const httplib::Request&, httplib::Response& res) {
    SendJson(res, json{{"pieces", order}}.dump());
  }));
  EditorRoutes();
  PressRoutes();
  FringeRoutes();
}

void StudioServer::Impl::EditorRoutes() {
  const std::string p = R"(/api/pieces/([^/]+))";
  server.Get(p + "/state", Guard([this](const httplib::Request& req, httplib::Response& res) {
    SendJson(res, Find(req.matches[1]).editor->StateJson());
  }));
  server.Post(p + "/preview", Guard([this](const httplib::Request& req, httplib::Response& res) {
    SendJson(res, Find(req.matches[1]).editor->Preview(req.body));
  }));
  server.Get(p + "/preview.png", Guard([this](const httplib::Request& req, httplib::Response& res) {
    const auto latest = Find(req.matches[1]).editor->LatestPreview();
    res.set_header("Cache-Control", "no-store");
    res.set_content(latest->png, "image/png");
  }));
  server.Get(p + R"(/mesh/(target|deformed|optic-(\d+)))", Guard([this](const httplib::Request& req, httplib::Response& res) {
    const auto latest = Find(req.matches[1]).editor->LatestPreview();
    const std::string which = req.matches[2];
    const std::string* blob = nullptr;
    if (which == "target") blob = latest->target_mesh.get();
    else if (which == "deformed") {
      blob = latest->deformed_mesh.get();
      if (!blob) throw RequestError(404, "the deformed sculpture has no faces left at this state (every face was torn off)");
    } else {
      const size_t k = std::stoul(req.matches[3]);
      if (k >= latest->optic_meshes->size()) throw RequestError(404, "no optic " + std::to_string(k) + " in this piece");
      blob = &(*latest->optic_meshes)[k];
    }
    res.set_header("Cache-Control", "no-store");
    res.set_content(*blob, "application/octet-stream");  // binary PLY
  }));
  // Per target vertex, one byte (StereoFlags): the page colours the target's points by it.
  server.Get(p + "/stereo", Guard([this](const httplib::Request& req, httplib::Response& res) {
    const auto latest = Find(req.matches[1]).editor->LatestPreview();
    if (!latest->stereo_flags) throw RequestError(404, "no placement for both eyes at this state (see the summary's stereo.unavailable)");
    res.set_header("Cache-Control", "no-store");
    res.set_content(*latest->stereo_flags, "application/octet-stream");
  }));
  server.Post(p + "/save", Guard([this](const httplib::Request& req, httplib::Response& res) {
    SendJson(res, Find(req.matches[1]).editor->Save());
  }));
  server.Post(p + "/optimize", Guard([this](const httplib::Request& req, httplib::Response& res) {
    EditorSession& e = *Find(req.matches[1]).editor;
    e.StartOptimize(req.body);
    SendJson(res, e.OptimizeStatus(), 202);
  }));
  server.Delete(p + "/optimize", Guard([this](const httplib::Request& req, httplib::Response& res) {
    EditorSession& e = *Find(req.matches[1]).editor;
    e.CancelOptimize();
    SendJson(res, e.OptimizeStatus());
  }));
  server.Get(p + "/optimize", Guard([this](const httplib::Request& req, httplib::Response& res) {
    SendJson(res, Find(req.matches[1]).editor->OptimizeStatus());
  }));
  server.Post(p + "/optimize/apply", Guard([this](const httplib::Request& req, httplib::Response& res) {
    SendJson(res, Find(req.matches[1]).editor->ApplyOptimized());
  }));
  server.Post(p + "/export", Guard([this](const httplib::Request& req, httplib::Response& res) {
    EditorSession& e = *Find(req.matches[1]).editor;
    e.StartExport(req.body);
    SendJson(res, e.ExportStatus(), 202);
  }));
  server.Get(p + "/export", Guard([this](const httplib::Request& req, httplib::Response& res) {
    SendJson(res, Find(req.matches[1]).editor->ExportStatus());
  }));
  server.Put(p + R"(/sculpture/(.+))", Guard([this](const httplib::Request& req, httplib::Response& res) {
    EditorSession& e = *Find(req.matches[1]).editor;
    if (static_cast<long>(req.body.size()) > options.max_upload_bytes) throw RequestError(413, "upload too large");
    SendJson(res, e.UploadSculpture(req.matches[2], req.body));
  }));
}

void StudioServer::Impl::PressRoutes() {
  const std::string p = R"(/api/pieces/([^/]+)/press)";
  server.Get(p, Guard([this](const httplib::Request& req, httplib::Response& res) {
    SendJson(res, Find(req.matches[1]).press->StatusJson());
  }));
  server.Post(p + "/start", Guard([this](const httplib::Request& req, httplib::Response& res) {
    PressDashboard& d = *Find(req.matches[1]).press;
    d.Start(req.body);
    SendJson(res, d.StatusJson(), 202);
  }));
  // The stop needs nothing but this request: no lock shared with the
  // editor, and a plain form post works too (the page's fallback without script).
  server.Post(p + "/stop", Guard([this](const httplib::Request& req, httplib::Response& res) {
    PressDashboard& d = *Find(req.matches[1]).press;
    d.Stop();
    if (req.get_header_value("Content-Type").rfind("application/x-www-form-urlencoded", 0) == 0)
      return res.set_redirect("/piece/" + std::string(req.matches[1]) + "/press?stopped=1", 303);
    SendJson(res, d.StatusJson());
  }));
  server.Get(p + "/events", Guard([this](const httplib::Request& req, httplib::Response& res) {
    PressDashboard* d = Find(req.matches[1]).press.get();
    if (streams.fetch_add(1) >= kMaxEventStreams) {
      streams.fetch_sub(1);
      throw RequestError(503, "too many live dashboards open; close one (the stop button still works)");
    }
    struct Cursor {
      int run = -1;
      size_t from = 0;
    };
    auto cursor = std::make_shared<Cursor>();
    res.set_header("Cache-Control", "no-store");
    res.set_chunked_content_provider(
        "text/event-stream",
        [this, d, cursor](size_t, httplib::DataSink& sink) {
          if (stopping) {
            sink.done();
            return true;
          }
          const std::string rows = d->SamplesJson(cursor->run, cursor->from, 250);
          const std::string event = "event: samples\ndata: {\"run\":" + std::to_string(cursor->run) + ",\"rows\":" + rows +
                                    "}\n\nevent: status\ndata: " + d->StatusJson() + "\n\n";
          return sink.write(event.data(), event.size());
        },
        [this](bool) { streams.fetch_sub(1); });
  }));
}

// The deflectometry frames of PIECE/rig/rig.json for the full-screen fringe page.
void StudioServer::Impl::FringeRoutes() {
  const std::string p = R"(/api/pieces/([^/]+)/fringes)";
  server.Get(p, Guard([this](const httplib::Request& req, httplib::Response& res) {
    SendJson(res, Find(req.matches[1]).fringes->ListJson());
  }));
  server.Get(p + R"(/([^/]+)/([^/]+))", Guard([this](const httplib::Request& req, httplib::Response& res) {
    FringeFrames& fringes = *Find(req.matches[1]).fringes;
    const std::string file = req.matches[3];
    const std::string suffix = ".png";
    if (file.size() <= suffix.size() || file.compare(file.size() - suffix.size(), suffix.size(), suffix) != 0)
      throw RequestError(404, "frame '" + file + "': ask for the frame's name with .png, e.g. .../fringes/measure/white.png");
    const auto png = fringes.Png(req.matches[2], file.substr(0, file.size() - suffix.size()));
    res.set_header("Cache-Control", "no-store");  // rig.json may change; the page keeps the frames it needs
    res.set_content(*png, "image/png");
  }));
}

StudioServer::StudioServer(const std::vector<std::filesystem::path>& pieces, const StudioOptions& options)
    : impl_(std::make_unique<Impl>()) {
  options.Check();
  if (pieces.empty()) throw Error("studio: give at least one piece folder");
  Impl& m = *impl_;
  m.options = options;
  m.web_dir = options.web_dir.empty() ? std::filesystem::path(ANAMORPH_STUDIO_WEB_DIR) : options.web_dir;
  for (const char* file : {"editor.html", "press.html", "fringes.html", "index.html", "vendor/three.module.js", "vendor/chart.umd.min.js"})
    if (!std::filesystem::is_regular_file(m.web_dir / file))
      throw Error("the studio's web files are missing (" + (m.web_dir / file).string() +
                  "): build the studio_web target, which runs npm ci, or pass --web DIR");
  m.token = options.allow_remote ? (options.token.empty() ? RandomToken() : options.token) : "";
  for (const std::filesystem::path& folder : pieces) {
    Piece piece;
    piece.editor = std::make_unique<EditorSession>(folder, SessionOptions{options.preview_size});
    const std::string name = piece.editor->name();
    if (m.pieces.count(name)) throw Error("two pieces are named '" + name + "': their folders need different names");
    piece.press = std::make_unique<PressDashboard>(piece.editor->layout(),
                                                   PressDashboardOptions{options.press_simulator, options.press_time_scale, options.press_watchdog_ms});
    piece.fringes = std::make_unique<FringeFrames>(piece.editor->layout());
    m.order.push_back(name);
    m.pieces.emplace(name, std::move(piece));
  }
  const int threads = options.threads;
  m.server.new_task_queue = [threads] { return new httplib::ThreadPool(threads); };
  m.server.set_payload_max_length(static_cast<size_t>(options.max_upload_bytes));
  m.Mounts();
  m.Routes();
}

StudioServer::~StudioServer() { Stop(); }

void StudioServer::Start() {
  Impl& m = *impl_;
  if (m.options.port == 0) m.port = m.server.bind_to_any_port(m.options.bind);
  else m.port = m.server.bind_to_port(m.options.bind, m.options.port) ? m.options.port : -1;
  if (m.port <= 0)
    throw Error("cannot listen on " + m.options.bind + ":" + std::to_string(m.options.port) +
                " (in use, or not an address of this machine); try --port 0 for a free port");
  m.thread = std::thread([&m] { m.server.listen_after_bind(); });
  // Until the loop runs, the library's stop() would not end it: wait for it (bounded).
  for (int i = 0; i < 500 && !m.server.is_running(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
}

void StudioServer::Stop() {
  Impl& m = *impl_;
  if (m.stopping.exchange(true)) return;
  for (auto& [name, piece] : m.pieces) piece.press->Stop();  // a running press vents
  m.server.stop();
  if (m.thread.joinable()) m.thread.join();
  for (auto& [name, piece] : m.pieces) piece.press->Wait();
}

int StudioServer::port() const { return impl_->port; }

std::string StudioServer::url() const {
  const std::string host = impl_->options.bind == "::1" ? "[::1]" : impl_->options.bind;
  std::string u = "http://" + host + ":" + std::to_string(impl_->port) + "/";
  if (!impl_->token.empty()) u += "?token=" + impl_->token;
  return u;
}

const std::string& StudioServer::token() const { return impl_->token; }

std::vector<std::string> StudioServer::piece_names() const { return impl_->order; }

}  // namespace anamorph::studio
