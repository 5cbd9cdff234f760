// SHA-256 against the FIPS 180-2 example vectors, lengths around the padding boundaries (55/56 and
// 119/120 bytes need an extra block), incremental updates in uneven chunks, and sha256_file; the
// vectors on both the portable code and the SHA extensions (where the CPU has them), and the two
// against each other on random inputs.
#include "core/sha256.h"

#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "core/error.h"
#include "support/temp_dir.h"

namespace phasefusion {
namespace {

using Backend = Sha256::Backend;

std::string hex_of(std::string_view bytes, Backend backend) {
    Sha256 s(backend);
    s.update(bytes);
    return s.hex();
}

// Portable always; Fastest is the SHA extensions where the CPU has them (else portable again).
class Sha256Backends : public ::testing::TestWithParam<Backend> {};

INSTANTIATE_TEST_SUITE_P(Sha256, Sha256Backends, ::testing::Values(Backend::Portable, Backend::Fastest),
                         [](const auto& param_info) {
                             return std::string(param_info.param == Backend::Portable ? "Portable"
                                                                                      : "Fastest");
                         });

TEST_P(Sha256Backends, FipsExampleVectors) {
    const Backend b = GetParam();
    EXPECT_EQ(hex_of("", b), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
    EXPECT_EQ(hex_of("abc", b), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
    EXPECT_EQ(hex_of("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq", b),  // 56 bytes
              "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
    EXPECT_EQ(hex_of("abcdefghbcdefghicdefghijdefghijkefghijklfghijklmghijklmnhijklmnoijklmnopjklmnopqklm"
                     "nopqrlmnopqrsmnopqrstnopqrstu",
                     b),  // 112 bytes
              "cf5b16a778af8380036ce59e7b0492370b249b11e8f07a51afac45037afee9d1");
    EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

TEST_P(Sha256Backends, LengthsAroundThePaddingBoundaries) {
    // Python: hashlib.sha256(b'x' * n).hexdigest()
    const std::pair<size_t, const char*> cases[] = {
        {55, "d5e285683cd4efc02d021a5c62014694958901005d6f71e89e0989fac77e4072"},
        {56, "04c26261370ee7541549d16dee320c723e3fd14671e66a099afe0a377c16888e"},
        {63, "75220b47218278e656f2013bb8f0c455a25eaf01e86c64924e9d48d89776d6f2"},
        {64, "7ce100971f64e7001e8fe5a51973ecdfe1ced42befe7ee8d5fd6219506b5393c"},
        {65, "9537c5fdf120482f7d58d25e9ed583f52c02b4e304ea814db1633ad565aed7e9"},
        {119, "000b48d4edf0fa7bee3c6236ecd2785baa5db4eeb8bb54341b029e0d9fa5fb0c"},
        {120, "13f05a0b594787f5ecd315edc96141bd3243203d1b7d4f0836f37308b276ba98"},
    };
    for (const auto& [n, want] : cases)
        EXPECT_EQ(hex_of(std::string(n, 'x'), GetParam()), want) << n << " bytes";
}

TEST_P(Sha256Backends, OneMillionAFedInUnevenChunks) {
    const char* want = "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0";
    const std::string block(5000, 'a');
    const size_t chunks[] = {1, 63, 64, 65, 0, 7, 1000, 127, 4093, 3};
    Sha256 s(GetParam());
    size_t fed = 0;
    for (size_t i = 0; fed < 1000000; ++i) {
        const size_t n = std::min(chunks[i % std::size(chunks)], size_t{1000000} - fed);
        s.update(block.data(), n);
        fed += n;
    }
    EXPECT_EQ(s.hex(), want);
    EXPECT_EQ(hex_of(std::string(1000000, 'a'), GetParam()), want);
}

TEST(Sha256, PortableAndAcceleratedAgreeOnRandomInputs) {
    if (!Sha256::accelerated()) GTEST_SKIP() << "this CPU has no SHA extensions";
    std::mt19937 rng(20240611);
    std::uniform_int_distribution<int> byte(0, 255), length(0, 5000);
    std::string bytes;
    for (int trial = 0; trial < 400; ++trial) {
        const size_t n = trial < 130 ? static_cast<size_t>(trial) : static_cast<size_t>(length(rng));
        bytes.resize(n);
        for (char& c : bytes) c = static_cast<char>(byte(rng));
        ASSERT_EQ(hex_of(bytes, Backend::Fastest), hex_of(bytes, Backend::Portable)) << n << " bytes";
    }
    // The same input fed in random pieces (buffered partial blocks between whole-block runs).
    bytes.resize(5000);
    for (char& c : bytes) c = static_cast<char>(byte(rng));
    Sha256 fast(Backend::Fastest), portable(Backend::Portable);
    for (size_t at = 0; at < bytes.size();) {
        const size_t n = std::min(bytes.size() - at, static_cast<size_t>(length(rng) % 300));
        fast.update(bytes.data() + at, n);
        portable.update(bytes.data() + at, n);
        at += n;
    }
    EXPECT_EQ(fast.hex(), portable.hex());
}

TEST(Sha256, ChunkedUpdatesEqualOneShotForEverySplitPoint) {
    std::string bytes;
    for (int i = 0; i < 200; ++i) bytes += static_cast<char>(i * 37 + 11);
    const std::string whole = sha256_hex(bytes);
    for (size_t cut = 0; cut <= bytes.size(); ++cut) {
        Sha256 s;
        s.update(std::string_view(bytes).substr(0, cut));
        s.update(std::string_view(bytes).substr(cut));
        EXPECT_EQ(s.hex(), whole) << "split at " << cut;
    }
}

TEST(Sha256, FileDigestEqualsTheDigestOfItsBytes) {
    test::TempDir dir;
    std::string bytes;
    for (int i = 0; i < 200000; ++i) bytes += static_cast<char>((i * 7919) >> 3);  // > one 64 KiB read
    bytes += std::string("\0\xff\n", 3);
    {
        std::ofstream out(dir / "model.pfb", std::ios::binary);
        out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    }
    EXPECT_EQ(sha256_file(dir / "model.pfb"), sha256_hex(bytes));
    { std::ofstream empty(dir / "empty.bin", std::ios::binary); }
    EXPECT_EQ(sha256_file(dir / "empty.bin"),
              "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
}

TEST(Sha256, MissingFileThrowsIoNamingThePath) {
    test::TempDir dir;
    const auto missing = dir / "no_such_model.pfb";
    try {
        sha256_file(missing);
        FAIL() << "hashed a missing file";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Io);
        EXPECT_EQ(e.where().file, missing.string());
        EXPECT_NE(std::string(e.what()).find(missing.string()), std::string::npos) << e.what();
    }
}

TEST(Sha256, AFolderIsNotHashedAsEmpty) {
    test::TempDir dir;
    try {
        const std::string digest = sha256_file(dir.path());
        FAIL() << "hashed a folder as " << digest;
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Io);
        EXPECT_EQ(e.where().file, dir.path().string());
    }
}

}  // namespace
}  // namespace phasefusion
