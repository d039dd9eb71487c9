#pragma once
// Test helper: a piece folder made from an example, a studio serving it on
// an ephemeral loopback port, and an HTTP client for it.
#include <filesystem>
#include <memory>
#include <string>

#include <httplib.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "anamorph/studio/studio_server.h"

namespace anamorph::studio::testing {

inline std::filesystem::path MakePiece(const std::string& test, const std::string& example = "occluded") {
  const auto dir = std::filesystem::path(ANAMORPH_BINARY_DIR) / "test_out" / "studio" / test / example;
  std::filesystem::remove_all(dir.parent_path());
  std::filesystem::create_directories(dir);
  std::filesystem::copy_file(std::filesystem::path(ANAMORPH_SOURCE_DIR) / "examples" / example / "installation.json",
                             dir / "installation.json");
  return dir;
}

inline std::string ReadAll(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

class StudioTest : public ::testing::Test {
 protected:
  void StartStudio(StudioOptions options = {}) {
    StartStudioOn(MakePiece(::testing::UnitTest::GetInstance()->current_test_info()->name()), options);
  }
  void StartStudioOn(const std::filesystem::path& piece, StudioOptions options = {}) {
    options.port = 0;
    piece_ = piece;
    server_ = std::make_unique<StudioServer>(std::vector<std::filesystem::path>{piece_}, options);
    server_->Start();
    client_ = std::make_unique<httplib::Client>("127.0.0.1", server_->port());
    client_->set_read_timeout(120, 0);
  }
  void TearDown() override {
    client_.reset();
    if (server_) server_->Stop();
  }
  std::string Api(const std::string& rest) const { return "/api/pieces/" + piece_.filename().string() + rest; }
  httplib::Result Post(const std::string& path, const std::string& body) {
    return client_->Post(path.c_str(), body, "application/json");
  }
  static nlohmann::json Json(const httplib::Result& r) { return nlohmann::json::parse(r->body); }

  std::filesystem::path piece_;
  std::unique_ptr<StudioServer> server_;
  std::unique_ptr<httplib::Client> client_;
};

}  // namespace anamorph::studio::testing
