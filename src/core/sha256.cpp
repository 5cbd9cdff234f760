#include "core/sha256.h"

#include <algorithm>
#include <cstring>
#include <fstream>
#include <vector>

#include "core/error.h"

#if defined(__x86_64__) || defined(__i386__)
#include <cpuid.h>
#include <immintrin.h>
#define PF_SHA256_X86 1
#else
#define PF_SHA256_X86 0
#endif

namespace phasefusion {

namespace {

constexpr uint32_t kRound[64] = {
    0x428a2f98, 0x71374491, 0xb5c0fbcf, 0xe9b5dba5, 0x3956c25b, 0x59f111f1, 0x923f82a4, 0xab1c5ed5,
    0xd807aa98, 0x12835b01, 0x243185be, 0x550c7dc3, 0x72be5d74, 0x80deb1fe, 0x9bdc06a7, 0xc19bf174,
    0xe49b69c1, 0xefbe4786, 0x0fc19dc6, 0x240ca1cc, 0x2de92c6f, 0x4a7484aa, 0x5cb0a9dc, 0x76f988da,
    0x983e5152, 0xa831c66d, 0xb00327c8, 0xbf597fc7, 0xc6e00bf3, 0xd5a79147, 0x06ca6351, 0x14292967,
    0x27b70a85, 0x2e1b2138, 0x4d2c6dfc, 0x53380d13, 0x650a7354, 0x766a0abb, 0x81c2c92e, 0x92722c85,
    0xa2bfe8a1, 0xa81a664b, 0xc24b8b70, 0xc76c51a3, 0xd192e819, 0xd6990624, 0xf40e3585, 0x106aa070,
    0x19a4c116, 0x1e376c08, 0x2748774c, 0x34b0bcb5, 0x391c0cb3, 0x4ed8aa4a, 0x5b9cca4f, 0x682e6ff3,
    0x748f82ee, 0x78a5636f, 0x84c87814, 0x8cc70208, 0x90befffa, 0xa4506ceb, 0xbef9a3f7, 0xc67178f2};

constexpr uint32_t rotr(uint32_t x, int n) {
    return (x >> n) | (x << (32 - n));
}

// One block of the portable compression function. Not inlined into the loop over a file's blocks:
// WebAssembly engines move a function to their optimising tier between calls, never during one, so
// a 16 MB model hashed in one call would run entirely in the baseline tier (0.5 s, against 0.1 s).
__attribute__((noinline)) void compress_portable(uint32_t* state, const uint8_t* p) {
    uint32_t w[64];
    for (int i = 0; i < 16; ++i)
        w[i] = static_cast<uint32_t>(p[4 * i]) << 24 | static_cast<uint32_t>(p[4 * i + 1]) << 16 |
               static_cast<uint32_t>(p[4 * i + 2]) << 8 | static_cast<uint32_t>(p[4 * i + 3]);
    for (int i = 16; i < 64; ++i) {
        const uint32_t s0 = rotr(w[i - 15], 7) ^ rotr(w[i - 15], 18) ^ (w[i - 15] >> 3);
        const uint32_t s1 = rotr(w[i - 2], 17) ^ rotr(w[i - 2], 19) ^ (w[i - 2] >> 10);
        w[i]              = w[i - 16] + s0 + w[i - 7] + s1;
    }
    uint32_t a = state[0], b = state[1], c = state[2], d = state[3], e = state[4], f = state[5], g = state[6],
             h = state[7];
    for (int i = 0; i < 64; ++i) {
        const uint32_t t1 =
            h + (rotr(e, 6) ^ rotr(e, 11) ^ rotr(e, 25)) + ((e & f) ^ (~e & g)) + kRound[i] + w[i];
        const uint32_t t2 = (rotr(a, 2) ^ rotr(a, 13) ^ rotr(a, 22)) + ((a & b) ^ (a & c) ^ (b & c));
        h                 = g;
        g                 = f;
        f                 = e;
        e                 = d + t1;
        d                 = c;
        c                 = b;
        b                 = a;
        a                 = t1 + t2;
    }
    state[0] += a;
    state[1] += b;
    state[2] += c;
    state[3] += d;
    state[4] += e;
    state[5] += f;
    state[6] += g;
    state[7] += h;
}

#if PF_SHA256_X86
// The SHA extensions (Intel SDM, SHA256RNDS2/MSG1/MSG2). sha256rnds2 does two rounds and wants
// the eight working variables split as {A, B, E, F} and {C, D, G, H}, A and C in the top lane
// (as 32-bit lanes from lane 0: {F, E, B, A} and {H, G, D, C}); its third operand holds W[t] + K[t]
// for the two rounds in its low lanes. sha256msg1 adds sigma0 of the next word to four words, and
// sha256msg2 adds sigma1 of the words two before, which completes the schedule
// W[t] = sigma1(W[t-2]) + W[t-7] + sigma0(W[t-15]) + W[t-16] four words at a time.
__attribute__((target("sha,sse4.1,ssse3"))) void compress_sha_ni(uint32_t* state, const uint8_t* p,
                                                                 size_t n_blocks) {
    // The state from {A, B, C, D}, {E, F, G, H} to the instructions' layout.
    const __m128i abcd = _mm_loadu_si128(reinterpret_cast<const __m128i*>(state));
    const __m128i efgh = _mm_loadu_si128(reinterpret_cast<const __m128i*>(state + 4));
    const __m128i badc = _mm_shuffle_epi32(abcd, 0xB1);      // {B, A, D, C}
    const __m128i hgfe = _mm_shuffle_epi32(efgh, 0x1B);      // {H, G, F, E}
    __m128i abef       = _mm_alignr_epi8(badc, hgfe, 8);     // {F, E, B, A}
    __m128i cdgh       = _mm_blend_epi16(hgfe, badc, 0xF0);  // {H, G, D, C}
    // Message words are big-endian: swap the bytes of each 32-bit lane.
    const __m128i swap = _mm_set_epi8(12, 13, 14, 15, 8, 9, 10, 11, 4, 5, 6, 7, 0, 1, 2, 3);

    for (size_t i_block = 0; i_block < n_blocks; ++i_block, p += 64) {
        const __m128i abef_in = abef, cdgh_in = cdgh;
        __m128i w[4];  // w[g % 4] = W[4g .. 4g+3]
        for (int g = 0; g < 4; ++g)
            w[g] = _mm_shuffle_epi8(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p + 16 * g)), swap);
#pragma GCC unroll 16
        for (int g = 0; g < 16; ++g) {
            __m128i& cur = w[g % 4];  // holds W[4g-16 ..] until replaced
            if (g >= 4) {
                const __m128i& prev1 = w[(g + 3) % 4];  // W[4g-4 ..]
                const __m128i& prev2 = w[(g + 2) % 4];  // W[4g-8 ..]
                // W[4g-16 ..] + sigma0(W[4g-15 ..]) + W[4g-7 ..], then + sigma1 of the words two before.
                const __m128i partial = _mm_add_epi32(_mm_sha256msg1_epu32(cur, w[(g + 1) % 4]),
                                                      _mm_alignr_epi8(prev1, prev2, 4));
                cur                   = _mm_sha256msg2_epu32(partial, prev1);
            }
            const __m128i wk =
                _mm_add_epi32(cur, _mm_loadu_si128(reinterpret_cast<const __m128i*>(kRound + 4 * g)));
            __m128i next = _mm_sha256rnds2_epu32(cdgh, abef, wk);
            cdgh         = abef;
            abef         = next;
            next         = _mm_sha256rnds2_epu32(cdgh, abef, _mm_shuffle_epi32(wk, 0x0E));
            cdgh         = abef;
            abef         = next;
        }
        abef = _mm_add_epi32(abef, abef_in);
        cdgh = _mm_add_epi32(cdgh, cdgh_in);
    }

    const __m128i abfe = _mm_shuffle_epi32(abef, 0x1B);  // {A, B, E, F}
    const __m128i ghcd = _mm_shuffle_epi32(cdgh, 0xB1);  // {G, H, C, D}
    _mm_storeu_si128(reinterpret_cast<__m128i*>(state), _mm_blend_epi16(abfe, ghcd, 0xF0));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(state + 4), _mm_alignr_epi8(ghcd, abfe, 8));
}

bool cpu_has_sha_ni() {
    unsigned eax = 0, ebx = 0, ecx = 0, edx = 0;
    if (!__get_cpuid(1, &eax, &ebx, &ecx, &edx)) return false;
    const bool ssse3 = ecx & (1u << 9), sse41 = ecx & (1u << 19);
    if (!__get_cpuid_count(7, 0, &eax, &ebx, &ecx, &edx)) return false;
    return ssse3 && sse41 && (ebx & (1u << 29));
}
#endif

}  // namespace

Sha256::Sha256(Backend backend)
    : h_{0x6a09e667, 0xbb67ae85, 0x3c6ef372, 0xa54ff53a, 0x510e527f, 0x9b05688c, 0x1f83d9ab, 0x5be0cd19},
      buf_{},
      use_sha_ni_(backend == Backend::Fastest && accelerated()) {}

bool Sha256::accelerated() {
#if PF_SHA256_X86
    static const bool has = cpu_has_sha_ni();
    return has;
#else
    return false;
#endif
}

void Sha256::blocks(const uint8_t* p, size_t n_blocks) {
#if PF_SHA256_X86
    if (use_sha_ni_) {
        compress_sha_ni(h_, p, n_blocks);
        return;
    }
#endif
    for (size_t i = 0; i < n_blocks; ++i) compress_portable(h_, p + 64 * i);
}

void Sha256::update(const void* data, size_t n) {
    auto p = static_cast<const uint8_t*>(data);
    total_ += n;
    if (n == 0) return;  // data may be null then
    if (buf_len_ > 0) {
        const size_t take = std::min(n, sizeof buf_ - buf_len_);
        std::memcpy(buf_ + buf_len_, p, take);
        buf_len_ += take;
        p += take;
        n -= take;
        if (buf_len_ < sizeof buf_) return;
        blocks(buf_, 1);
        buf_len_ = 0;
    }
    // Whole blocks straight from the input, the rest into the buffer.
    const size_t n_blocks = n / 64;
    if (n_blocks > 0) blocks(p, n_blocks);
    p += 64 * n_blocks;
    n -= 64 * n_blocks;
    if (n > 0) std::memcpy(buf_, p, n);
    buf_len_ = n;
}

std::string Sha256::hex() {
    const uint64_t bits = total_ * 8;
    const uint8_t one   = 0x80;
    update(&one, 1);
    const uint8_t zero = 0;
    while (buf_len_ != 56) update(&zero, 1);
    uint8_t len[8];
    for (int i = 0; i < 8; ++i) len[i] = static_cast<uint8_t>(bits >> (56 - 8 * i));
    update(len, 8);
    static const char* digits = "0123456789abcdef";
    std::string out;
    for (uint32_t v : h_)
        for (int s = 28; s >= 0; s -= 4) out += digits[(v >> s) & 0xf];
    return out;
}

std::string sha256_hex(std::string_view bytes) {
    Sha256 s;
    s.update(bytes);
    return s.hex();
}

std::string sha256_file(const std::filesystem::path& path) {
    // A folder opens as a stream on Linux and then reads as nothing: refuse it rather than hash it
    // as the empty file.
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec))
        throw Error(ErrorKind::Io, Where{path.string(), 0, ""}, "is a folder, not a file");
    std::ifstream in(path, std::ios::binary);
    if (!in.good()) throw Error(ErrorKind::Io, Where{path.string(), 0, ""}, "cannot open for reading");
    Sha256 s;
    std::vector<char> buf(1 << 16);
    while (in) {
        in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
        s.update(buf.data(), static_cast<size_t>(in.gcount()));
    }
    if (in.bad()) throw Error(ErrorKind::Io, Where{path.string(), 0, ""}, "read error");
    return s.hex();
}

}  // namespace phasefusion
