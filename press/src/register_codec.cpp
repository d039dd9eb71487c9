#include "anamorph/press/register_codec.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>

#include "anamorph/mesh/error.h"

namespace anamorph::press {

WordOrder ParseWordOrder(const std::string& text) {
  if (text == "ABCD") return WordOrder::kABCD;
  if (text == "CDAB") return WordOrder::kCDAB;
  if (text == "BADC") return WordOrder::kBADC;
  if (text == "DCBA") return WordOrder::kDCBA;
  throw Error("word_order = \"" + text + "\": must be one of ABCD, CDAB, BADC, DCBA");
}

std::string ToString(WordOrder order) {
  switch (order) {
    case WordOrder::kABCD: return "ABCD";
    case WordOrder::kCDAB: return "CDAB";
    case WordOrder::kBADC: return "BADC";
    case WordOrder::kDCBA: return "DCBA";
  }
  return "ABCD";
}

RegisterFormat ParseRegisterFormat(const std::string& text) {
  if (text == "bool") return RegisterFormat::kBool;
  if (text == "u16") return RegisterFormat::kU16;
  if (text == "s16") return RegisterFormat::kS16;
  if (text == "u32") return RegisterFormat::kU32;
  if (text == "s32") return RegisterFormat::kS32;
  if (text == "f32") return RegisterFormat::kF32;
  throw Error("format = \"" + text + "\": must be one of bool, u16, s16, u32, s32, f32");
}

std::string ToString(RegisterFormat format) {
  switch (format) {
    case RegisterFormat::kBool: return "bool";
    case RegisterFormat::kU16: return "u16";
    case RegisterFormat::kS16: return "s16";
    case RegisterFormat::kU32: return "u32";
    case RegisterFormat::kS32: return "s32";
    case RegisterFormat::kF32: return "f32";
  }
  return "u16";
}

int RegisterCount(RegisterFormat format) {
  switch (format) {
    case RegisterFormat::kU32:
    case RegisterFormat::kS32:
    case RegisterFormat::kF32: return 2;
    default: return 1;
  }
}

namespace {
std::uint16_t SwapBytes(std::uint16_t w) { return static_cast<std::uint16_t>((w >> 8) | (w << 8)); }
}  // namespace

std::array<std::uint16_t, 2> SplitWords(std::uint32_t value, WordOrder order) {
  const auto hi = static_cast<std::uint16_t>(value >> 16);
  const auto lo = static_cast<std::uint16_t>(value & 0xFFFFu);
  switch (order) {
    case WordOrder::kABCD: return {hi, lo};
    case WordOrder::kCDAB: return {lo, hi};
    case WordOrder::kBADC: return {SwapBytes(hi), SwapBytes(lo)};
    case WordOrder::kDCBA: return {SwapBytes(lo), SwapBytes(hi)};
  }
  return {hi, lo};
}

std::uint32_t JoinWords(const std::uint16_t* w, WordOrder order) {
  std::uint16_t hi = 0, lo = 0;
  switch (order) {
    case WordOrder::kABCD: hi = w[0]; lo = w[1]; break;
    case WordOrder::kCDAB: hi = w[1]; lo = w[0]; break;
    case WordOrder::kBADC: hi = SwapBytes(w[0]); lo = SwapBytes(w[1]); break;
    case WordOrder::kDCBA: hi = SwapBytes(w[1]); lo = SwapBytes(w[0]); break;
  }
  return (static_cast<std::uint32_t>(hi) << 16) | lo;
}

std::array<std::uint16_t, 2> EncodeFloat(float value, WordOrder order) {
  return SplitWords(std::bit_cast<std::uint32_t>(value), order);
}

float DecodeFloat(const std::uint16_t* words, WordOrder order) {
  return std::bit_cast<float>(JoinWords(words, order));
}

double DecodeRaw(const std::uint16_t* words, RegisterFormat format, WordOrder order) {
  switch (format) {
    case RegisterFormat::kBool: return words[0] != 0 ? 1.0 : 0.0;
    case RegisterFormat::kU16: return words[0];
    case RegisterFormat::kS16: return static_cast<std::int16_t>(words[0]);
    case RegisterFormat::kU32: return JoinWords(words, order);
    case RegisterFormat::kS32: return static_cast<std::int32_t>(JoinWords(words, order));
    case RegisterFormat::kF32: return DecodeFloat(words, order);
  }
  return 0.0;
}

namespace {
template <typename T>
T Saturate(double raw) {
  if (!std::isfinite(raw)) return 0;
  const double r = std::round(raw);
  return static_cast<T>(std::clamp(r, static_cast<double>(std::numeric_limits<T>::min()),
                                   static_cast<double>(std::numeric_limits<T>::max())));
}
}  // namespace

void EncodeRaw(double raw, RegisterFormat format, WordOrder order, std::uint16_t* words) {
  switch (format) {
    case RegisterFormat::kBool: words[0] = raw != 0.0 ? 1 : 0; return;
    case RegisterFormat::kU16: words[0] = Saturate<std::uint16_t>(raw); return;
    case RegisterFormat::kS16: words[0] = static_cast<std::uint16_t>(Saturate<std::int16_t>(raw)); return;
    case RegisterFormat::kU32: {
      const auto w = SplitWords(Saturate<std::uint32_t>(raw), order);
      words[0] = w[0]; words[1] = w[1];
      return;
    }
    case RegisterFormat::kS32: {
      const auto w = SplitWords(static_cast<std::uint32_t>(Saturate<std::int32_t>(raw)), order);
      words[0] = w[0]; words[1] = w[1];
      return;
    }
    case RegisterFormat::kF32: {
      const auto w = EncodeFloat(static_cast<float>(raw), order);
      words[0] = w[0]; words[1] = w[1];
      return;
    }
  }
}

}  // namespace anamorph::press
