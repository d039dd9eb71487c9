// The project's PNG/JPEG files against OpenCV's imgcodecs as the peer: what one
// writes the other reads, and damaged files are refused by name.
#include "anamorph/mesh/image_file.h"

#include <gtest/gtest.h>
#include <zlib.h>

#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "anamorph/mesh/error.h"
#include "error_message.h"
#include "test_support.h"

namespace anamorph {
namespace {

namespace fs = std::filesystem;
using test_support::EmptyOutputDir;
using test_support::MessageOf;

// A picture with edges, gradients and every grey level, so codecs are exercised.
cv::Mat TestPicture(int type) {
  cv::Mat image(97, 131, type);
  cv::RNG random(7);
  random.fill(image, cv::RNG::UNIFORM, 0, 256);
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < 40; ++x) image.ptr<uchar>(y)[x * image.channels()] = static_cast<uchar>((x * 255) / 39);
  }
  return image;
}

int LargestDifference(const cv::Mat& a, const cv::Mat& b) {
  EXPECT_EQ(a.size(), b.size());
  EXPECT_EQ(a.type(), b.type());
  if (a.size() != b.size() || a.type() != b.type()) return 256;
  double largest = 0;
  cv::minMaxLoc(cv::abs(cv::Mat_<int>(a.reshape(1)) - cv::Mat_<int>(b.reshape(1))), nullptr, &largest);
  return static_cast<int>(largest);
}

std::string Bytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void WriteBytes(const fs::path& file, const std::string& bytes) {
  std::ofstream(file, std::ios::binary) << bytes;
}

TEST(ImageFile, GreyPngRoundTripsExactlyAndOpenCvReadsItTheSame) {
  const fs::path dir = EmptyOutputDir("image_file", "grey_png");
  const cv::Mat grey = TestPicture(CV_8UC1);
  WritePng(dir / "grey.png", grey);
  EXPECT_EQ(LargestDifference(ReadGreyImage(dir / "grey.png"), grey), 0);
  EXPECT_EQ(LargestDifference(cv::imread((dir / "grey.png").string(), cv::IMREAD_GRAYSCALE), grey), 0);
}

TEST(ImageFile, ColourPngIsWrittenInBgrOrderAndReadAsLuma) {
  const fs::path dir = EmptyOutputDir("image_file", "colour_png");
  const cv::Mat bgr = TestPicture(CV_8UC3);
  WritePng(dir / "colour.png", bgr);
  // OpenCV reads the colours back unchanged: the channel order is right.
  EXPECT_EQ(cv::norm(cv::imread((dir / "colour.png").string(), cv::IMREAD_COLOR), bgr, cv::NORM_INF), 0);
  cv::Mat luma(bgr.size(), CV_8UC1);
  for (int y = 0; y < bgr.rows; ++y) {
    for (int x = 0; x < bgr.cols; ++x) {
      const cv::Vec3b p = bgr.at<cv::Vec3b>(y, x);
      luma.at<uchar>(y, x) = cv::saturate_cast<uchar>(0.114 * p[0] + 0.587 * p[1] + 0.299 * p[2]);
    }
  }
  EXPECT_LE(LargestDifference(ReadGreyImage(dir / "colour.png"), luma), 1);
}

TEST(ImageFile, ColourIsReadBackExactlyFromPngAndAsOpenCvDecodesJpeg) {
  const fs::path dir = EmptyOutputDir("image_file", "colour_read");
  const cv::Mat bgr = TestPicture(CV_8UC3);
  WritePng(dir / "colour.png", bgr);
  EXPECT_EQ(LargestDifference(ReadColourImage(dir / "colour.png"), bgr), 0);
  // A grey file comes back as three equal channels.
  const cv::Mat grey = TestPicture(CV_8UC1);
  WritePng(dir / "grey.png", grey);
  cv::Mat grey3;
  cv::Mat planes[] = {grey, grey, grey};
  cv::merge(planes, 3, grey3);
  EXPECT_EQ(LargestDifference(ReadColourImage(dir / "grey.png"), grey3), 0);
  ASSERT_TRUE(cv::imwrite((dir / "colour.jpg").string(), bgr));
  EXPECT_LE(LargestDifference(ReadColourImage(dir / "colour.jpg"), cv::imread((dir / "colour.jpg").string(), cv::IMREAD_COLOR)), 1);
}

TEST(ImageFile, SixteenBitAndAlphaPngsFromAnotherWriterAreRead) {
  const fs::path dir = EmptyOutputDir("image_file", "deep_png");
  const cv::Mat grey = TestPicture(CV_8UC1);
  cv::Mat deep;
  grey.convertTo(deep, CV_16UC1, 257.0);  // v * 257 keeps v as its high byte
  ASSERT_TRUE(cv::imwrite((dir / "deep.png").string(), deep));
  EXPECT_EQ(LargestDifference(ReadGreyImage(dir / "deep.png"), grey), 0);

  cv::Mat bgra;
  cv::Mat planes[] = {grey, grey, grey, cv::Mat(grey.size(), CV_8UC1, cv::Scalar(90))};
  cv::merge(planes, 4, bgra);
  ASSERT_TRUE(cv::imwrite((dir / "alpha.png").string(), bgra));
  EXPECT_LE(LargestDifference(ReadGreyImage(dir / "alpha.png"), grey), 1);
}

TEST(ImageFile, JpegsReadAsOpenCvReadsThem) {
  const fs::path dir = EmptyOutputDir("image_file", "jpeg");
  for (const int type : {CV_8UC1, CV_8UC3}) {
    const fs::path file = dir / ("picture" + std::to_string(type) + ".jpg");
    ASSERT_TRUE(cv::imwrite(file.string(), TestPicture(type)));
    EXPECT_LE(LargestDifference(ReadGreyImage(file), cv::imread(file.string(), cv::IMREAD_GRAYSCALE)), 1) << file;
  }
}

TEST(ImageFile, DamagedFilesAreRefusedByName) {
  const fs::path dir = EmptyOutputDir("image_file", "damaged");
  WritePng(dir / "good.png", TestPicture(CV_8UC3));
  ASSERT_TRUE(cv::imwrite((dir / "good.jpg").string(), TestPicture(CV_8UC3)));
  const std::string png = Bytes(dir / "good.png");
  const std::string jpeg = Bytes(dir / "good.jpg");

  WriteBytes(dir / "cut.png", png.substr(0, png.size() / 2));
  WriteBytes(dir / "cut.jpg", jpeg.substr(0, jpeg.size() / 2));
  std::string flipped = png;
  flipped[png.size() / 2] = static_cast<char>(~flipped[png.size() / 2]);
  WriteBytes(dir / "flipped.png", flipped);
  WriteBytes(dir / "text.png", "not an image at all\n");
  // An intact header (valid CRC) that claims a million by a million pixels.
  std::string huge = png;
  const unsigned char size[8] = {0, 0x0F, 0x42, 0x40, 0, 0x0F, 0x42, 0x40};
  huge.replace(16, 8, reinterpret_cast<const char*>(size), 8);
  const uLong crc = crc32(0, reinterpret_cast<const Bytef*>(huge.data() + 12), 17);
  for (int k = 0; k < 4; ++k) huge[29 + k] = static_cast<char>((crc >> (24 - 8 * k)) & 0xFF);
  WriteBytes(dir / "huge.png", huge);

  const std::pair<const char*, const char*> cases[] = {
      {"cut.png", "not a readable PNG"},    {"cut.jpg", "not a readable JPEG"},
      {"flipped.png", "not a readable PNG"}, {"text.png", "neither a PNG nor a JPEG"},
      {"huge.png", "1000000 x 1000000"},     {"absent.png", "missing or not readable"}};
  for (const auto& [name, why] : cases) {
    const std::string message = MessageOf([&] { ReadGreyImage(dir / name); });
    EXPECT_NE(message.find((dir / name).string()), std::string::npos) << message;
    EXPECT_NE(message.find(why), std::string::npos) << message;
  }
}

TEST(ImageFile, ImagesThatAreNotEightBitAreRefusedAndNothingIsWritten) {
  const fs::path dir = EmptyOutputDir("image_file", "refused");
  const std::string message = MessageOf([&] { WritePng(dir / "float.png", cv::Mat(4, 4, CV_32FC1, 0.5)); });
  EXPECT_NE(message.find("only 8-bit grey or BGR"), std::string::npos) << message;
  EXPECT_TRUE(fs::is_empty(dir));
  EXPECT_NE(MessageOf([&] { WritePng(dir / "no_such_folder" / "a.png", TestPicture(CV_8UC1)); }).find("does not exist"),
            std::string::npos);
  EXPECT_TRUE(fs::is_empty(dir));
}

}  // namespace
}  // namespace anamorph
