#pragma once
// Bounds-checked reading of untrusted files. Every read checks the bytes that
// are left first, so a lying count or a truncated body becomes an
// anamorph::Error naming the file and the byte offset, never a read past the
// end or an allocation the file cannot fill.
#include <bit>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace anamorph {

// The whole file. Throws anamorph::Error (starting with `what`) if it is
// missing, not a regular file (a device or a folder), empty, larger than
// max_bytes or unreadable.
std::string ReadFileBytes(const std::filesystem::path& path, const std::string& what,
                          std::uint64_t max_bytes = std::uint64_t{1} << 32);

// Parses all of `text` as a finite or non-finite double ("nan" and "inf" are
// numbers here; callers reject them where they matter). False if any
// character is left over or the text is empty.
bool ParseDouble(std::string_view text, double* value);

// Parses all of `text` as a decimal integer in [min, max].
bool ParseInteger(std::string_view text, std::int64_t min, std::int64_t max, std::int64_t* value);

class ByteReader {
 public:
  // `what` starts every message, e.g. "mesh file 'a.ply'".
  ByteReader(std::string_view data, std::string what, std::size_t offset = 0);

  std::size_t offset() const { return offset_; }
  std::size_t remaining() const { return data_.size() - offset_; }
  bool AtEnd() const { return offset_ >= data_.size(); }
  const std::string& what() const { return what_; }

  // Throws unless `bytes` more bytes are left; `item` says what they hold.
  void Require(std::uint64_t bytes, std::string_view item) const;
  // Throws unless `count` records of at least `bytes_each` bytes can still be
  // in the file (overflow-safe). Call before allocating for `count` items.
  void RequireRecords(std::uint64_t count, std::uint64_t bytes_each, std::string_view item) const;

  std::string_view Bytes(std::size_t bytes, std::string_view item);
  void Skip(std::uint64_t bytes, std::string_view item);

  // A value stored in little- or big-endian order.
  template <typename T>
  T Read(bool big_endian, std::string_view item) {
    static_assert(std::is_trivially_copyable_v<T>);
    const std::string_view raw = Bytes(sizeof(T), item);
    unsigned char bytes[sizeof(T)];
    std::memcpy(bytes, raw.data(), sizeof(T));
    if (big_endian != (std::endian::native == std::endian::big)) {
      for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(bytes[i], bytes[sizeof(T) - 1 - i]);
    }
    T value;
    std::memcpy(&value, bytes, sizeof(T));
    return value;
  }
  template <typename T>
  T ReadLE(std::string_view item) {
    return Read<T>(false, item);
  }

  // Text up to the next '\n' (not included; a trailing '\r' is dropped). At
  // the end of the data, returns false.
  bool Line(std::string_view* line);

 private:
  std::string_view data_;
  std::string what_;
  std::size_t offset_ = 0;
};

// Whitespace-separated tokens of a text body, with the line number of the
// last token for messages.
class TextTokens {
 public:
  TextTokens(std::string_view text, int first_line = 1) : text_(text), line_(first_line) {}
  // False at the end of the text.
  bool Next(std::string_view* token);
  int line() const { return line_; }
  std::size_t position() const { return pos_; }  // bytes consumed

 private:
  std::string_view text_;
  std::size_t pos_ = 0;
  int line_ = 1;
};

// The whitespace-separated words of one line.
std::vector<std::string_view> Words(std::string_view line);

}  // namespace anamorph
