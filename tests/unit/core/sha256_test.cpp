// SHA-256 against the FIPS 180-2 example vectors, lengths around the padding boundaries (55/56 and
// 119/120 bytes need an extra block), incremental updates in uneven chunks, and sha256_file.
#include "core/sha256.h"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "core/error.h"
#include "support/temp_dir.h"

namespace phasefusion {
namespace {

TEST(Sha256, FipsExampleVectors) {
    EXPECT_EQ(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
    EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
    EXPECT_EQ(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),  // 56 bytes
              "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
    EXPECT_EQ(sha256_hex("abcdefghbcdefghicdefghijdefghijkefghijklfghijklmghijklmnhijklmnoijklmnopjklmnopqklm"
                         "nopqrlmnopqrsmnopqrstnopqrstu"),  // 112 bytes
              "cf5b16a778af8380036ce59e7b0492370b249b11e8f07a51afac45037afee9d1");
}

TEST(Sha256, LengthsAroundThePaddingBoundaries) {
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
    for (const auto& [n, want] : cases) EXPECT_EQ(sha256_hex(std::string(n, 'x')), want) << n << " bytes";
}

TEST(Sha256, OneMillionAFedInUnevenChunks) {
    const char* want = "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0";
    const std::string block(5000, 'a');
    const size_t chunks[] = {1, 63, 64, 65, 0, 7, 1000, 127, 4093, 3};
    Sha256 s;
    size_t fed = 0;
    for (size_t i = 0; fed < 1000000; ++i) {
        const size_t n = std::min(chunks[i % std::size(chunks)], size_t{1000000} - fed);
        s.update(block.data(), n);
        fed += n;
    }
    EXPECT_EQ(s.hex(), want);
    EXPECT_EQ(sha256_hex(std::string(1000000, 'a')), want);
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
