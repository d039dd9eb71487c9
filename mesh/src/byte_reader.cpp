#include "anamorph/mesh/byte_reader.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <system_error>

#include "anamorph/mesh/error.h"

namespace anamorph {
namespace fs = std::filesystem;

std::string ReadFileBytes(const fs::path& path, const std::string& what, std::uint64_t max_bytes) {
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (ec || !fs::exists(status)) {
    throw Error(what + " does not exist; check the path (relative paths start at the file that names it)");
  }
  if (!fs::is_regular_file(status)) throw Error(what + " is not a regular file (a folder or a device); give a file");
  const std::uint64_t size = fs::file_size(path, ec);
  if (ec) throw Error(what + " cannot be read: " + ec.message());
  if (size == 0) throw Error(what + " is empty (0 bytes)");
  if (size > max_bytes) {
    throw Error(what + " is " + std::to_string(size) + " bytes, more than the " + std::to_string(max_bytes) +
                " this loader accepts; decimate or split it");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(what + " cannot be opened; check its permissions");
  std::string data(static_cast<std::size_t>(size), '\0');
  in.read(data.data(), static_cast<std::streamsize>(size));
  if (static_cast<std::uint64_t>(in.gcount()) != size) {
    throw Error(what + ": read " + std::to_string(in.gcount()) + " of " + std::to_string(size) +
                " bytes; was it changed while being read?");
  }
  return data;
}

bool ParseDouble(std::string_view text, double* value) {
  if (text.empty()) return false;
  if (text.front() == '+') text.remove_prefix(1);  // from_chars takes no '+'
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), *value);
  // A value out of double's range is still a number the caller will reject as infinite.
  if (ec == std::errc::result_out_of_range) {
    *value = text.front() == '-' ? -HUGE_VAL : HUGE_VAL;
    return end == text.data() + text.size();
  }
  return ec == std::errc() && end == text.data() + text.size();
}

bool ParseInteger(std::string_view text, std::int64_t min, std::int64_t max, std::int64_t* value) {
  if (text.empty()) return false;
  if (text.front() == '+') text.remove_prefix(1);
  std::int64_t v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size() || v < min || v > max) return false;
  *value = v;
  return true;
}

ByteReader::ByteReader(std::string_view data, std::string what, std::size_t offset)
    : data_(data), what_(std::move(what)), offset_(std::min(offset, data.size())) {}

void ByteReader::Require(std::uint64_t bytes, std::string_view item) const {
  if (bytes > remaining()) {
    throw Error(what_ + " is truncated: " + std::string(item) + " at byte " + std::to_string(offset_) + " needs " +
                std::to_string(bytes) + " bytes, but only " + std::to_string(remaining()) +
                " are left; is the file complete?");
  }
}

void ByteReader::RequireRecords(std::uint64_t count, std::uint64_t bytes_each, std::string_view item) const {
  if (bytes_each != 0 && count > remaining() / bytes_each) {
    throw Error(what_ + ": the header declares " + std::to_string(count) + " " + std::string(item) + " of at least " +
                std::to_string(bytes_each) + " bytes each, but only " + std::to_string(remaining()) +
                " bytes follow; the count is wrong or the file is truncated");
  }
}

std::string_view ByteReader::Bytes(std::size_t bytes, std::string_view item) {
  Require(bytes, item);
  const std::string_view out = data_.substr(offset_, bytes);
  offset_ += bytes;
  return out;
}

void ByteReader::Skip(std::uint64_t bytes, std::string_view item) {
  Require(bytes, item);
  offset_ += static_cast<std::size_t>(bytes);
}

bool ByteReader::Line(std::string_view* line) {
  if (AtEnd()) return false;
  const std::size_t end = data_.find('\n', offset_);
  const std::size_t stop = end == std::string_view::npos ? data_.size() : end;
  *line = data_.substr(offset_, stop - offset_);
  if (!line->empty() && line->back() == '\r') line->remove_suffix(1);
  offset_ = end == std::string_view::npos ? data_.size() : end + 1;
  return true;
}

bool TextTokens::Next(std::string_view* token) {
  auto space = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v'; };
  while (pos_ < text_.size() && space(text_[pos_])) {
    if (text_[pos_] == '\n') ++line_;
    ++pos_;
  }
  if (pos_ >= text_.size()) return false;
  const std::size_t start = pos_;
  while (pos_ < text_.size() && !space(text_[pos_])) ++pos_;
  *token = text_.substr(start, pos_ - start);
  return true;
}

std::vector<std::string_view> Words(std::string_view line) {
  std::vector<std::string_view> out;
  TextTokens tokens(line);
  for (std::string_view t; tokens.Next(&t);) out.push_back(t);
  return out;
}

}  // namespace anamorph
