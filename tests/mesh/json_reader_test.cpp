#include "anamorph/mesh/json_reader.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace anamorph {
namespace {

using nlohmann::json;

std::string JsonReaderError(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(JsonReaderTest, ReadsTypedValuesAndKeepsDefaultsForMissingKeys) {
  const json j = json::parse(R"({"n": 3, "x": 2.5, "flag": true, "name": "dome", "v": [1, 2, 3], "list": [4, 5]})");
  JsonReader r(j, "file.json");
  int n = 0, missing = 7;
  double x = 0;
  bool flag = false;
  std::string name;
  std::vector<double> list;
  r.Get("n", n);
  r.Get("x", x);
  r.Get("flag", flag);
  r.Get("name", name);
  r.Get("list", list);
  r.Get("absent", missing);
  EXPECT_EQ(n, 3);
  EXPECT_DOUBLE_EQ(x, 2.5);
  EXPECT_TRUE(flag);
  EXPECT_EQ(name, "dome");
  EXPECT_EQ(list, (std::vector<double>{4, 5}));
  EXPECT_EQ(missing, 7);
  EXPECT_EQ(r.Vector3("v"), Eigen::Vector3d(1, 2, 3));
  EXPECT_DOUBLE_EQ(r.Number("gone", -1.0), -1.0);
  EXPECT_NO_THROW(r.Finish());
}

TEST(JsonReaderTest, NamesTheFieldItsValueAndTheRule) {
  const json j = json::parse(R"({"n": 2.5, "big": 4294967296, "neg": -1, "s": 5, "v": [1, 2], "o": {"k": 1}})");
  JsonReader r(j, "press.json.control");
  int n = 0;
  EXPECT_EQ(JsonReaderError([&] { r.Get("n", n); }), "press.json.control.n = 2.5: must be a whole number from -2147483648 to 2147483647");
  EXPECT_NE(JsonReaderError([&] { r.Get("big", n); }).find("big = 4294967296: must be a whole number"), std::string::npos);
  unsigned u = 0;
  EXPECT_NE(JsonReaderError([&] { r.Get("neg", u); }).find("neg = -1: must be a whole number from 0 to 4294967295"), std::string::npos);
  std::string s;
  EXPECT_EQ(JsonReaderError([&] { r.Get("s", s); }), "press.json.control.s = 5: must be a string");
  EXPECT_NE(JsonReaderError([&] { r.Vector3("v"); }).find("v = [1,2]: must be an array of three numbers"), std::string::npos);
  EXPECT_EQ(JsonReaderError([&] { r.Number("none"); }), "press.json.control.none is missing: it is required");
  EXPECT_EQ(JsonReaderError([&] { r.Object("o").Finish(); }), "press.json.control.o: unknown key \"k\"; known keys here: none");
}

TEST(JsonReaderTest, UnknownKeysAreErrorsThatListTheKnownOnes) {
  const json j = json::parse(R"({"rate_hz": 50, "comment": "tuned", "contol": 1})");
  JsonReader r(j, "config");
  r.Allow("comment");
  r.Integer("rate_hz", 100);
  r.Has("hold_s");
  EXPECT_EQ(JsonReaderError([&] { r.Finish(); }), "config: unknown key \"contol\"; known keys here: comment, hold_s, rate_hz");
  EXPECT_EQ(JsonReaderError([] { JsonReader(json::array(), "request"); }), "request: must be an object {...}, not array");
}

struct LoopSettings {
  double rate_hz = 50;
  int max_steps = 10;
  unsigned retries = 2;
  bool verbose = false;
  std::string mode = "stream";
  std::vector<double> periods = {1, 2};
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(LoopSettings, rate_hz, max_steps, retries, verbose, mode, periods)

TEST(JsonReaderTest, ReadJsonObjectKeepsDefaultsAndChecksKindsRangesAndKeys) {
  LoopSettings s;
  ReadJsonObject(json::parse(R"({"rate_hz": 100, "mode": "query", "comment": "bench 2"})"), "control", s);
  EXPECT_DOUBLE_EQ(s.rate_hz, 100);
  EXPECT_EQ(s.mode, "query");
  EXPECT_EQ(s.max_steps, 10);
  EXPECT_EQ(s.periods, (std::vector<double>{1, 2}));
  auto read = [](const std::string& text) {
    return JsonReaderError([&] {
      LoopSettings t;
      ReadJsonObject(json::parse(text), "control", t);
    });
  };
  EXPECT_EQ(read(R"({"max_steps": 2.5})"), "control.max_steps = 2.5: must be a whole number");
  EXPECT_EQ(read(R"({"max_steps": 4294967296})"), "control.max_steps = 4294967296: out of range for this field");
  EXPECT_EQ(read(R"({"retries": -1})"), "control.retries = -1: out of range for this field");
  EXPECT_EQ(read(R"({"rate_hz": "fast"})"), "control.rate_hz = \"fast\": must be a number");
  EXPECT_EQ(read(R"({"verbose": 1})"), "control.verbose = 1: must be true or false");
  EXPECT_EQ(read(R"({"periods": 3})"), "control.periods = 3: must be an array [...]");
  EXPECT_NE(read(R"({"periods": ["a"]})").find("control: "), std::string::npos);
  EXPECT_EQ(read(R"({"rate": 1})"),
            "control: unknown key \"rate\"; known keys here: comment, max_steps, mode, periods, rate_hz, retries, verbose");
}

}  // namespace
}  // namespace anamorph
