#include "anamorph/mesh/image_file.h"

#include <array>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>

#include <jpeglib.h>
#include <png.h>

#include "anamorph/mesh/atomic_file.h"
#include "anamorph/mesh/error.h"

// libpng and libjpeg report errors by longjmp. Each function that calls setjmp
// holds only trivially destructible locals, so the jump skips no destructor;
// the images are allocated by their callers.

namespace anamorph {
namespace {

// A header may claim any size; refuse before allocating more than this.
constexpr double kMaxPixels = 1 << 28;

struct LibraryError {
  char message[JMSG_LENGTH_MAX > 200 ? JMSG_LENGTH_MAX : 200] = "";
};

void PngFail(png_structp png, png_const_charp message) {
  auto* error = static_cast<LibraryError*>(png_get_error_ptr(png));
  std::snprintf(error->message, sizeof error->message, "%s", message);
  png_longjmp(png, 1);
}

void PngIgnoreWarning(png_structp, png_const_charp) {}

void AppendToBytes(png_structp png, png_bytep data, png_size_t length) {
  auto* bytes = static_cast<std::vector<unsigned char>*>(png_get_io_ptr(png));
  bool ok = true;
  try {
    bytes->insert(bytes->end(), data, data + length);
  } catch (...) {
    ok = false;
  }
  if (!ok) png_error(png, "out of memory");
}

void NoFlush(png_structp) {}

bool EncodePngRows(const cv::Mat& image, std::vector<unsigned char>* bytes, LibraryError* error) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, error, PngFail, PngIgnoreWarning);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!info) {
    png_destroy_write_struct(&png, nullptr);
    std::snprintf(error->message, sizeof error->message, "out of memory");
    return false;
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_set_write_fn(png, bytes, AppendToBytes, NoFlush);
  const bool grey = image.channels() == 1;
  png_set_IHDR(png, info, static_cast<png_uint_32>(image.cols), static_cast<png_uint_32>(image.rows), 8,
               grey ? PNG_COLOR_TYPE_GRAY : PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  // Fast rather than small: previews and fringe sequences are written often.
  png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
  png_set_compression_level(png, 1);
  png_write_info(png, info);
  if (!grey) png_set_bgr(png);
  for (int y = 0; y < image.rows; ++y) png_write_row(png, image.ptr<png_byte>(y));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

// Reads the header and asks libpng for 8-bit grey or BGR rows.
bool ReadPngHeader(png_structp png, png_infop info, std::FILE* file, bool grey, png_uint_32* width,
                   png_uint_32* height, int* passes) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_init_io(png, file);
  png_read_info(png, info);
  *width = png_get_image_width(png, info);
  *height = png_get_image_height(png, info);
  const int colour = png_get_color_type(png, info);
  png_set_strip_16(png);
  png_set_strip_alpha(png);
  png_set_packing(png);
  if (colour == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (colour == PNG_COLOR_TYPE_GRAY || colour == PNG_COLOR_TYPE_GRAY_ALPHA) png_set_expand_gray_1_2_4_to_8(png);
  const bool colour_source = (colour & PNG_COLOR_MASK_COLOR) != 0;  // palette images carry the colour bit too
  if (grey && colour_source) png_set_rgb_to_gray(png, PNG_ERROR_ACTION_NONE, 0.299, 0.587);
  if (!grey && !colour_source) png_set_gray_to_rgb(png);
  if (!grey) png_set_bgr(png);
  *passes = png_set_interlace_handling(png);
  png_read_update_info(png, info);
  return true;
}

bool ReadPngRows(png_structp png, cv::Mat* image, int passes) {
  if (setjmp(png_jmpbuf(png))) return false;
  for (int pass = 0; pass < passes; ++pass) {
    for (int y = 0; y < image->rows; ++y) png_read_row(png, image->ptr<png_byte>(y), nullptr);
  }
  png_read_end(png, nullptr);
  return true;
}

void ThrowUnreadable(const std::filesystem::path& path, const std::string& format, const std::string& why) {
  throw Error(path.string() + ": not a readable " + format + " (" + why + "); export the image again");
}

void CheckSize(const std::filesystem::path& path, double width, double height) {
  if (width < 1 || height < 1 || width * height > kMaxPixels) {
    throw Error(path.string() + ": the header claims " + Str(width) + " x " + Str(height) +
                " pixels, outside 1 to " + Str(kMaxPixels) + " pixels; the file is damaged or not a photo");
  }
}

struct FileCloser {
  void operator()(std::FILE* file) const { std::fclose(file); }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

cv::Mat ReadPng(const std::filesystem::path& path, std::FILE* file, bool grey) {
  LibraryError error;
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &error, PngFail, PngIgnoreWarning);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!info) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    throw Error(path.string() + ": out of memory reading the PNG");
  }
  png_uint_32 width = 0, height = 0;
  int passes = 1;
  if (!ReadPngHeader(png, info, file, grey, &width, &height, &passes)) {
    png_destroy_read_struct(&png, &info, nullptr);
    ThrowUnreadable(path, "PNG", error.message);
  }
  try {
    CheckSize(path, width, height);
  } catch (...) {
    png_destroy_read_struct(&png, &info, nullptr);
    throw;
  }
  cv::Mat image(static_cast<int>(height), static_cast<int>(width), grey ? CV_8UC1 : CV_8UC3);
  const bool ok = ReadPngRows(png, &image, passes);
  png_destroy_read_struct(&png, &info, nullptr);
  if (!ok) ThrowUnreadable(path, "PNG", error.message);
  return image;
}

struct JpegErrors {
  jpeg_error_mgr manager;
  std::jmp_buf jump;
  LibraryError error;
};

void JpegFail(j_common_ptr cinfo) {
  auto* errors = reinterpret_cast<JpegErrors*>(cinfo->err);
  (*cinfo->err->format_message)(cinfo, errors->error.message);
  std::longjmp(errors->jump, 1);
}

void JpegQuiet(j_common_ptr) {}

bool ReadJpegHeader(jpeg_decompress_struct* cinfo, JpegErrors* errors, std::FILE* file, bool grey) {
  if (setjmp(errors->jump)) return false;
  jpeg_create_decompress(cinfo);
  jpeg_stdio_src(cinfo, file);
  jpeg_read_header(cinfo, TRUE);
  cinfo->out_color_space = grey ? JCS_GRAYSCALE : JCS_EXT_BGR;
  jpeg_start_decompress(cinfo);
  return true;
}

bool ReadJpegRows(jpeg_decompress_struct* cinfo, JpegErrors* errors, cv::Mat* image) {
  if (setjmp(errors->jump)) return false;
  while (cinfo->output_scanline < cinfo->output_height) {
    JSAMPROW row = image->ptr<JSAMPLE>(static_cast<int>(cinfo->output_scanline));
    jpeg_read_scanlines(cinfo, &row, 1);
  }
  jpeg_finish_decompress(cinfo);
  return true;
}

cv::Mat ReadJpeg(const std::filesystem::path& path, std::FILE* file, bool grey) {
  jpeg_decompress_struct cinfo;
  JpegErrors errors;
  cinfo.err = jpeg_std_error(&errors.manager);
  errors.manager.error_exit = JpegFail;
  errors.manager.output_message = JpegQuiet;
  if (!ReadJpegHeader(&cinfo, &errors, file, grey)) {
    jpeg_destroy_decompress(&cinfo);
    ThrowUnreadable(path, "JPEG", errors.error.message);
  }
  try {
    CheckSize(path, cinfo.output_width, cinfo.output_height);
  } catch (...) {
    jpeg_destroy_decompress(&cinfo);
    throw;
  }
  cv::Mat image(static_cast<int>(cinfo.output_height), static_cast<int>(cinfo.output_width), grey ? CV_8UC1 : CV_8UC3);
  const bool ok = ReadJpegRows(&cinfo, &errors, &image);
  // libjpeg fills a truncated or corrupt stream with grey and only warns: a
  // measurement must not read such pixels as if they were photographed.
  const long warnings = errors.manager.num_warnings;
  if (ok && warnings > 0) (*errors.manager.format_message)(reinterpret_cast<j_common_ptr>(&cinfo), errors.error.message);
  jpeg_destroy_decompress(&cinfo);
  if (!ok || warnings > 0) ThrowUnreadable(path, "JPEG", errors.error.message);
  return image;
}

cv::Mat ReadImage(const std::filesystem::path& path, bool grey) {
  File file(std::fopen(path.c_str(), "rb"));
  if (!file) throw Error(path.string() + ": missing or not readable");
  std::array<unsigned char, 8> magic{};
  const std::size_t got = std::fread(magic.data(), 1, magic.size(), file.get());
  std::rewind(file.get());
  if (got == magic.size() && png_sig_cmp(magic.data(), 0, magic.size()) == 0) return ReadPng(path, file.get(), grey);
  if (got >= 3 && magic[0] == 0xFF && magic[1] == 0xD8 && magic[2] == 0xFF) return ReadJpeg(path, file.get(), grey);
  throw Error(path.string() + ": neither a PNG nor a JPEG file; convert the image to PNG or JPEG");
}

}  // namespace

std::vector<unsigned char> EncodePng(const cv::Mat& image) {
  if (image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3) || image.empty()) {
    throw Error("cannot encode a PNG from a " + std::to_string(image.cols) + " x " + std::to_string(image.rows) +
                " image of type " + std::to_string(image.type()) + ": only 8-bit grey or BGR images are written");
  }
  std::vector<unsigned char> bytes;
  LibraryError error;
  if (!EncodePngRows(image, &bytes, &error)) throw Error(std::string("cannot encode a PNG: ") + error.message);
  return bytes;
}

void WritePng(const std::filesystem::path& path, const cv::Mat& image) {
  const std::vector<unsigned char> bytes = EncodePng(image);
  WriteAtomically(path, [&](const std::filesystem::path& temporary) {
    File file(std::fopen(temporary.c_str(), "wb"));
    if (!file) throw Error("cannot write '" + path.string() + "': not writable");
    const bool written = std::fwrite(bytes.data(), 1, bytes.size(), file.get()) == bytes.size();
    if (std::fclose(file.release()) != 0 || !written) throw Error("cannot write '" + path.string() + "': disk full?");
  });
}

cv::Mat ReadGreyImage(const std::filesystem::path& path) { return ReadImage(path, true); }

cv::Mat ReadColourImage(const std::filesystem::path& path) { return ReadImage(path, false); }

}  // namespace anamorph
