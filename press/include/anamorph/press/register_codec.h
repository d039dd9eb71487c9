#pragma once
// Encoding of engineering values into Modbus registers: 16-bit and 32-bit
// integers and IEEE-754 floats, in any of the four word/byte orders found on
// PLCs. libmodbus's own float helpers are not used (see docs/press.md).
#include <array>
#include <cstdint>
#include <string>

namespace anamorph::press {

// Byte order of a 32-bit value over two registers, named after the bytes of
// the big-endian value A B C D (A most significant).
enum class WordOrder {
  kABCD,  // big-endian words, high word first (Modbus "natural")
  kCDAB,  // low word first (common on PLCs)
  kBADC,  // bytes swapped inside each word, high word first
  kDCBA,  // fully little-endian
};

// Value format of one register entry.
enum class RegisterFormat { kBool, kU16, kS16, kU32, kS32, kF32 };

// "ABCD" <-> WordOrder; throws anamorph::Error on unknown text.
WordOrder ParseWordOrder(const std::string& text);
std::string ToString(WordOrder order);
RegisterFormat ParseRegisterFormat(const std::string& text);
std::string ToString(RegisterFormat format);
// Number of 16-bit registers (or bits) the format occupies.
int RegisterCount(RegisterFormat format);

// 32 bits <-> two registers in the given order.
std::array<std::uint16_t, 2> SplitWords(std::uint32_t value, WordOrder order);
std::uint32_t JoinWords(const std::uint16_t* words, WordOrder order);

// IEEE-754 single precision <-> two registers (123456.0f = 0x47F12000).
std::array<std::uint16_t, 2> EncodeFloat(float value, WordOrder order);
float DecodeFloat(const std::uint16_t* words, WordOrder order);

// Raw register value (as a double) of a non-bool format <-> words. Integers
// are rounded and saturated to the format's range on encoding.
double DecodeRaw(const std::uint16_t* words, RegisterFormat format, WordOrder order);
void EncodeRaw(double raw, RegisterFormat format, WordOrder order, std::uint16_t* words);

}  // namespace anamorph::press
