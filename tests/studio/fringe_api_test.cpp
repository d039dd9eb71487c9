// The fringe page's API: the sequences of PIECE/rig/rig.json are deflect's
// own, and every served frame holds exactly the code values `anamorph
// deflect patterns` writes; a missing or bad rig, sequence or frame is a 4xx
// that names it.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <future>

#include "anamorph/deflect/patterns.h"
#include "anamorph/deflect/rig.h"
#include "anamorph/mesh/image_file.h"
#include "studio_fixture.h"

namespace anamorph::studio::testing {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// A small screen of odd size (rows and columns cannot be swapped unseen),
// periods that are not whole pixels, five steps, and other grey levels, so
// nothing matches the defaults by chance.
deflect::Rig SmallRig() {
  deflect::Rig rig;
  rig.screen.width_px = 333;
  rig.screen.height_px = 187;
  rig.screen.pitch_mm = 0.3;
  rig.fringes = {{512, 61.5, 7.25}, 5};
  rig.reference_fringes = {{400, 100, 25}, 3};
  rig.grey_levels = {0, 50, 200, 255};
  return rig;
}

std::vector<std::string> FrameNames(const std::vector<deflect::Frame>& frames) {
  std::vector<std::string> names;
  for (const deflect::Frame& f : frames) names.push_back(f.name);
  return names;
}

class FringeApiTest : public StudioTest {
 protected:
  fs::path RigFile() const { return piece_ / "rig" / "rig.json"; }
  void WriteRig(const deflect::Rig& rig) {
    fs::create_directories(RigFile().parent_path());
    deflect::SaveRig(RigFile(), rig);
  }
  std::string Error(const httplib::Result& r) { return Json(r)["error"].get<std::string>(); }
  // The served frame, decoded by the project's PNG reader.
  cv::Mat Frame(const std::string& sequence, const std::string& name) {
    const auto r = client_->Get(Api("/fringes/" + sequence + "/" + name + ".png").c_str());
    EXPECT_TRUE(r);
    if (!r) return {};
    EXPECT_EQ(r->status, 200) << r->body;
    EXPECT_EQ(r->get_header_value("Content-Type"), "image/png");
    const fs::path file = piece_.parent_path() / "served.png";
    std::ofstream(file, std::ios::binary) << r->body;
    return ReadGreyImage(file);
  }
};

TEST_F(FringeApiTest, SequencesAreDeflectsInDisplayOrder) {
  StartStudio();
  const deflect::Rig rig = SmallRig();
  WriteRig(rig);
  const auto r = client_->Get(Api("/fringes").c_str());
  ASSERT_EQ(r->status, 200) << r->body;
  const json listing = Json(r);
  EXPECT_EQ(listing["rig"], "rig/rig.json");
  EXPECT_EQ(listing["screen"]["width_px"], 333);
  EXPECT_EQ(listing["screen"]["height_px"], 187);
  ASSERT_EQ(listing["sequences"].size(), 2u);

  const json& measure = listing["sequences"][0];
  EXPECT_EQ(measure["name"], "measure");
  EXPECT_EQ(measure["photos"], "rig/measure");
  EXPECT_EQ(measure["frames"].get<std::vector<std::string>>(), FrameNames(deflect::MeasurementSequence(rig.fringes)));
  EXPECT_EQ(measure["frames"].size(), 2u + 2 * 3 * 5);  // black, white, x and y at 3 periods of 5 steps

  const json& reference = listing["sequences"][1];
  EXPECT_EQ(reference["name"], "reference");
  std::vector<std::string> expected = FrameNames(deflect::MeasurementSequence(rig.reference_fringes));
  for (const std::string& grey : FrameNames(deflect::GreySequence(rig))) expected.push_back(grey);
  EXPECT_EQ(reference["frames"].get<std::vector<std::string>>(), expected);
  EXPECT_EQ(reference["frames"].back(), "grey_255");
  EXPECT_NE(reference["note"].get<std::string>().find("markers.png"), std::string::npos);
}

TEST_F(FringeApiTest, EveryFrameHoldsTheCodeValuesDeflectWrites) {
  StartStudio();
  const deflect::Rig rig = SmallRig();
  WriteRig(rig);
  const std::pair<std::string, std::vector<deflect::Frame>> sequences[] = {
      {"measure", deflect::MeasurementSequence(rig.fringes)},
      {"reference", deflect::MeasurementSequence(rig.reference_fringes)},
      {"reference", deflect::GreySequence(rig)}};
  int frames = 0;
  for (const auto& [sequence, list] : sequences) {
    const deflect::FringeSpec& spec = sequence == "measure" ? rig.fringes : rig.reference_fringes;
    for (const deflect::Frame& f : list) {
      const cv::Mat served = Frame(sequence, f.name);
      ASSERT_EQ(served.cols, 333) << f.name;
      ASSERT_EQ(served.rows, 187) << f.name;
      int wrong = 0;
      for (int r = 0; r < served.rows; ++r)
        for (int c = 0; c < served.cols; ++c) {
          // As WritePatterns rounds: at the pixel's centre, to the nearest code value.
          const long want = std::lround(deflect::CodeValue(f, spec, c + 0.5, r + 0.5));
          if (served.at<std::uint8_t>(r, c) != std::clamp(want, 0L, 255L)) ++wrong;
        }
      EXPECT_EQ(wrong, 0) << sequence << "/" << f.name;
      ++frames;
    }
  }
  EXPECT_EQ(frames, 32 + 2 + 2 * 3 * 3 + 4);
  // A fringe varies along its own direction only: x fringes by column, y fringes by row.
  const cv::Mat x = Frame("measure", "fringe_x_p7.25_s2"), y = Frame("measure", "fringe_y_p7.25_s2");
  EXPECT_NE(x.at<std::uint8_t>(0, 0), x.at<std::uint8_t>(0, 3));
  EXPECT_EQ(x.at<std::uint8_t>(0, 3), x.at<std::uint8_t>(180, 3));
  EXPECT_NE(y.at<std::uint8_t>(0, 0), y.at<std::uint8_t>(3, 0));
  EXPECT_EQ(y.at<std::uint8_t>(3, 0), y.at<std::uint8_t>(3, 320));
}

TEST_F(FringeApiTest, WithoutARigThePieceSaysHowToMakeOne) {
  StartStudio();
  for (const std::string path : {"/fringes", "/fringes/measure/white.png"}) {
    const auto r = client_->Get(Api(path).c_str());
    ASSERT_EQ(r->status, 404) << path;
    const std::string message = Error(r);
    EXPECT_NE(message.find("no deflectometry rig"), std::string::npos) << message;
    EXPECT_NE(message.find((piece_ / "rig" / "rig.json").string()), std::string::npos) << message;
    EXPECT_NE(message.find("Setting up a real monitor and camera"), std::string::npos) << message;
  }
}

TEST_F(FringeApiTest, BadNamesAndABadRigAreRefusedByName) {
  StartStudio();
  WriteRig(SmallRig());
  auto r = client_->Get(Api("/fringes/calibrate/white.png").c_str());
  ASSERT_EQ(r->status, 404);
  EXPECT_NE(Error(r).find("no fringe sequence 'calibrate' (the rig's sequences: measure, reference)"), std::string::npos) << r->body;
  r = client_->Get(Api("/fringes/measure/fringe_x_p48_s0.png").c_str());
  ASSERT_EQ(r->status, 404);
  EXPECT_NE(Error(r).find("no frame 'fringe_x_p48_s0' in the measure sequence"), std::string::npos) << r->body;
  // The grey levels belong to the reference sequence only.
  EXPECT_EQ(client_->Get(Api("/fringes/measure/grey_050.png").c_str())->status, 404);
  EXPECT_EQ(client_->Get(Api("/fringes/reference/grey_050.png").c_str())->status, 200);
  r = client_->Get(Api("/fringes/measure/white").c_str());
  ASSERT_EQ(r->status, 404);
  EXPECT_NE(Error(r).find("with .png"), std::string::npos) << r->body;

  // A screen larger than any monitor the page can fill.
  deflect::Rig huge = SmallRig();
  huge.screen.width_px = 20000;
  huge.fringes.periods_px = {32768, 2048, 128};
  huge.reference_fringes.periods_px = {32768, 2048, 128};
  WriteRig(huge);
  r = client_->Get(Api("/fringes/measure/white.png").c_str());
  ASSERT_EQ(r->status, 422);
  EXPECT_NE(Error(r).find("screen.width_px x height_px = 20000 x 187: the studio shows screens of up to 16384 px a side"),
            std::string::npos) << r->body;

  // An invalid rig.json: LoadRig's message, naming the file and the key.
  std::ofstream(RigFile()) << R"({"screen": {"width_px": 333, "height_px": 187, "pich_mm": 0.3}})";
  for (const std::string path : {"/fringes", "/fringes/measure/white.png"}) {
    r = client_->Get(Api(path).c_str());
    ASSERT_EQ(r->status, 422) << path;
    EXPECT_NE(Error(r).find(RigFile().string()), std::string::npos) << r->body;
    EXPECT_NE(Error(r).find("unknown key \"pich_mm\""), std::string::npos) << r->body;
  }
}

TEST_F(FringeApiTest, AChangedRigIsServedAtTheNextRequest) {
  StartStudio();
  deflect::Rig rig = SmallRig();
  WriteRig(rig);
  const deflect::Frame frame = deflect::MeasurementSequence(rig.fringes)[3];  // fringe_x_p512_s1
  ASSERT_EQ(frame.name, "fringe_x_p512_s1");
  const cv::Mat before = Frame("measure", frame.name);
  rig.fringes.shifts = 4;  // the same frame name, a quarter period instead of a fifth
  WriteRig(rig);
  const cv::Mat after = Frame("measure", frame.name);
  ASSERT_EQ(after.size(), before.size());
  int changed = 0;
  for (int c = 0; c < after.cols; ++c) changed += before.at<std::uint8_t>(5, c) != after.at<std::uint8_t>(5, c);
  EXPECT_GT(changed, 100);
  for (int c = 0; c < after.cols; c += 37)
    EXPECT_EQ(after.at<std::uint8_t>(5, c), std::lround(deflect::CodeValue(frame, rig.fringes, c + 0.5, 5.5))) << c;
  EXPECT_EQ(Json(client_->Get(Api("/fringes").c_str()))["sequences"][0]["frames"].size(), 2u + 2 * 3 * 4);
}

TEST_F(FringeApiTest, ConcurrentRequestsForOneFrameGetTheSameImage) {
  StartStudio();
  WriteRig(SmallRig());
  std::vector<std::future<std::string>> answers;
  for (int k = 0; k < 4; ++k)
    answers.push_back(std::async(std::launch::async, [this] {
      httplib::Client c("127.0.0.1", server_->port());
      const auto r = c.Get(Api("/fringes/measure/fringe_y_p61.5_s4.png").c_str());
      return r && r->status == 200 ? r->body : std::string();
    }));
  std::vector<std::string> bodies;
  for (auto& a : answers) bodies.push_back(a.get());
  for (const std::string& b : bodies) {
    EXPECT_EQ(b.substr(0, 4), "\x89PNG");
    EXPECT_EQ(b, bodies.front());
  }
}

TEST_F(FringeApiTest, ThePageIsServedForEveryPiece) {
  StartStudio();
  const auto page = client_->Get(("/piece/" + piece_.filename().string() + "/fringes").c_str());
  ASSERT_EQ(page->status, 200);  // with or without a rig: the page says which
  EXPECT_EQ(page->get_header_value("Content-Type"), "text/html; charset=utf-8");
  EXPECT_NE(page->body.find("/static/fringes.js"), std::string::npos);
  EXPECT_EQ(client_->Get("/piece/nope/fringes")->status, 404);
  EXPECT_EQ(client_->Get("/static/fringes.js")->status, 200);
}

TEST_F(FringeApiTest, ARemoteStudioWantsItsTokenForTheFrames) {
  StudioOptions o;
  o.allow_remote = true;
  o.token = "0123456789abcdef-fringe";
  StartStudio(o);
  WriteRig(SmallRig());
  EXPECT_EQ(client_->Get(Api("/fringes").c_str())->status, 401);
  EXPECT_EQ(client_->Get(Api("/fringes/measure/white.png").c_str())->status, 401);
  EXPECT_EQ(client_->Get(Api("/fringes?token=0123456789abcdef-fringe").c_str())->status, 200);
  EXPECT_EQ(client_->Get(Api("/fringes/measure/white.png").c_str(), {{"X-Studio-Token", "0123456789abcdef-fringe"}})->status, 200);
}

}  // namespace
}  // namespace anamorph::studio::testing
