// IEEE 754 binary16 conversion: known bit patterns (rounding to nearest even in the normal and the
// subnormal range, overflow, NaN, signed zero), every half value widened exactly, a sweep over
// float bit patterns checking that the chosen half is the nearest one, and the bulk conversion
// (F16C where the CPU has it) bit for bit against the scalar one.
#include "io/float16.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

namespace phasefusion::io {
namespace {

bool is_half_nan(uint16_t h) {
    return (h & 0x7c00u) == 0x7c00u && (h & 0x03ffu) != 0;
}

// The value of a half bit pattern computed from its definition, independently of half_to_float.
double half_value(uint16_t h) {
    const int sign = (h & 0x8000u) ? -1 : 1;
    const int exp  = (h >> 10) & 0x1f;
    const int mant = h & 0x3ff;
    if (exp == 0x1f) return sign * std::numeric_limits<double>::infinity();
    if (exp == 0) return sign * std::ldexp(mant, -24);
    return sign * std::ldexp(1024 + mant, exp - 25);
}

TEST(Float16, KnownBitPatterns) {
    EXPECT_EQ(float_to_half(1.0f), 0x3c00);
    EXPECT_EQ(float_to_half(-2.0f), 0xc000);
    EXPECT_EQ(float_to_half(0.5f), 0x3800);
    EXPECT_EQ(float_to_half(65504.f), 0x7bff);                  // the largest finite half
    EXPECT_EQ(float_to_half(std::ldexp(1.f, -14)), 0x0400);     // the smallest normal half
    EXPECT_EQ(float_to_half(std::ldexp(1023.f, -24)), 0x03ff);  // the largest subnormal half
    EXPECT_EQ(half_to_float(0x3c00), 1.0f);
    EXPECT_EQ(half_to_float(0xc000), -2.0f);
    EXPECT_EQ(half_to_float(0x7bff), 65504.f);
    EXPECT_EQ(half_to_float(0x3555), 0.333251953125f);
    EXPECT_EQ(half_to_float(0x0001), std::ldexp(1.f, -24));
    EXPECT_EQ(half_to_float(0x8001), -std::ldexp(1.f, -24));
}

TEST(Float16, OverflowGoesToInfinityAtTheRoundingBoundary) {
    const float inf = std::numeric_limits<float>::infinity();
    // 65520 is halfway between 65504 and 65536 (not representable): ties to even means infinity.
    EXPECT_EQ(float_to_half(std::nextafter(65520.f, 0.f)), 0x7bff);
    EXPECT_EQ(float_to_half(65519.f), 0x7bff);
    EXPECT_EQ(float_to_half(65520.f), 0x7c00);
    EXPECT_EQ(float_to_half(-65520.f), 0xfc00);
    EXPECT_EQ(float_to_half(1e6f), 0x7c00);
    EXPECT_EQ(float_to_half(std::numeric_limits<float>::max()), 0x7c00);
    EXPECT_EQ(float_to_half(inf), 0x7c00);
    EXPECT_EQ(float_to_half(-inf), 0xfc00);
    EXPECT_EQ(half_to_float(0x7c00), inf);
    EXPECT_EQ(half_to_float(0xfc00), -inf);
}

TEST(Float16, SubnormalsRoundToNearestEven) {
    EXPECT_EQ(float_to_half(std::ldexp(1.f, -24)), 0x0001);  // the smallest subnormal
    EXPECT_EQ(float_to_half(std::ldexp(1.f, -25)), 0x0000);  // tie between 0 and 1: even is 0
    EXPECT_EQ(float_to_half(std::nextafter(std::ldexp(1.f, -25), 1.f)), 0x0001);  // just past the tie
    EXPECT_EQ(float_to_half(std::nextafter(std::ldexp(1.f, -25), 0.f)), 0x0000);
    EXPECT_EQ(float_to_half(std::ldexp(3.f, -25)), 0x0002);   // tie between 1 and 2: even is 2
    EXPECT_EQ(float_to_half(std::ldexp(5.f, -25)), 0x0002);   // tie between 2 and 3: even is 2
    EXPECT_EQ(float_to_half(-std::ldexp(3.f, -25)), 0x8002);  // the sign does not change rounding
    EXPECT_EQ(float_to_half(std::ldexp(1.f, -40)), 0x0000);
    EXPECT_EQ(float_to_half(std::numeric_limits<float>::denorm_min()), 0x0000);
    // Halfway between the largest subnormal and the smallest normal: 0x03ff is odd, so it carries
    // into the exponent.
    EXPECT_EQ(float_to_half(std::ldexp(2047.f, -25)), 0x0400);
}

TEST(Float16, NormalRangeTiesRoundToEven) {
    // 1 + 2^-11 is halfway between 0x3c00 (1) and 0x3c01 (1 + 2^-10).
    EXPECT_EQ(float_to_half(1.f + std::ldexp(1.f, -11)), 0x3c00);
    EXPECT_EQ(float_to_half(std::nextafter(1.f + std::ldexp(1.f, -11), 2.f)), 0x3c01);
    // 1 + 3 * 2^-11 is halfway between 0x3c01 and 0x3c02.
    EXPECT_EQ(float_to_half(1.f + std::ldexp(3.f, -11)), 0x3c02);
    EXPECT_EQ(float_to_half(std::nextafter(1.f + std::ldexp(3.f, -11), 0.f)), 0x3c01);
    // 2 - 2^-11 is halfway between 0x3fff (2 - 2^-10) and 0x4000 (2); 0x3fff is odd, so the mantissa
    // carries into the exponent.
    EXPECT_EQ(float_to_half(2.f - std::ldexp(1.f, -11)), 0x4000);
    EXPECT_EQ(float_to_half(-(1.f + std::ldexp(3.f, -11))), 0xbc02);
}

TEST(Float16, NaNStaysNaNAndZeroKeepsItsSign) {
    const float qnan = std::numeric_limits<float>::quiet_NaN();
    EXPECT_TRUE(is_half_nan(float_to_half(qnan)));
    EXPECT_TRUE(is_half_nan(float_to_half(-qnan)));
    // A NaN whose payload lies only in the low 13 bits must not become infinity.
    EXPECT_TRUE(is_half_nan(float_to_half(std::bit_cast<float>(0x7f800001u))));
    EXPECT_TRUE(is_half_nan(float_to_half(std::bit_cast<float>(0xff800001u))));
    EXPECT_TRUE(std::isnan(half_to_float(0x7e00)));
    EXPECT_TRUE(std::isnan(half_to_float(0x7c01)));
    EXPECT_TRUE(std::isnan(half_to_float(0xfe00)));

    EXPECT_EQ(float_to_half(0.f), 0x0000);
    EXPECT_EQ(float_to_half(-0.f), 0x8000);
    EXPECT_EQ(half_to_float(0x0000), 0.f);
    EXPECT_FALSE(std::signbit(half_to_float(0x0000)));
    EXPECT_EQ(half_to_float(0x8000), 0.f);
    EXPECT_TRUE(std::signbit(half_to_float(0x8000)));
}

TEST(Float16, EveryHalfWidensExactlyAndRoundTrips) {
    int n_checked = 0;
    for (uint32_t i = 0; i <= 0xffffu; ++i) {
        const auto h  = static_cast<uint16_t>(i);
        const float f = half_to_float(h);
        if (is_half_nan(h)) {
            EXPECT_TRUE(std::isnan(f)) << std::hex << i;
            continue;
        }
        ASSERT_EQ(static_cast<double>(f), half_value(h)) << "half 0x" << std::hex << i;
        ASSERT_EQ(std::signbit(f), (h & 0x8000u) != 0) << "half 0x" << std::hex << i;
        ASSERT_EQ(float_to_half(f), h) << "half 0x" << std::hex << i;
        ++n_checked;
    }
    EXPECT_EQ(n_checked, 65536 - 2 * 1023);  // all but the NaNs (exponent 31, mantissa != 0)
}

// For floats across the whole finite range (every 997th bit pattern), the half is the nearest one,
// ties go to the even mantissa, and negating the float only sets the sign bit.
TEST(Float16, ChoosesTheNearestHalfAcrossTheFloatRange) {
    const double kMaxHalf = 65504.0, kOverflow = 65520.0;
    for (uint32_t bits = 0; bits < 0x7f800000u; bits += 997) {
        const float x    = std::bit_cast<float>(bits);
        const uint16_t h = float_to_half(x);
        ASSERT_EQ(float_to_half(-x), h | 0x8000u) << x;
        if (x >= kOverflow) {
            ASSERT_EQ(h, 0x7c00) << x;
            continue;
        }
        ASSERT_LE(h, 0x7bff) << x;
        const double err = std::abs(x - half_value(h));
        if (h > 0) {
            ASSERT_LE(err, std::abs(x - half_value(static_cast<uint16_t>(h - 1)))) << x;
        }
        if (h < 0x7bff) {
            const double up = std::abs(x - half_value(static_cast<uint16_t>(h + 1)));
            ASSERT_LE(err, up) << x;
            if (err == up) {
                ASSERT_EQ(h & 1u, 0u) << "tie not to even at " << x;
            }
        } else {
            ASSERT_LT(x, kOverflow);
            ASSERT_GE(x, kMaxHalf - 16) << x;
        }
        if (h > 0 && err == std::abs(x - half_value(static_cast<uint16_t>(h - 1))) && err > 0) {
            ASSERT_EQ(h & 1u, 0u) << "tie not to even at " << x;
        }
    }
}

TEST(Float16, BulkConversionIsBitIdenticalToScalarForEveryHalf) {
    // Every half, NaN payloads (quiet and signalling, both signs), subnormals and infinities
    // included, from an odd byte offset (bundle entries may be unaligned) and with lengths that
    // leave a remainder after the 8-wide vector loop.
    std::vector<uint16_t> halves(65536);
    for (uint32_t i = 0; i <= 0xffffu; ++i) halves[i] = static_cast<uint16_t>(i);
    std::vector<unsigned char> bytes(2 * halves.size() + 1);
    std::memcpy(bytes.data() + 1, halves.data(), 2 * halves.size());
    for (size_t n : {size_t{0}, size_t{1}, size_t{7}, size_t{8}, size_t{9}, size_t{65535}, size_t{65536}}) {
        for (const void* in :
             {static_cast<const void*>(halves.data()), static_cast<const void*>(bytes.data() + 1)}) {
            std::vector<float> out(n + 1, -1.f);
            half_to_float(in, out.data(), n);
            for (size_t i = 0; i < n; ++i)
                ASSERT_EQ(std::bit_cast<uint32_t>(out[i]), std::bit_cast<uint32_t>(half_to_float(halves[i])))
                    << "half 0x" << std::hex << i << " of " << std::dec << n;
            ASSERT_EQ(out[n], -1.f) << "wrote past the end, n " << n;
        }
    }
    // Signalling NaNs keep their bits (the hardware conversion would quiet them) wherever they fall
    // in a vector of eight.
    for (size_t at = 0; at < 8; ++at) {
        std::vector<uint16_t> in(16, 0x3c00);
        in[at]     = 0x7c01;
        in[at + 8] = 0xfd55;
        std::vector<float> out(16);
        half_to_float(in.data(), out.data(), in.size());
        EXPECT_EQ(std::bit_cast<uint32_t>(out[at]), 0x7f802000u) << at;
        EXPECT_EQ(std::bit_cast<uint32_t>(out[at + 8]), 0xffaaa000u) << at;
        EXPECT_EQ(out[(at + 1) % 8], 1.f);
    }
}

}  // namespace
}  // namespace phasefusion::io
