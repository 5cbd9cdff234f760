#include "io/npy.h"

#include <gtest/gtest.h>

#include <functional>

#include "core/atomic_file.h"
#include "core/error.h"
#include "io/motion_npy.h"
#include "support/shared_data.h"
#include "support/temp_dir.h"

namespace phasefusion::io {
namespace {

std::string npy_bytes(const std::string& dict, const std::string& data) {
    std::string d = dict;
    size_t total  = 10 + d.size() + 1;
    d.append((64 - total % 64) % 64, ' ');
    d += '\n';
    std::string out("\x93NUMPY\x01\x00", 8);
    out += static_cast<char>(d.size() & 0xff);
    out += static_cast<char>(d.size() >> 8);
    return out + d + data;
}

std::string f32(std::initializer_list<float> v) {
    return std::string(reinterpret_cast<const char*>(std::data(v)), v.size() * 4);
}

TEST(Npy, WriteThenReadRoundTrips) {
    test::TempDir dir;
    std::vector<float> v = {1.5f, -2.f, 3.25f, 0.f, 1e-7f, 7.f};
    write_npy_f32(dir / "a.npy", {2, 3}, std::span<const float>(v));
    NpyArray a = read_npy(dir / "a.npy");
    EXPECT_EQ(a.dtype, NpyDType::Float32);
    EXPECT_EQ(a.shape, (std::vector<size_t>{2, 3}));
    for (size_t i = 0; i < v.size(); ++i) EXPECT_EQ(a.values[i], v[i]);
    EXPECT_EQ(read_npy_header(dir / "a.npy").shape, a.shape);
    write_npy_f32(dir / "b.npy", {6}, std::span<const float>(v));
    EXPECT_EQ(read_npy(dir / "b.npy").shape, (std::vector<size_t>{6}));
    // The header is padded to 64 bytes like NumPy's.
    EXPECT_EQ(read_file(dir / "a.npy").size(), 128u + 24u);
}

TEST(Npy, ReadsRealGoldenFilesOfBothFloatTypes) {
    auto f = read_npy(test::shared_path("golden/hml3d/real000021_joints.npy"));
    EXPECT_EQ(f.dtype, NpyDType::Float32);
    EXPECT_EQ(f.shape, (std::vector<size_t>{180, 22, 3}));
    auto d = read_npy(test::shared_path("golden/hml3d/real000021_uniform.npy"));
    EXPECT_EQ(d.dtype, NpyDType::Float64);
    EXPECT_EQ(d.values.size(), 180u * 22 * 3);
}

TEST(Npy, BigEndianAndFloat64AndInt64) {
    std::string be("\x3f\xc0\x00\x00", 4);  // 1.5f big-endian
    auto a = parse_npy(npy_bytes("{'descr': '>f4', 'fortran_order': False, 'shape': (1,), }", be), "be.npy");
    EXPECT_EQ(a.values[0], 1.5);
    double x = -0.25;
    std::string d8(reinterpret_cast<const char*>(&x), 8);
    auto b = parse_npy(npy_bytes("{'descr': '<f8', 'fortran_order': False, 'shape': (1, 1), }", d8), "d.npy");
    EXPECT_EQ(b.values[0], -0.25);
    int64_t k = 42;
    std::string i8(reinterpret_cast<const char*>(&k), 8);
    EXPECT_EQ(
        parse_npy(npy_bytes("{'descr': '<i8', 'fortran_order': False, 'shape': (1,), }", i8), "i").values[0],
        42.0);
}

void expect_bad(const std::string& bytes, const std::string& field) {
    try {
        parse_npy(bytes, "bad.npy");
        FAIL() << "expected an error for field " << field;
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::BadInput);
        EXPECT_EQ(e.where().file, "bad.npy");
        EXPECT_EQ(e.where().field, field) << e.what();
    }
}

TEST(Npy, BrokenFilesNameTheField) {
    expect_bad("hello world", "magic");
    expect_bad(npy_bytes("{'descr': '<f4', 'fortran_order': True, 'shape': (2, 2), }", f32({1, 2, 3, 4})),
               "fortran_order");
    expect_bad(npy_bytes("{'descr': '<i2', 'fortran_order': False, 'shape': (2,), }", "abcd"), "descr");
    expect_bad(npy_bytes("{'descr': '|u1', 'fortran_order': False, 'shape': (2,), }", "ab"), "descr");
    expect_bad(npy_bytes("{'descr': '<f4', 'fortran_order': False, 'shape': (3,), }", f32({1, 2})), "data");
    expect_bad(npy_bytes("{'descr': '<f4', 'fortran_order': False, 'shape': (x,), }", f32({1})), "shape");
    expect_bad(npy_bytes("{'fortran_order': False, 'shape': (1,), }", f32({1})), "descr");
    expect_bad(npy_bytes("{'descr': '<f4', 'fortran_order': False, 'shape': (99999999999, 99999999999), }",
                         f32({1})),
               "shape");
    std::string header = npy_bytes("{'descr': '<f4', 'fortran_order': False, 'shape': (1,), }", f32({1}));
    expect_bad(header.substr(0, 20), "header");
}

TEST(MotionNpy, ShapeAndFinitenessChecksNameTheFile) {
    test::TempDir dir;
    std::vector<float> v(2 * 21 * 3, 0.f);
    write_npy_f32(dir / "j.npy", {2, 21, 3}, std::span<const float>(v));
    EXPECT_NO_THROW(read_joints_npy(dir / "j.npy", 21));
    try {
        read_joints_npy(dir / "j.npy", 22);
        FAIL();
    } catch (const Error& e) {
        EXPECT_NE(
            std::string(e.what()).find("j.npy: shape: expected joint positions [T, 22, 3], got [2, 21, 3]"),
            std::string::npos)
            << e.what();
    }
    v[5] = std::numeric_limits<float>::quiet_NaN();
    write_npy_f32(dir / "n.npy", {2, 21, 3}, std::span<const float>(v));
    EXPECT_THROW(read_joints_npy(dir / "n.npy", 21), Error);
}

// Integer npy files convert to double silently in read_npy; the motion readers refuse them (an
// int64 joints file is whole metres, never what was meant), naming the file, the field and the
// dtype, and still take both float types.
TEST(MotionNpy, IntegerDTypesAreRefusedNamingTheFileAndDType) {
    test::TempDir dir;
    auto write = [&](const std::string& name, const std::string& descr, const std::string& shape,
                     size_t n_values, size_t item) {
        auto p = dir / name;
        write_file_atomic(
            p, npy_bytes("{'descr': '" + descr + "', 'fortran_order': False, 'shape': " + shape + ", }",
                         std::string(n_values * item, '\0')));
        return p;
    };
    struct Case {
        std::filesystem::path path;
        std::string dtype, what;
        std::function<void()> read;
    };
    const auto j64                = write("j64.npy", "<i8", "(2, 21, 3)", 2 * 21 * 3, 8);
    const auto j32                = write("j32.npy", "<i4", "(2, 21, 3)", 2 * 21 * 3, 4);
    const auto f64                = write("f64.npy", "<i8", "(3, 263)", 3 * 263, 8);
    const auto o32                = write("o32.npy", "<i4", "(21, 3)", 21 * 3, 4);
    const std::vector<Case> cases = {
        {j64, "int64", "joint positions", [&] { read_joints_npy(j64, 21); }},
        {j32, "int32", "joint positions", [&] { read_joints_npy(j32, 21); }},
        {f64, "int64", "features", [&] { read_features_npy(f64, 263); }},
        {o32, "int32", "offsets", [&] { read_offsets_npy(o32, 21); }},
    };
    for (const auto& c : cases) {
        SCOPED_TRACE(c.path.string());
        try {
            c.read();
            ADD_FAILURE() << "accepted an " << c.dtype << " array";
        } catch (const Error& e) {
            EXPECT_EQ(e.kind(), ErrorKind::BadInput);
            EXPECT_EQ(e.where().file, c.path.string());
            EXPECT_EQ(e.where().field, "descr");
            EXPECT_EQ(e.message(), "dtype " + c.dtype + ": " + c.what + " must be float32 or float64");
        }
    }
    // Both float types are still read, with their values.
    double d[6] = {0.5, -1.25, 2, 3, 4, 5};
    write_file_atomic(dir / "d.npy",
                      npy_bytes("{'descr': '<f8', 'fortran_order': False, 'shape': (2, 1, 3), }",
                                std::string(reinterpret_cast<const char*>(d), sizeof d)));
    auto joints = read_joints_npy(dir / "d.npy", 1);
    EXPECT_EQ(joints.xyz, std::vector<double>(std::begin(d), std::end(d)));
    write_file_atomic(dir / "f.npy",
                      npy_bytes("{'descr': '<f4', 'fortran_order': False, 'shape': (2, 1, 3), }",
                                f32({0.5f, -1.25f, 2, 3, 4, 5})));
    EXPECT_EQ(read_joints_npy(dir / "f.npy", 1).xyz, std::vector<double>(std::begin(d), std::end(d)));
}

}  // namespace
}  // namespace phasefusion::io
