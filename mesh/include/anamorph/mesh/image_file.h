#pragma once
// PNG and JPEG files for every module, with libpng and libjpeg. OpenCV's
// imgcodecs would do the same, but it loads GDAL and some hundred codec
// libraries into every program that links it: a tenth of a second of start-up
// per process, paid by each command and each test.
#include <filesystem>
#include <vector>

#include <opencv2/core/mat.hpp>

namespace anamorph {

// An 8-bit image (CV_8UC1 grey or CV_8UC3 BGR) encoded as PNG bytes.
std::vector<unsigned char> EncodePng(const cv::Mat& image);

// Writes an 8-bit grey or BGR image as a PNG, atomically (see atomic_file.h).
void WritePng(const std::filesystem::path& path, const cv::Mat& image);

// Reads a PNG (any bit depth, palette, alpha) or a JPEG as 8-bit grey (CV_8UC1).
// Colour is weighted 0.299 R + 0.587 G + 0.114 B; 16-bit samples keep their high
// byte. Throws Error naming the file when it is missing, neither format, or damaged.
cv::Mat ReadGreyImage(const std::filesystem::path& path);

// The same as 8-bit BGR (CV_8UC3); grey files give three equal channels.
cv::Mat ReadColourImage(const std::filesystem::path& path);

}  // namespace anamorph
