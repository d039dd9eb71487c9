#include "anamorph/press/register_codec.h"

#include <gtest/gtest.h>

#include <cstring>

#include "anamorph/mesh/error.h"

namespace anamorph::press {
namespace {

TEST(RegisterCodec, FloatTestVectorInEveryWordOrder) {
  // 123456.0f = 0x47F12000.
  struct Case { WordOrder order; std::uint16_t w0, w1; };
  const Case cases[] = {{WordOrder::kABCD, 0x47F1, 0x2000}, {WordOrder::kCDAB, 0x2000, 0x47F1},
                        {WordOrder::kBADC, 0xF147, 0x0020}, {WordOrder::kDCBA, 0x0020, 0xF147}};
  for (const Case& c : cases) {
    const auto w = EncodeFloat(123456.0f, c.order);
    EXPECT_EQ(w[0], c.w0) << ToString(c.order);
    EXPECT_EQ(w[1], c.w1) << ToString(c.order);
    EXPECT_EQ(DecodeFloat(w.data(), c.order), 123456.0f) << ToString(c.order);
  }
}

TEST(RegisterCodec, FloatsRoundTripBitExactly) {
  const float values[] = {0.0f, -0.0f, 1.5f, -273.15f, 3.4e38f, 1e-38f, 8.571234f};
  for (WordOrder o : {WordOrder::kABCD, WordOrder::kCDAB, WordOrder::kBADC, WordOrder::kDCBA})
    for (float v : values) {
      const auto w = EncodeFloat(v, o);
      const float back = DecodeFloat(w.data(), o);
      EXPECT_EQ(std::memcmp(&back, &v, sizeof(float)), 0) << v << " " << ToString(o);
    }
}

TEST(RegisterCodec, IntegersSaturateAndSignExtend) {
  std::uint16_t w[2];
  EncodeRaw(-5.0, RegisterFormat::kS16, WordOrder::kABCD, w);
  EXPECT_EQ(w[0], 0xFFFB);
  EXPECT_EQ(DecodeRaw(w, RegisterFormat::kS16, WordOrder::kABCD), -5.0);
  EncodeRaw(70000.0, RegisterFormat::kU16, WordOrder::kABCD, w);
  EXPECT_EQ(w[0], 65535);
  EncodeRaw(-1.0, RegisterFormat::kU16, WordOrder::kABCD, w);
  EXPECT_EQ(w[0], 0);
  EncodeRaw(100000.0, RegisterFormat::kU32, WordOrder::kCDAB, w);
  EXPECT_EQ(w[0], 0x86A0);
  EXPECT_EQ(w[1], 0x0001);
  EXPECT_EQ(DecodeRaw(w, RegisterFormat::kU32, WordOrder::kCDAB), 100000.0);
  EncodeRaw(-100000.0, RegisterFormat::kS32, WordOrder::kDCBA, w);
  EXPECT_EQ(DecodeRaw(w, RegisterFormat::kS32, WordOrder::kDCBA), -100000.0);
}

TEST(RegisterCodec, ParsesNamesAndRejectsUnknown) {
  EXPECT_EQ(ParseWordOrder("CDAB"), WordOrder::kCDAB);
  EXPECT_EQ(ParseRegisterFormat("f32"), RegisterFormat::kF32);
  EXPECT_EQ(RegisterCount(RegisterFormat::kF32), 2);
  EXPECT_THROW(ParseWordOrder("ABDC"), Error);
  EXPECT_THROW(ParseRegisterFormat("float"), Error);
}

}  // namespace
}  // namespace anamorph::press
