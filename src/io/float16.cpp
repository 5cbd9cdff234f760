#include "io/float16.h"

#include <cstring>

#if defined(__x86_64__) || defined(__i386__)
#include <cpuid.h>
#include <immintrin.h>
#define PF_FLOAT16_X86 1
#else
#define PF_FLOAT16_X86 0
#endif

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

namespace {

void half_to_float_scalar(const unsigned char* in, float* out, size_t n) {
    for (size_t i = 0; i < n; ++i) {
        uint16_t h;
        std::memcpy(&h, in + 2 * i, sizeof h);
        out[i] = half_to_float(h);
    }
}

#if PF_FLOAT16_X86
bool cpu_has_f16c() {
    unsigned eax = 0, ebx = 0, ecx = 0, edx = 0;
    if (!__get_cpuid(1, &eax, &ebx, &ecx, &edx)) return false;
    const bool f16c = ecx & (1u << 29), avx = ecx & (1u << 28), osxsave = ecx & (1u << 27);
    if (!(f16c && avx && osxsave)) return false;
    // The OS must save the YMM registers (XCR0 bits 1 and 2: SSE and AVX state).
    unsigned xcr0_lo = 0, xcr0_hi = 0;
    __asm__("xgetbv" : "=a"(xcr0_lo), "=d"(xcr0_hi) : "c"(0));
    return (xcr0_lo & 0x6u) == 0x6u;
}

__attribute__((target("f16c,avx"))) void half_to_float_f16c(const unsigned char* in, float* out, size_t n) {
    // vcvtph2ps quiets signalling NaNs (sets the top mantissa bit); half_to_float keeps the bits.
    // Such lanes (exponent 31, top mantissa bit clear, rest nonzero) are redone in scalar code: they
    // never occur in trained weights, so the check costs two compares per eight values.
    const __m128i exp_quiet = _mm_set1_epi16(0x7e00), exp_only = _mm_set1_epi16(0x7c00);
    const __m128i payload = _mm_set1_epi16(0x01ff), zero = _mm_setzero_si128();
    size_t i = 0;
    for (; i + 8 <= n; i += 8) {
        const __m128i h = _mm_loadu_si128(reinterpret_cast<const __m128i*>(in + 2 * i));
        _mm256_storeu_ps(out + i, _mm256_cvtph_ps(h));
        const __m128i signalling = _mm_andnot_si128(_mm_cmpeq_epi16(_mm_and_si128(h, payload), zero),
                                                    _mm_cmpeq_epi16(_mm_and_si128(h, exp_quiet), exp_only));
        if (_mm_movemask_epi8(signalling) != 0) half_to_float_scalar(in + 2 * i, out + i, 8);
    }
    half_to_float_scalar(in + 2 * i, out + i, n - i);
}
#endif

}  // namespace

void half_to_float(const void* in, float* out, size_t n) {
    const auto* bytes = static_cast<const unsigned char*>(in);
#if PF_FLOAT16_X86
    static const bool has_f16c = cpu_has_f16c();
    if (has_f16c) {
        half_to_float_f16c(bytes, out, n);
        return;
    }
#endif
    half_to_float_scalar(bytes, out, n);
}

}  // namespace phasefusion::io
