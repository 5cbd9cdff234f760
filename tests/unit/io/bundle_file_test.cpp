#include "io/bundle_file.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>

#include "core/atomic_file.h"
#include "core/error.h"
#include "support/temp_dir.h"

namespace phasefusion::io {
namespace {

std::string u64_le(uint64_t v) {
    std::string s(8, '\0');
    for (int i = 0; i < 8; ++i) s[i] = static_cast<char>((v >> (8 * i)) & 0xFF);
    return s;
}

// A file from a hand-written header and data section.
std::string raw(const std::string& header, const std::string& data = "") {
    return u64_le(header.size()) + header + data;
}

const std::string kMeta = R"("__metadata__":{"format":"phasefusion-bundle","format_version":"1")";

std::string f32_bytes(std::initializer_list<float> v) {
    return std::string(reinterpret_cast<const char*>(std::data(v)), v.size() * sizeof(float));
}

std::string crc_of(std::string_view bytes) {
    return fmt::format("{:08x}", crc32(std::as_bytes(std::span(bytes.data(), bytes.size()))));
}

TEST(BundleFile, Crc32MatchesTheStandardCheckValue) {
    EXPECT_EQ(crc_of("123456789"), "cbf43926");
    EXPECT_EQ(crc_of(""), "00000000");
    EXPECT_EQ(crc_of(f32_bytes({1.f, 2.f})), "2e3fa576");  // Python: zlib.crc32(struct.pack('<2f', 1, 2))
}

// The bitwise definition (IEEE 802.3, reflected), against the library one on lengths and offsets
// that exercise its several-bytes-per-step paths and their tails.
TEST(BundleFile, Crc32EqualsTheBitwiseDefinition) {
    auto reference = [](std::string_view bytes) {
        uint32_t c = 0xFFFFFFFFu;
        for (char ch : bytes) {
            c ^= static_cast<uint8_t>(ch);
            for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
        }
        return c ^ 0xFFFFFFFFu;
    };
    std::string bytes(70000, '\0');
    uint32_t x = 12345;
    for (char& c : bytes) c = static_cast<char>((x = x * 1103515245u + 12345u) >> 24);
    for (size_t offset : {0, 1, 3, 7})
        for (size_t n : {0, 1, 2, 7, 8, 31, 32, 33, 255, 1000, 4097, 69990}) {
            const std::string_view v = std::string_view(bytes).substr(offset, n);
            EXPECT_EQ(crc32(std::as_bytes(std::span(v.data(), v.size()))), reference(v))
                << "offset " << offset << ", " << n << " bytes";
        }
}

TEST(BundleFile, DTypeNamesRoundTrip) {
    for (BundleDType d : {BundleDType::F32, BundleDType::F64, BundleDType::F16, BundleDType::I64,
                          BundleDType::I32, BundleDType::U8})
        EXPECT_EQ(parse_dtype(dtype_name(d)), d);
    EXPECT_EQ(dtype_size(BundleDType::F16), 2u);
    EXPECT_EQ(dtype_size(BundleDType::I64), 8u);
    EXPECT_FALSE(parse_dtype("BF16").has_value());
}

TEST(BundleFile, WriteThenReadRoundTripsSeveralDTypesBitExactly) {
    test::TempDir dir;
    std::vector<float> f = {
        -0.f, std::bit_cast<float>(0x7fc12345u), 1e-45f, std::numeric_limits<float>::infinity(), 3.25f, -7.f};
    double scalar   = M_PI;
    uint16_t half[] = {0x3c00, 0x0000, 0x7bff, 0x8001};
    int64_t i64[]   = {std::numeric_limits<int64_t>::min(), std::numeric_limits<int64_t>::max()};
    int32_t i32[]   = {1, -2, 3, -4, 5, 2147483647};
    std::string vocab("a\0b\xff\n", 5);

    BundleWriter w;
    w.set_json(R"({"pae":{"n_phases":8},"provenance":{"seed":7}})");
    w.set_metadata("training.step", "1200");
    w.add_f32("pae.w", {2, 3}, f);
    w.add("stats.scale", BundleDType::F64, {}, &scalar, sizeof scalar);
    w.add("half", BundleDType::F16, {4}, half, sizeof half);
    w.add_bytes("text.vocab", vocab);  // 5 bytes: the next tensors are unaligned, on purpose
    w.add("big", BundleDType::I64, {2}, i64, sizeof i64);
    w.add("empty", BundleDType::U8, {0}, nullptr, 0);
    w.add("ints", BundleDType::I32, {3, 1, 2}, i32, sizeof i32);
    w.add_f32("none", {0, 3}, {});
    w.write(dir / "m.pfb");

    BundleReader r = BundleReader::open(dir / "m.pfb");
    EXPECT_EQ(r.json(), R"({"pae":{"n_phases":8},"provenance":{"seed":7}})");
    EXPECT_EQ(r.metadata("training.step"), "1200");
    EXPECT_EQ(r.metadata("crc32.pae.w"),
              crc_of(f32_bytes({-0.f, std::bit_cast<float>(0x7fc12345u), 1e-45f,
                                std::numeric_limits<float>::infinity(), 3.25f, -7.f})));
    EXPECT_FALSE(r.metadata("nope").has_value());
    EXPECT_EQ(r.names(), (std::vector<std::string>{"pae.w", "stats.scale", "half", "text.vocab", "big",
                                                   "empty", "ints", "none"}));
    EXPECT_TRUE(r.has("big"));
    EXPECT_FALSE(r.has("bi"));

    std::vector<float> g = r.f32("pae.w", {2, 3});
    ASSERT_EQ(g.size(), f.size());
    for (size_t i = 0; i < f.size(); ++i)
        EXPECT_EQ(std::bit_cast<uint32_t>(g[i]), std::bit_cast<uint32_t>(f[i]));
    auto same = [&](std::string_view name, BundleDType dtype, std::vector<int64_t> shape, const void* p,
                    size_t n) {
        SCOPED_TRACE(std::string(name));
        BundleReader::TensorView t = r.tensor(name);
        EXPECT_EQ(t.dtype, dtype);
        EXPECT_EQ(t.shape, shape);
        ASSERT_EQ(t.data.size(), n);
        if (n > 0) {
            EXPECT_EQ(std::memcmp(t.data.data(), p, n), 0);
        }
    };
    same("stats.scale", BundleDType::F64, {}, &scalar, sizeof scalar);
    same("half", BundleDType::F16, {4}, half, sizeof half);
    same("big", BundleDType::I64, {2}, i64, sizeof i64);
    same("empty", BundleDType::U8, {0}, nullptr, 0);
    same("ints", BundleDType::I32, {3, 1, 2}, i32, sizeof i32);
    EXPECT_EQ(r.bytes("text.vocab"), vocab);
    EXPECT_TRUE(r.f32("none", {0, 3}).empty());

    // The file is exactly serialize(), and its data section starts 8-aligned.
    std::string file = read_file(dir / "m.pfb");
    EXPECT_EQ(file, w.serialize());
    uint64_t n = 0;
    std::memcpy(&n, file.data(), 8);
    EXPECT_EQ((8 + n) % 8, 0u);
    EXPECT_EQ(file.size() - 8 - n, 24u + 8 + 8 + 5 + 16 + 0 + 24 + 0);
}

TEST(BundleFile, HeaderLayoutMatchesSafetensorsByteForByte) {
    BundleWriter w;
    w.set_json(R"({"a":1})");
    w.add_f32("w", {2}, std::vector<float>{1.f, 2.f});
    // 169 bytes of JSON + 7 spaces = 176 (0xb0), so the data starts at 184 = 23 * 8.
    const std::string json =
        R"({"__metadata__":{"format":"phasefusion-bundle","format_version":"1","phasefusion":"{\"a\":1}",)"
        R"("crc32.w":"2e3fa576"},"w":{"dtype":"F32","shape":[2],"data_offsets":[0,8]}})";
    ASSERT_EQ(json.size(), 169u);
    const std::string expected = std::string("\xb0\0\0\0\0\0\0\0", 8) + json + std::string(7, ' ') +
                                 std::string("\x00\x00\x80\x3f\x00\x00\x00\x40", 8);
    EXPECT_EQ(w.serialize(), expected);
    EXPECT_EQ(BundleReader::parse(expected, "tiny.pfb").f32("w", {2}), (std::vector<float>{1.f, 2.f}));
}

TEST(BundleFile, AcceptsOtherOrdersAndUnknownKeys) {
    // Another writer (e.g. Python's safetensors) may list entries in any order and add fields;
    // unknown metadata keys are ignored. names() follows the data order.
    std::string a = f32_bytes({1.f}), b = f32_bytes({2.f, 3.f});
    std::string header = "{" + kMeta + R"(,"future.key":"x","crc32.a":")" + crc_of(a) + R"(","crc32.b":")" +
                         crc_of(b) +
                         R"("},"b":{"dtype":"F32","shape":[2],"data_offsets":[4,12],"extra":1},)" +
                         R"("a":{"dtype":"F32","shape":[1],"data_offsets":[0,4]}})";
    BundleReader r = BundleReader::parse(raw(header, a + b), "other.safetensors");
    EXPECT_EQ(r.names(), (std::vector<std::string>{"a", "b"}));
    EXPECT_EQ(r.f32("b", {-1}), (std::vector<float>{2.f, 3.f}));
    EXPECT_EQ(r.json(), "{}");
    EXPECT_EQ(r.metadata("future.key"), "x");
}

struct BadCase {
    std::string what, bytes, field, message;
};

TEST(BundleFile, EveryValidationErrorNamesTheFileAndField) {
    auto e1 = [](const std::string& entry, const std::string& data = "") {  // one entry "w"
        return raw("{" + kMeta + "}," + entry + "}", data);
    };
    const std::string d4             = f32_bytes({1.f});
    const std::vector<BadCase> cases = {
        {"short file", "\x01\x02\x03", "header", "8-byte header length"},
        {"huge header", u64_le(100'000'001) + "{}", "header", "exceeds the 100000000-byte limit"},
        {"header past end", u64_le(100) + "{}", "header", "larger than the rest of the file"},
        {"not JSON", raw(R"({"a":)"), "header", "not valid JSON"},
        {"bad UTF-8", raw("{\"\xff\":1}"), "header", "not valid JSON"},
        {"not an object", raw("[1, 2]"), "header", "not a JSON object"},
        {"metadata not an object", raw(R"({"__metadata__":[1]})"), "__metadata__", "expected an object"},
        {"metadata value not a string", raw(R"({"__metadata__":{"format":1}})"), "__metadata__.format",
         "must be strings"},
        {"plain safetensors", raw(R"({"w":{"dtype":"F32","shape":[1],"data_offsets":[0,4]}})", d4),
         "__metadata__.format", "not a PhaseFusion bundle"},
        {"other format", raw(R"({"__metadata__":{"format":"gguf","format_version":"1"}})"),
         "__metadata__.format", "format is 'gguf'"},
        {"newer version", raw(R"({"__metadata__":{"format":"phasefusion-bundle","format_version":"2"}})"),
         "__metadata__.format_version", "written by a newer PhaseFusion; upgrade"},
        {"bad version", raw(R"({"__metadata__":{"format":"phasefusion-bundle","format_version":"1a"}})"),
         "__metadata__.format_version", "bad format version '1a'"},
        {"entry not an object", e1(R"("w":3)"), "entry w", "expected an object"},
        {"no dtype", e1(R"("w":{"shape":[1],"data_offsets":[0,4]})", d4), "entry w", "missing 'dtype'"},
        {"no shape", e1(R"("w":{"dtype":"F32","data_offsets":[0,4]})", d4), "entry w", "missing 'shape'"},
        {"no offsets", e1(R"("w":{"dtype":"F32","shape":[1]})", d4), "entry w", "missing 'data_offsets'"},
        {"unknown dtype", e1(R"("w":{"dtype":"BF16","shape":[2],"data_offsets":[0,4]})", d4), "entry w",
         "unknown dtype 'BF16'"},
        {"negative shape", e1(R"("w":{"dtype":"F32","shape":[-1],"data_offsets":[0,4]})", d4), "entry w",
         "negative size"},
        {"fractional shape", e1(R"("w":{"dtype":"F32","shape":[1.5],"data_offsets":[0,4]})", d4), "entry w",
         "non-integer"},
        {"overflowing shape",
         e1(R"("w":{"dtype":"F32","shape":[4294967296,4294967296],"data_offsets":[0,4]})", d4), "entry w",
         "too large"},
        {"dimension beyond int64",
         e1(R"("w":{"dtype":"U8","shape":[18446744073709551615],"data_offsets":[0,4]})", d4), "entry w",
         "too large"},
        {"length mismatch", e1(R"("w":{"dtype":"F32","shape":[2],"data_offsets":[0,4]})", d4), "entry w",
         "needs 8 bytes, data_offsets give 4"},
        {"bad offsets", e1(R"("w":{"dtype":"F32","shape":[1],"data_offsets":[0]})", d4), "entry w",
         "must be [begin, end]"},
        {"offsets past the data", e1(R"("w":{"dtype":"F32","shape":[1],"data_offsets":[0,4]})"), "entry w",
         "outside the data section (0 bytes)"},
        {"reversed offsets", e1(R"("w":{"dtype":"F32","shape":[1],"data_offsets":[4,0]})", d4 + d4),
         "entry w", "outside the data section"},
        {"overlap",
         raw("{" + kMeta + R"(},"a":{"dtype":"F32","shape":[2],"data_offsets":[0,8]},)" +
                 R"("b":{"dtype":"F32","shape":[1],"data_offsets":[4,8]}})",
             d4 + d4),
         "entry b", "overlaps entry a"},
        {"hole",
         raw("{" + kMeta + R"(},"a":{"dtype":"F32","shape":[1],"data_offsets":[0,4]},)" +
                 R"("b":{"dtype":"F32","shape":[1],"data_offsets":[8,12]}})",
             d4 + d4 + d4),
         "entry b", "hole of 4 bytes"},
        {"data longer than entries", e1(R"("w":{"dtype":"F32","shape":[1],"data_offsets":[0,4]})", d4 + d4),
         "header", "data section is 8 bytes but the entries end at 4"},
        {"no checksum", e1(R"("w":{"dtype":"F32","shape":[1],"data_offsets":[0,4]})", d4), "entry w",
         "no checksum (crc32.w)"},
        {"bad checksum text",
         raw("{" + kMeta + R"(,"crc32.w":"zz"},"w":{"dtype":"F32","shape":[1],"data_offsets":[0,4]}})", d4),
         "entry w", "bad checksum 'zz'"},
    };
    test::TempDir dir;
    for (const BadCase& c : cases) {
        SCOPED_TRACE(c.what);
        const auto path = dir / "bad.pfb";
        write_file_atomic(path, c.bytes);
        try {
            BundleReader::open(path);
            ADD_FAILURE() << "accepted";
        } catch (const Error& e) {
            EXPECT_EQ(e.kind(), ErrorKind::BadInput) << e.what();
            EXPECT_EQ(e.where().file, path.string());
            EXPECT_EQ(e.where().field, c.field) << e.what();
            EXPECT_NE(e.message().find(c.message), std::string::npos) << e.what();
        }
    }
}

TEST(BundleFile, FlippedDataByteIsCaughtByChecksum) {
    BundleWriter w;
    w.add_f32("a", {2}, std::vector<float>{1.f, 2.f});
    w.add_f32("b", {1}, std::vector<float>{3.f});
    std::string bytes = w.serialize();
    ASSERT_NO_THROW(BundleReader::parse(bytes, "ok.pfb"));
    bytes[bytes.size() - 5] ^= 0x01;  // the last byte of "a"
    try {
        BundleReader::parse(bytes, "flip.pfb");
        FAIL() << "accepted a corrupt bundle";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::BadInput);
        EXPECT_EQ(e.where().file, "flip.pfb");
        EXPECT_EQ(e.where().field, "entry a");
        EXPECT_EQ(e.message(), "entry a is corrupt (checksum)");
    }
}

TEST(BundleFile, F32ReportsShapeDTypeAndMissingEntries) {
    BundleWriter w;
    w.add_f32("phase.encoder.conv1.weight", {64, 63, 61}, std::vector<float>(64 * 63 * 61));
    int32_t ids[] = {1, 2};
    w.add("ids", BundleDType::I32, {2}, ids, sizeof ids);
    BundleReader r = BundleReader::parse(w.serialize(), "models/x.pfb");
    try {
        r.f32("phase.encoder.conv1.weight", {64, 66, 61});
        FAIL() << "accepted a wrong shape";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::BadInput);
        EXPECT_EQ(e.message(), "expected [64, 66, 61], got [64, 63, 61]");
        EXPECT_STREQ(
            e.what(),
            "models/x.pfb: entry phase.encoder.conv1.weight: expected [64, 66, 61], got [64, 63, 61]");
    }
    EXPECT_EQ(r.f32("phase.encoder.conv1.weight", {-1, 63, -1}).size(), 64u * 63 * 61);
    auto message_of = [&](auto&& f) {
        try {
            f();
        } catch (const Error& e) {
            EXPECT_EQ(e.kind(), ErrorKind::BadInput);
            return std::string(e.what());
        }
        return std::string("no error");
    };
    EXPECT_EQ(message_of([&] {
                  r.f32("phase.encoder.conv1.weight", {64, 63});
              }),
              "models/x.pfb: entry phase.encoder.conv1.weight: expected [64, 63], got [64, 63, 61]");
    EXPECT_EQ(message_of([&] { r.f32("ids", {2}); }), "models/x.pfb: entry ids: expected dtype F32, got I32");
    EXPECT_EQ(message_of([&] { r.f32("pae.missing", {2}); }),
              "models/x.pfb: entry pae.missing: missing from the bundle");
    EXPECT_EQ(message_of([&] { r.tensor("nope"); }), "models/x.pfb: entry nope: missing from the bundle");
    EXPECT_EQ(message_of([&] { r.bytes("ids"); }), "models/x.pfb: entry ids: expected U8 [n], got I32 [2]");
}

// add_f16 stores half precision (2 bytes a value, dtype F16) and f32() widens it back: every value
// within half a half-ulp, i.e. |got - v| <= 2^-11 |v| in the normal half range.
TEST(BundleFile, F16EntriesReadBackAsF32WithinHalfPrecision) {
    test::TempDir dir;
    const std::vector<float> v = {0.1f, -3.14159265f, 1000.5f,   1e-3f,      -7.5e-5f,  60000.f,
                                  1.f,  -0.f,         0.333333f, 12345.678f, 2.f / 3.f, -1e-4f};
    BundleWriter w;
    w.add_f16("pae.w", {3, 4}, v);
    w.add_f32("pae.b", {2}, std::vector<float>{0.1f, 0.2f});
    w.write(dir / "h.pfb");

    BundleReader r             = BundleReader::open(dir / "h.pfb");
    BundleReader::TensorView t = r.tensor("pae.w");
    EXPECT_EQ(t.dtype, BundleDType::F16);
    EXPECT_EQ(t.shape, (std::vector<int64_t>{3, 4}));
    EXPECT_EQ(t.data.size(), v.size() * 2);
    EXPECT_EQ(r.tensor("pae.b").dtype, BundleDType::F32);

    std::vector<float> got = r.f32("pae.w", {3, -1});
    ASSERT_EQ(got.size(), v.size());
    const double kRel = std::ldexp(1.0, -11);
    for (size_t i = 0; i < v.size(); ++i) {
        EXPECT_LE(std::abs(static_cast<double>(got[i]) - v[i]), kRel * std::abs(v[i])) << i << ": " << v[i];
        EXPECT_EQ(std::signbit(got[i]), std::signbit(v[i])) << i;
    }
    // Values a half holds exactly come back bit for bit; 0.1f does not (0x2e66 = 0.0999755859375).
    EXPECT_EQ(got[6], 1.f);
    EXPECT_EQ(got[2], 1000.5f);
    EXPECT_EQ(got[0], 0.0999755859375f);
    EXPECT_NE(got[0], 0.1f);
    // The stored bytes are the little-endian half patterns.
    uint16_t first = 0;
    std::memcpy(&first, t.data.data(), 2);
    EXPECT_EQ(first, 0x2e66);
}

// open() reads the file into memory of its own (huge pages or a read-only mapping); parse() owns a
// string. Both give the same reader, file_bytes() is the file, and copies keep the bytes alive after
// the original (and the file on disk) are gone.
TEST(BundleFile, OpenedAndParsedReadersAgreeAndCopiesOutliveTheOriginal) {
    test::TempDir dir;
    std::vector<float> big(10007);  // the bulk F16 path and its tail
    for (size_t i = 0; i < big.size(); ++i) big[i] = static_cast<float>(i % 977) * 0.125f - 50.f;
    BundleWriter w;
    w.set_json(R"({"kind":"test"})");
    w.add_bytes("odd", "xyz");  // the next entry starts unaligned
    w.add_f16("big", {static_cast<int64_t>(big.size())}, big);
    w.add_f32("small", {2}, std::vector<float>{1.5f, -2.f});
    w.write(dir / "m.pfb");
    const std::string file = read_file(dir / "m.pfb");

    std::optional<BundleReader> copy;
    {
        const BundleReader opened = BundleReader::open(dir / "m.pfb");
        const BundleReader parsed = BundleReader::parse(file, "m.pfb");
        EXPECT_EQ(opened.file_bytes(), file);
        EXPECT_EQ(parsed.file_bytes(), file);
        EXPECT_NE(static_cast<const void*>(opened.file_bytes().data()),
                  static_cast<const void*>(file.data()));
        EXPECT_EQ(opened.f32("big", {-1}), parsed.f32("big", {-1}));
        EXPECT_EQ(opened.f32("big", {-1}), big);  // multiples of 1/8 below 2048 are exact halves
        std::vector<float> into(big.size());
        opened.f32_into("big", {-1}, into);
        EXPECT_EQ(into, big);
        EXPECT_EQ(opened.f32_size("big", {-1}), big.size());
        copy = opened;
    }
    std::filesystem::remove(dir / "m.pfb");
    BundleReader moved = std::move(*copy);
    copy.reset();
    EXPECT_EQ(moved.file_bytes(), file);
    EXPECT_EQ(moved.json(), R"({"kind":"test"})");
    EXPECT_EQ(moved.bytes("odd"), "xyz");
    EXPECT_EQ(moved.f32("small", {2}), (std::vector<float>{1.5f, -2.f}));
    EXPECT_EQ(moved.source(), (dir / "m.pfb").string());

    // An empty file is read as a stream, with the same error as before.
    write_file_atomic(dir / "empty.pfb", "");
    try {
        BundleReader::open(dir / "empty.pfb");
        FAIL() << "accepted an empty file";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::BadInput);
        EXPECT_EQ(e.where().field, "header");
    }
    EXPECT_THROW(BundleReader::open(dir / "missing.pfb"), Error);
}

TEST(BundleFile, WriterRejectsProgrammingErrors) {
    auto kind_of = [](auto&& f) {
        try {
            f();
        } catch (const Error& e) {
            return e.kind();
        }
        return ErrorKind::Cancelled;  // i.e. nothing thrown
    };
    BundleWriter w;
    w.add_f32("a", {1}, std::vector<float>{1.f});
    std::vector<float> two = {1.f, 2.f};
    EXPECT_EQ(kind_of([&] { w.add_f32("a", {1}, std::vector<float>{1.f}); }), ErrorKind::Internal);
    EXPECT_EQ(kind_of([&] { w.add_f32("__metadata__", {2}, two); }), ErrorKind::Internal);
    EXPECT_EQ(kind_of([&] { w.add_f32("__x", {2}, two); }), ErrorKind::Internal);
    EXPECT_EQ(kind_of([&] { w.add_f32("", {2}, two); }), ErrorKind::Internal);
    EXPECT_EQ(kind_of([&] { w.add_f32("b", {3}, two); }), ErrorKind::Internal);
    EXPECT_EQ(kind_of([&] { w.add_f32("b", {-2}, two); }), ErrorKind::Internal);
    EXPECT_EQ(kind_of([&] { w.add("b", BundleDType::F16, {2}, two.data(), 8); }), ErrorKind::Internal);
    EXPECT_EQ(kind_of([&] { w.set_metadata("format", "x"); }), ErrorKind::Internal);
    EXPECT_EQ(kind_of([&] { w.set_metadata("crc32.a", "0"); }), ErrorKind::Internal);
    EXPECT_EQ(kind_of([&] { w.set_json("{oops"); }), ErrorKind::Internal);
    EXPECT_EQ(BundleReader::parse(w.serialize(), "w.pfb").names(), (std::vector<std::string>{"a"}));
}

TEST(BundleFile, FailedWriteLeavesNoFileBehind) {
    test::TempDir dir;
    BundleWriter good;
    good.add_f32("a", {1}, std::vector<float>{1.f});
    good.write(dir / "m.pfb");

    // Throws while encoding (invalid UTF-8 name): the old bundle stays, nothing else appears.
    BundleWriter bad;
    bad.add_f32("\xff", {1}, std::vector<float>{2.f});
    EXPECT_THROW(bad.write(dir / "m.pfb"), Error);
    EXPECT_EQ(test::count_entries(dir.path()), 1u);
    EXPECT_EQ(BundleReader::open(dir / "m.pfb").f32("a", {1}), (std::vector<float>{1.f}));

    // Throws after the temporary was written (the rename onto a folder fails): it is removed.
    std::filesystem::create_directory(dir / "sub");
    try {
        good.write(dir / "sub");
        FAIL() << "wrote over a folder";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Io) << e.what();
    }
    EXPECT_EQ(test::count_entries(dir.path()), 2u);
    EXPECT_TRUE(std::filesystem::is_empty(dir / "sub"));
    EXPECT_THROW(good.write(dir / "missing" / "m.pfb"), Error);
    EXPECT_EQ(test::count_entries(dir.path()), 2u);
}

}  // namespace
}  // namespace phasefusion::io
