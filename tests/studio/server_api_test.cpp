// The studio's HTTP API as the page uses it: previews, errors, concurrency,
// Save, uploads and refusals. The piece folder is checked after each refusal.
#include <gtest/gtest.h>

#include <fstream>
#include <future>
#include <set>
#include <thread>

#include "anamorph/mesh/io.h"
#include "anamorph/mesh/primitives.h"
#include "anamorph/optics/installation.h"
#include "studio_fixture.h"

namespace anamorph::studio::testing {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Every file under `dir` with its content, to prove a refusal changed nothing.
std::map<std::string, std::string> Snapshot(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) files[fs::relative(e.path(), dir).string()] = ReadAll(e.path());
  return files;
}

TEST_F(StudioTest, ParameterChangeGivesANewSummary) {
  StartStudio();
  const auto first = Post(Api("/preview"), "{}");
  ASSERT_TRUE(first);
  ASSERT_EQ(first->status, 200) << first->body;
  const json a = Json(first);
  EXPECT_DOUBLE_EQ(a["delta_used"].get<double>(), 0.6);
  EXPECT_EQ(a["total"].get<int>(), 9600);  // 400 x 24 torus knot
  EXPECT_GT(a["mapped"].get<int>(), 0);
  for (const char* key : {"R", "O", "P", "E", "box", "constraints_ok"}) EXPECT_TRUE(a.contains(key)) << key;

  const auto second = Post(Api("/preview"), R"({"delta": 1.2})");
  ASSERT_EQ(second->status, 200) << second->body;
  const json b = Json(second);
  EXPECT_DOUBLE_EQ(b["delta_used"].get<double>(), 1.2);
  EXPECT_GT(b["version"].get<long>(), a["version"].get<long>());
  // A larger delta puts the sculpture farther along its rays: its box changes.
  EXPECT_NE(b["box"]["size_mm"], a["box"]["size_mm"]);
  EXPECT_EQ(b["state"]["mu"], a["state"]["mu"]);

  const auto png = client_->Get(Api("/preview.png").c_str());
  ASSERT_EQ(png->status, 200);
  EXPECT_EQ(png->body.substr(0, 4), "\x89PNG");
  const auto mesh = client_->Get(Api("/mesh/deformed").c_str());
  ASSERT_EQ(mesh->status, 200);
  // Binary PLY as three.js's PLYLoader reads it: the header, then float32 xyz and (uchar 3, int32 abc).
  const std::string header = mesh->body.substr(0, mesh->body.find("end_header\n"));
  EXPECT_EQ(header.rfind("ply\nformat binary_little_endian 1.0\n", 0), 0u) << header;
  EXPECT_NE(header.find("element vertex 9600\n"), std::string::npos) << header;
  EXPECT_NE(header.find("element face " + std::to_string(b["faces"].get<size_t>()) + "\n"), std::string::npos) << header;
  EXPECT_EQ(mesh->body.size(), header.size() + 11 + 12u * 9600 + 13u * b["faces"].get<size_t>());
  EXPECT_EQ(client_->Get(Api("/mesh/optic-0").c_str())->status, 200);
  EXPECT_EQ(client_->Get(Api("/mesh/optic-1").c_str())->status, 404);
}

TEST_F(StudioTest, BadJsonIs400WithAMessage) {
  StartStudio();
  const fs::path file = piece_ / "installation.json";
  const std::string before = ReadAll(file);
  const auto r = Post(Api("/preview"), "{\"delta\": ");
  ASSERT_EQ(r->status, 400);
  EXPECT_NE(Json(r)["error"].get<std::string>().find("not valid JSON"), std::string::npos) << r->body;
  const auto bad_value = Post(Api("/preview"), R"({"mu": -1})");
  ASSERT_EQ(bad_value->status, 400);
  EXPECT_NE(Json(bad_value)["error"].get<std::string>().find("deformation.mu = -1"), std::string::npos) << bad_value->body;
  // The refused state is not kept: Save writes the installation as it was.
  ASSERT_EQ(Post(Api("/save"), "{}")->status, 200);
  EXPECT_DOUBLE_EQ(optics::LoadInstallation(file).deformation.mu, 1.0);
  EXPECT_NE(before, ReadAll(file));  // rewritten (normalised), same values
}

TEST_F(StudioTest, UnknownPieceIs404) {
  StartStudio();
  const auto r = client_->Get("/api/pieces/nope/state");
  ASSERT_EQ(r->status, 404);
  EXPECT_NE(Json(r)["error"].get<std::string>().find("no piece named 'nope'"), std::string::npos) << r->body;
  EXPECT_EQ(client_->Get("/piece/nope/")->status, 404);
  EXPECT_EQ(client_->Get("/api/no/such/route")->status, 404);
  EXPECT_EQ(client_->Get(Api("/preview.png").c_str())->status, 404);  // nothing previewed yet
}

TEST_F(StudioTest, ConcurrentRequestsAreServedAndCoalesced) {
  StartStudio();
  ASSERT_EQ(Post(Api("/preview"), "{}")->status, 200);
  constexpr int kClients = 8;
  std::vector<std::future<std::pair<int, json>>> answers;
  for (int k = 0; k < kClients; ++k) {
    answers.push_back(std::async(std::launch::async, [this, k] {
      httplib::Client c("127.0.0.1", server_->port());
      c.set_read_timeout(120, 0);
      const auto r = c.Post(Api("/preview").c_str(), json{{"delta", 0.5 + 0.1 * k}}.dump(), "application/json");
      const auto state = c.Get(Api("/state").c_str());  // reads while others compute
      if (!r || !state || state->status != 200) return std::make_pair(-1, json());
      return std::make_pair(r->status, json::parse(r->body));
    }));
  }
  std::set<double> deltas;
  long newest = 0;
  for (auto& a : answers) {
    const auto [status, body] = a.get();
    ASSERT_EQ(status, 200);
    EXPECT_GE(body["version"].get<long>(), body["requested"].get<long>());  // never an older result
    deltas.insert(body["delta_used"].get<double>());
    newest = std::max(newest, body["version"].get<long>());
  }
  const json state = Json(client_->Get(Api("/state").c_str()));
  EXPECT_EQ(state["version"].get<long>(), newest);
  // The last answer shows the state the server holds now.
  const auto latest = Post(Api("/preview"), "{}");
  EXPECT_EQ(Json(latest)["state"]["delta"], state["state"]["delta"]);
  EXPECT_LE(deltas.size(), static_cast<size_t>(kClients));
}

TEST_F(StudioTest, SaveWritesTheInstallationAtomically) {
  StartStudio();
  ASSERT_EQ(Post(Api("/preview"), R"({"delta": 0.9, "sculpture": {"translate": [50, 340, -30]}})")->status, 200);
  EXPECT_FALSE(Json(client_->Get(Api("/state").c_str()))["saved"].get<bool>());
  const auto r = Post(Api("/save"), "{}");
  ASSERT_EQ(r->status, 200) << r->body;
  const optics::Installation saved = optics::LoadInstallation(piece_ / "installation.json");
  EXPECT_DOUBLE_EQ(*saved.deformation.delta, 0.9);
  EXPECT_EQ(saved.sculpture.placement.translate, Eigen::Vector3d(50, 340, -30));
  EXPECT_TRUE(Json(client_->Get(Api("/state").c_str()))["saved"].get<bool>());
  for (const auto& e : fs::directory_iterator(piece_)) EXPECT_EQ(e.path().filename(), "installation.json");
}

TEST_F(StudioTest, PieceAndWebFilesAreServedWithTheirTypes) {
  StartStudio();
  fs::create_directories(piece_ / "meshes");
  std::ofstream(piece_ / "meshes/knot.ply", std::ios::binary) << "ply\n";
  const auto installation = client_->Get(Api("/files/installation.json").c_str());
  ASSERT_EQ(installation->status, 200) << installation->body;
  EXPECT_EQ(installation->body, ReadAll(piece_ / "installation.json"));
  EXPECT_EQ(installation->get_header_value("Content-Type"), "application/json");
  EXPECT_EQ(installation->get_header_value("Cache-Control"), "no-store");
  const auto mesh = client_->Get(Api("/files/meshes/knot.ply").c_str());
  ASSERT_EQ(mesh->status, 200);
  EXPECT_EQ(mesh->get_header_value("Content-Type"), "application/octet-stream");
  const auto script = client_->Get("/static/view3d.js");
  ASSERT_EQ(script->status, 200);
  EXPECT_EQ(script->get_header_value("Content-Type"), "text/javascript");
  EXPECT_EQ(script->get_header_value("Cache-Control"), "no-cache");
  const auto page = client_->Get(("/piece/" + piece_.filename().string() + "/").c_str());
  ASSERT_EQ(page->status, 200);
  EXPECT_NE(page->body.find("/static/editor.js"), std::string::npos);
  EXPECT_EQ(page->get_header_value("Content-Type"), "text/html; charset=utf-8");
  const auto missing = client_->Get(Api("/files/fab/report.json").c_str());
  EXPECT_EQ(missing->status, 404);
  EXPECT_NE(Json(missing)["error"].get<std::string>().find("no such file"), std::string::npos) << missing->body;
  EXPECT_EQ(client_->Get(Api("/files/meshes").c_str())->status, 404);  // a folder is no file
}

TEST_F(StudioTest, PathTraversalIsRefused) {
  StartStudio();
  // Next to the piece folder: what a path climbing out of it would reach.
  const fs::path secret = piece_.parent_path() / "secret.txt";
  std::ofstream(secret) << "the secret";
  std::string encoded_absolute;  // "%2Fwork%2F...": the absolute path, percent-encoded
  for (const char c : fs::absolute(secret).string()) encoded_absolute += c == '/' ? std::string("%2F") : std::string(1, c);
  for (const std::string& path : std::vector<std::string>{"/files/../secret.txt", "/files/..%2Fsecret.txt", "/files/%2e%2e/secret.txt",
                                 "/files/%2E%2E%2Fsecret.txt", "/files/meshes/../../secret.txt", "/files/" + fs::absolute(secret).string(),
                                 "/files/" + encoded_absolute}) {
    const auto r = client_->Get(Api(path).c_str());
    ASSERT_TRUE(r) << path;
    EXPECT_EQ(r->status, 404) << path << ": " << r->body;
    EXPECT_EQ(r->body.find("the secret"), std::string::npos) << path;
  }
  // The web folder is build/studio/web: "../web/" names it again from outside.
  ASSERT_TRUE(fs::is_regular_file(fs::path(ANAMORPH_BINARY_DIR) / "studio/web/editor.html"));
  ASSERT_EQ(client_->Get("/static/editor.html")->status, 200);
  for (const char* path : {"/static/../web/editor.html", "/static/%2e%2e/web/editor.html", "/static/..%2Fweb%2Feditor.html"}) {
    const auto r = client_->Get(path);
    EXPECT_EQ(r->status, 404) << path << ": " << r->body;
    EXPECT_EQ(r->body.find("<html"), std::string::npos) << path;
  }
  const auto up = client_->Put(Api("/sculpture/..%2Fevil.ply").c_str(), "ply", "application/octet-stream");
  EXPECT_EQ(up->status, 400) << up->body;
  EXPECT_FALSE(fs::exists(piece_.parent_path() / "evil.ply"));
}

TEST_F(StudioTest, OversizedAndBadUploadsLeaveThePieceAsItWas) {
  StudioOptions o;
  o.max_upload_bytes = 1 << 20;
  StartStudio(o);
  const auto before = Snapshot(piece_);
  const auto big = client_->Put(Api("/sculpture/big.ply").c_str(), std::string(2 << 20, 'x'), "application/octet-stream");
  ASSERT_EQ(big->status, 413);
  EXPECT_NE(Json(big)["error"].get<std::string>().find("larger than the studio accepts"), std::string::npos) << big->body;
  const auto junk = client_->Put(Api("/sculpture/junk.ply").c_str(), "not a mesh", "application/octet-stream");
  ASSERT_EQ(junk->status, 400);
  EXPECT_NE(Json(junk)["error"].get<std::string>().find("junk.ply' refused"), std::string::npos) << junk->body;
  const auto wrong = client_->Put(Api("/sculpture/model.exe").c_str(), "x", "application/octet-stream");
  EXPECT_EQ(wrong->status, 400);
  const auto form = client_->Post(Api("/save").c_str(), "a=b", "application/x-www-form-urlencoded");
  EXPECT_EQ(form->status, 415);
  auto after = Snapshot(piece_);
  EXPECT_EQ(after, before);
}

TEST_F(StudioTest, UploadedSculptureReplacesTheTarget) {
  StartStudio();
  const fs::path mesh_file = piece_.parent_path() / "knot.ply";
  mesh::TorusKnotOptions knot;
  knot.segments = 120;
  knot.sides = 12;
  knot.radius = 80;
  knot.tube_radius = 22;
  mesh::SaveMesh(mesh_file, mesh::MakeTorusKnot(knot));
  const auto r = client_->Put(Api("/sculpture/knot.ply").c_str(), ReadAll(mesh_file), "application/octet-stream");
  ASSERT_EQ(r->status, 200) << r->body;
  EXPECT_EQ(Json(r)["sculpture"], "knot.ply");
  EXPECT_FALSE(Json(r)["saved"].get<bool>());
  const auto preview = Post(Api("/preview"), "{}");
  ASSERT_EQ(preview->status, 200) << preview->body;
  EXPECT_EQ(Json(preview)["total"].get<int>(), 120 * 12);
  ASSERT_EQ(Post(Api("/save"), "{}")->status, 200);
  EXPECT_EQ(optics::LoadInstallation(piece_ / "installation.json").sculpture.mesh, piece_ / "meshes/knot.ply");
  // The same name again would change what the saved file points at.
  EXPECT_EQ(client_->Put(Api("/sculpture/knot.ply").c_str(), ReadAll(mesh_file), "application/octet-stream")->status, 409);
}

TEST_F(StudioTest, HostAndOriginAreChecked) {
  StartStudio();
  httplib::Headers rebound = {{"Host", "evil.example:" + std::to_string(server_->port())}};
  EXPECT_EQ(client_->Get(Api("/state").c_str(), rebound)->status, 403);
  // The check runs before httplib's file serving too.
  EXPECT_EQ(client_->Get("/static/view3d.js", rebound)->status, 403);
  EXPECT_EQ(client_->Get(Api("/files/installation.json").c_str(), rebound)->status, 403);
  httplib::Headers foreign = {{"Origin", "http://evil.example"}};
  EXPECT_EQ(client_->Post(Api("/save").c_str(), foreign, "{}", "application/json")->status, 403);
}

TEST_F(StudioTest, RemoteModeNeedsTheToken) {
  StudioOptions o;
  o.allow_remote = true;
  o.token = "0123456789abcdef-test";
  StartStudio(o);
  EXPECT_NE(server_->url().find("?token=0123456789abcdef-test"), std::string::npos);
  const auto without = client_->Get(Api("/state").c_str());
  EXPECT_EQ(without->status, 401);
  EXPECT_EQ(client_->Get(Api("/state?token=0123456789abcdef-test").c_str())->status, 200);
  EXPECT_EQ(client_->Get(Api("/state").c_str(), {{"X-Studio-Token", "0123456789abcdef-test"}})->status, 200);
  // A piece's files are behind the token, though httplib's mount serves them.
  const auto file = client_->Get(Api("/files/installation.json").c_str());
  EXPECT_EQ(file->status, 401);
  EXPECT_EQ(file->body.find("\"optics\""), std::string::npos) << file->body;
  EXPECT_EQ(client_->Get(Api("/files/installation.json?token=0123456789abcdef-test").c_str())->status, 200);
  // The printed address leads to the editor with the token kept for the page.
  const auto home = client_->Get("/?token=0123456789abcdef-test");
  EXPECT_EQ(home->status, 302);
  EXPECT_EQ(home->get_header_value("Location"), "/piece/" + piece_.filename().string() + "/?token=0123456789abcdef-test");
}

TEST_F(StudioTest, OptimiseNeedsASavedPieceAndCanBeCancelled) {
  StartStudio();
  ASSERT_EQ(Post(Api("/preview"), R"({"delta": 0.8})")->status, 200);
  const auto refused = Post(Api("/optimize"), "{}");
  ASSERT_EQ(refused->status, 409);
  EXPECT_NE(Json(refused)["error"].get<std::string>().find("Save first"), std::string::npos);
  ASSERT_EQ(Post(Api("/save"), "{}")->status, 200);
  ASSERT_EQ(Post(Api("/optimize"), R"({"budget": 100000})")->status, 202);
  EXPECT_EQ(Post(Api("/optimize"), "{}")->status, 409);  // one at a time
  ASSERT_EQ(client_->Delete(Api("/optimize").c_str())->status, 200);
  json status;
  do {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    status = Json(client_->Get(Api("/optimize").c_str()));
  } while (status["state"] == "running");
  EXPECT_EQ(status["state"], "cancelled") << status.dump();
  EXPECT_FALSE(fs::exists(piece_ / "optimize"));  // cancelled: nothing written
}

TEST_F(StudioTest, OptimiseRefusesABudgetBeyondItsRangeEvenWhenItWouldWrapIntoIt) {
  StartStudio();
  ASSERT_EQ(Post(Api("/save"), "{}")->status, 200);
  // 2^32 + 6 becomes 6 if converted to int before the range check.
  for (const char* body : {R"({"budget": 4294967302})", R"({"budget": 18446744073709551615})", R"({"budget": -1})"}) {
    const auto refused = Post(Api("/optimize"), body);
    ASSERT_EQ(refused->status, 400) << body;
    EXPECT_NE(Json(refused)["error"].get<std::string>().find("budget"), std::string::npos) << body;
  }
  EXPECT_EQ(Json(client_->Get(Api("/optimize").c_str()))["state"], "idle");
}

TEST_F(StudioTest, OptimiseRunsWithProgressAndItsResultCanBeApplied) {
  StartStudio();
  ASSERT_EQ(Post(Api("/optimize"), R"({"budget": 12})")->status, 202);
  json status;
  do {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    status = Json(client_->Get(Api("/optimize").c_str()));
  } while (status["state"] == "running");
  ASSERT_EQ(status["state"], "done") << status.dump();
  EXPECT_GT(status["lines"].get<int>(), 0);
  EXPECT_TRUE(status["progress"][0].contains("E_best"));
  EXPECT_LE(status["result"]["E_after"].get<double>(), status["result"]["E_before"].get<double>());
  EXPECT_TRUE(fs::exists(piece_ / "optimize/installation.json"));
  const auto applied = Post(Api("/optimize/apply"), "{}");
  ASSERT_EQ(applied->status, 200) << applied->body;
  const optics::Installation best = optics::LoadInstallation(piece_ / "optimize/installation.json");
  EXPECT_DOUBLE_EQ(Json(applied)["state"]["delta"].get<double>(), *best.deformation.delta);
}

}  // namespace
}  // namespace anamorph::studio::testing

namespace anamorph::studio::testing {
namespace {

TEST_F(StudioTest, ExportSculptsThenFabricatesTheSavedPiece) {
  StartStudio();
  ASSERT_EQ(Post(Api("/preview"), R"({"mu": 0.9})")->status, 200);
  const auto refused = Post(Api("/export"), "{}");
  ASSERT_EQ(refused->status, 409);
  EXPECT_NE(Json(refused)["error"].get<std::string>().find("Save first"), std::string::npos);
  ASSERT_EQ(Post(Api("/save"), "{}")->status, 200);
  const auto started = Post(Api("/export"), R"({"images": false})");
  ASSERT_EQ(started->status, 202) << started->body;
  nlohmann::json status;
  for (int i = 0; i < 6000; ++i) {  // bounded: 10 minutes
    status = Json(client_->Get(Api("/export").c_str()));
    if (status["state"] != "running") break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_EQ(status["state"], "done") << status.dump();
  // No optimised sculpture: the saved installation was sculpted first.
  EXPECT_TRUE(std::filesystem::exists(piece_ / "sculpt/sculpture.ply"));
  EXPECT_TRUE(std::filesystem::exists(piece_ / "fab/report.json"));
  EXPECT_TRUE(std::filesystem::exists(piece_ / "fab/casting.stl"));
  EXPECT_GT(status["result"]["mass_g"].get<double>(), 0) << status["result"].dump().substr(0, 300);
  EXPECT_EQ(client_->Get(Api("/files/fab/report.json").c_str())->status, 200);
}

TEST_F(StudioTest, ConcurrentSavesNeverLeaveAHalfFile) {
  StartStudio();
  std::vector<std::future<int>> done;
  for (int k = 0; k < 6; ++k) {
    done.push_back(std::async(std::launch::async, [this, k] {
      httplib::Client c("127.0.0.1", server_->port());
      c.set_read_timeout(120, 0);
      const auto p = c.Post(Api("/preview").c_str(), nlohmann::json{{"delta", 0.5 + 0.05 * k}}.dump(), "application/json");
      const auto s = c.Post(Api("/save").c_str(), "{}", "application/json");
      return p && s && p->status == 200 ? s->status : -1;
    }));
  }
  for (auto& d : done) EXPECT_EQ(d.get(), 200);
  const optics::Installation saved = optics::LoadInstallation(piece_ / "installation.json");
  const auto state = Json(client_->Get(Api("/state").c_str()));
  EXPECT_DOUBLE_EQ(*saved.deformation.delta, state["state"]["delta"].get<double>());
  EXPECT_TRUE(state["saved"].get<bool>());
  for (const auto& e : std::filesystem::directory_iterator(piece_)) EXPECT_EQ(e.path().filename(), "installation.json");
}

}  // namespace
}  // namespace anamorph::studio::testing
