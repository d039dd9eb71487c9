// The press dashboard against the simulator: samples grow, the stop vents.
#include <gtest/gtest.h>

#include <thread>

#include "anamorph/press/run_log.h"
#include "studio_fixture.h"

namespace anamorph::studio::testing {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json WaitFor(httplib::Client& c, const std::string& path, const std::function<bool(const json&)>& done) {
  json status;
  for (int i = 0; i < 1200; ++i) {  // bounded: 60 s
    status = json::parse(c.Get(path.c_str())->body);
    if (done(status)) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return status;
}

TEST_F(StudioTest, PressStopVentsAndLatchesTheRun) {
  StudioOptions o;
  o.press_simulator = true;
  StartStudio(o);
  const auto started = Post(Api("/press/start"), "{}");
  ASSERT_EQ(started->status, 202) << started->body;
  EXPECT_EQ(Post(Api("/press/start"), "{}")->status, 409);  // one run at a time
  const json running = WaitFor(*client_, Api("/press"), [](const json& s) { return s["samples"].get<int>() >= 60; });
  ASSERT_GE(running["samples"].get<int>(), 60) << running.dump();
  EXPECT_TRUE(running["running"].get<bool>());
  // The stop is an ordinary form post too (the page without script).
  const auto stop = client_->Post(Api("/press/stop").c_str(), "", "application/x-www-form-urlencoded");
  ASSERT_EQ(stop->status, 303);
  const json stopped = WaitFor(*client_, Api("/press"), [](const json& s) { return !s["running"].get<bool>(); });
  EXPECT_EQ(stopped["state"], "faulted") << stopped.dump();
  EXPECT_EQ(stopped["vent"], 1);
  ASSERT_FALSE(stopped["faults"].empty());
  EXPECT_EQ(stopped["faults"][0]["code"], "STOPPED");
  const fs::path run = piece_ / "press";
  EXPECT_EQ(json::parse(ReadAll(run / "summary.json"))["state"], "faulted");
  // The log on disk has every row the dashboard saw.
  EXPECT_GE(press::ReadRunLog(run / "run.csv").rows.size(), stopped["samples"].get<size_t>());
  // Latched: a new run needs the explicit reset.
  const auto again = Post(Api("/press/start"), "{}");
  WaitFor(*client_, Api("/press"), [](const json& s) { return !s["running"].get<bool>(); });
  const json latched = Json(client_->Get(Api("/press").c_str()));
  EXPECT_EQ(latched["job"]["state"], "failed");
  EXPECT_NE(latched["job"]["error"].get<std::string>().find("latched"), std::string::npos) << latched.dump();
}

TEST_F(StudioTest, PressEventsStreamSamples) {
  StudioOptions o;
  o.press_simulator = true;
  StartStudio(o);
  ASSERT_EQ(Post(Api("/press/start"), "{}")->status, 202);
  std::string received;
  httplib::Client c("127.0.0.1", server_->port());
  // Read the stream until it carried samples, then hang up.
  c.Get(Api("/press/events").c_str(), [&](const char* data, size_t n) {
    received.append(data, n);
    return received.find("[[") == std::string::npos || received.size() < 2000;
  });
  EXPECT_NE(received.find("event: samples"), std::string::npos);
  EXPECT_NE(received.find("event: status"), std::string::npos);
  const size_t rows = received.find("\"rows\":[[");
  ASSERT_NE(rows, std::string::npos) << received.substr(0, 400);
  ASSERT_EQ(client_->Post(Api("/press/stop").c_str(), "{}", "application/json")->status, 200);
}

}  // namespace
}  // namespace anamorph::studio::testing
