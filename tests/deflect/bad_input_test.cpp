// Bad rigs and photos: a clear message, and nothing written.
#include <gtest/gtest.h>

#include <filesystem>

#include "anamorph/deflect/calibrate.h"
#include "anamorph/deflect/decode.h"
#include "anamorph/deflect/dome.h"
#include "anamorph/deflect/simulate.h"
#include "anamorph/mesh/error.h"
#include "anamorph/mesh/image_file.h"

namespace anamorph::deflect {
namespace {

namespace fs = std::filesystem;

// Runs the decode as the command does; returns the error message ("" if none).
std::string DecodeError(const fs::path& rig, const fs::path& out) {
  DomeOptions sphere;
  sphere.spacing_mm = 10;
  try {
    const DecodeResult r = Decode(rig, MakeDome(sphere), DecodeOptions{});
    WriteDecode(out, r, LoadRig(rig / "rig.json"));
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

void EditPhotos(const fs::path& folder, const std::string& prefix, const std::function<void(cv::Mat&)>& edit) {
  for (const auto& e : fs::directory_iterator(folder)) {
    if (e.path().filename().string().rfind(prefix, 0) != 0) continue;
    cv::Mat image = anamorph::ReadGreyImage(e.path());
    edit(image);
    anamorph::WritePng(e.path(), image);
  }
}

TEST(DeflectBadInput, EachFaultGetsAClearMessageAndWritesNothing) {
  const fs::path root = fs::path(ANAMORPH_BINARY_DIR) / "test_scratch" / ("deflect_bad_" + std::to_string(::getpid()));
  fs::remove_all(root);
  DomeOptions dome;
  dome.spacing_mm = 10;
  dome.ripple_amplitude_mm = 0.1;
  SimulateOptions o;
  o.supersample = 1;  // quick: these photos only need to decode, not to measure
  o.print_supersample = 2;
  o.charuco_views = 8;
  Simulate(MakeDome(dome), root / "good", o);
  const fs::path out = root / "out";
  ASSERT_EQ(DecodeError(root / "good", out), "");  // the unbroken rig decodes
  ASSERT_TRUE(fs::exists(out / "summary.json"));
  fs::remove_all(out);

  auto broken = [&](const std::string& name) {
    const fs::path copy = root / name;
    fs::copy(root / "good", copy, fs::copy_options::recursive);
    return copy;
  };
  auto expect = [&](const fs::path& rig, const std::string& needle) {
    const std::string message = DecodeError(rig, out);
    EXPECT_NE(message.find(needle), std::string::npos) << "expected \"" << needle << "\" in: " << message;
    EXPECT_FALSE(fs::exists(out)) << "an output was written for " << rig;
  };

  // Wrong count: one photo short, and one that is not in the sequence.
  const fs::path missing = broken("missing");
  fs::remove(missing / "measure" / "fringe_y_p48_s3.png");
  expect(missing, "wrong number of photos");
  expect(missing, "missing 1 (first: fringe_y_p48_s3.png)");
  const fs::path extra = broken("extra");
  fs::copy_file(extra / "measure" / "fringe_x_p48_s0.png", extra / "measure" / "fringe_x_p48_s4.png");
  expect(extra, "not in the sequence (first: fringe_x_p48_s4.png)");

  // Saturated: the white photo clipped (exposure too long).
  const fs::path saturated = broken("saturated");
  EditPhotos(saturated / "measure", "white", [](cv::Mat& m) { m.setTo(255, m > 60); });
  expect(saturated, "saturated");

  // No modulation: the screen showed a flat grey instead of fringes.
  const fs::path flat = broken("flat");
  const cv::Mat grey = anamorph::ReadGreyImage(flat / "reference" / "grey_128.png");
  EditPhotos(flat / "measure", "fringe_", [&](cv::Mat& m) { grey.copyTo(m); });
  expect(flat, "no modulation");

  // A photo from another camera.
  const fs::path size = broken("size");
  EditPhotos(size / "measure", "black", [](cv::Mat& m) { m = cv::Mat(480, 640, CV_8UC1, cv::Scalar(3)); });
  expect(size, "640 x 480 px, but rig.json's camera is 640 x 512 px");

  // An uncalibrated rig.
  const fs::path uncalibrated = broken("uncalibrated");
  Rig rig = LoadRig(uncalibrated / "rig.json");
  rig.calibrated = false;
  SaveRig(uncalibrated / "rig.json", rig);
  expect(uncalibrated, "run `anamorph deflect calibrate");

  // Missing markers: the reference markers are not in the photo.
  const fs::path markers = broken("markers");
  EditPhotos(markers / "reference", "markers", [](cv::Mat& m) { m.setTo(12); });
  try {
    Calibrate(markers, CalibrateOptions{});
    ADD_FAILURE() << "calibrated without markers";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("missing markers: found 0 of the 4"), std::string::npos) << e.what();
  }
  fs::remove_all(root);
}

}  // namespace
}  // namespace anamorph::deflect
