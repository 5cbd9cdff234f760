#include "io/float16.h"

#include <cstring>

namespace phasefusion::io {

uint16_t float_to_half(float value) {
    uint32_t f;
    std::memcpy(&f, &value, sizeof f);
    const uint32_t sign = (f >> 16) & 0x8000u;
    const uint32_t abs  = f & 0x7fffffffu;
    if (abs >= 0x7f800000u) return static_cast<uint16_t>(sign | 0x7c00u | (abs > 0x7f800000u ? 0x200u : 0u));
    if (abs >= 0x477ff000u) return static_cast<uint16_t>(sign | 0x7c00u);  // rounds past 65504
    if (abs < 0x38800000u) {
        // Subnormal half (or zero): shift the full mantissa into place, rounding to nearest even.
        if (abs < 0x33000000u) return static_cast<uint16_t>(sign);  // below half the smallest subnormal
        const uint32_t exp   = abs >> 23;
        const uint32_t mant  = (abs & 0x7fffffu) | 0x800000u;
        const uint32_t shift = 126 - exp;  // 14 + (113 - exp)
        uint32_t h           = mant >> shift;
        const uint32_t rest  = mant & ((1u << shift) - 1);
        const uint32_t half  = 1u << (shift - 1);
        if (rest > half || (rest == half && (h & 1u))) ++h;
        return static_cast<uint16_t>(sign | h);
    }
    uint32_t h          = ((abs - 0x38000000u) >> 13);  // rebias exponent 127 -> 15
    const uint32_t rest = abs & 0x1fffu;
    if (rest > 0x1000u || (rest == 0x1000u && (h & 1u))) ++h;
    return static_cast<uint16_t>(sign | h);
}

float half_to_float(uint16_t bits) {
    const uint32_t sign = static_cast<uint32_t>(bits & 0x8000u) << 16;
    const uint32_t exp  = (bits >> 10) & 0x1fu;
    uint32_t mant       = bits & 0x3ffu;
    uint32_t f;
    if (exp == 0x1f) {
        f = sign | 0x7f800000u | (mant << 13);
    } else if (exp == 0) {
        if (mant == 0) {
            f = sign;
        } else {  // subnormal: normalise
            int e = -1;
            do {
                ++e;
                mant <<= 1;
            } while (!(mant & 0x400u));
            f = sign | static_cast<uint32_t>(127 - 15 - e) << 23 | (mant & 0x3ffu) << 13;
        }
    } else {
        f = sign | (exp + 112) << 23 | mant << 13;
    }
    float out;
    std::memcpy(&out, &f, sizeof out);
    return out;
}

}  // namespace phasefusion::io
