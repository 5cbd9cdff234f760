#include "io/motion_npy.h"

#include <cmath>

#include "core/error.h"
#include "io/npy.h"

namespace phasefusion::io {
namespace {

void expect_finite(const NpyArray& a, const std::filesystem::path& path, size_t row_size) {
    for (size_t i = 0; i < a.values.size(); ++i)
        PF_EXPECT_INPUT(std::isfinite(a.values[i]), (Where{path.string(), 0, "data"}),
                        "non-finite value {} at row {}, element {}", a.values[i], i / row_size, i % row_size);
}

// Integer arrays would convert silently (int64 joints become whole metres): refuse them the way
// parse_npy refuses other dtypes, naming the header field.
void expect_float_dtype(const NpyArray& a, const std::filesystem::path& path, const char* what) {
    if (a.dtype == NpyDType::Float32 || a.dtype == NpyDType::Float64) return;
    const char* name = a.dtype == NpyDType::Int64   ? "int64"
                       : a.dtype == NpyDType::Int32 ? "int32"
                                                    : "non-float";
    PF_FAIL_INPUT((Where{path.string(), 0, "descr"}), "dtype {}: {} must be float32 or float64", name, what);
}

}  // namespace

motion::JointPositions read_joints_npy(const std::filesystem::path& path, int n_joints) {
    NpyArray a =
        read_npy_shaped(path, {-1, n_joints, 3}, fmt::format("joint positions [T, {}, 3]", n_joints));
    expect_float_dtype(a, path, "joint positions");
    PF_EXPECT_INPUT(a.shape[0] >= 2, (Where{path.string(), 0, "shape"}), "need at least 2 frames, got {}",
                    a.shape[0]);
    expect_finite(a, path, static_cast<size_t>(n_joints) * 3);
    motion::JointPositions j(static_cast<int>(a.shape[0]), n_joints);
    j.xyz = std::move(a.values);
    return j;
}

motion::FeatureFrames read_features_npy(const std::filesystem::path& path, int dim) {
    NpyArray a = read_npy_shaped(path, {-1, dim}, fmt::format("features [T, {}]", dim));
    expect_float_dtype(a, path, "features");
    PF_EXPECT_INPUT(a.shape[0] >= 1, (Where{path.string(), 0, "shape"}), "no frames");
    expect_finite(a, path, static_cast<size_t>(dim));
    motion::FeatureFrames f(static_cast<int>(a.shape[0]), dim);
    for (size_t i = 0; i < a.values.size(); ++i) f.values[i] = static_cast<float>(a.values[i]);
    return f;
}

std::vector<motion::Vec3> read_offsets_npy(const std::filesystem::path& path, int n_joints) {
    NpyArray a = read_npy_shaped(path, {n_joints, 3}, fmt::format("offsets [{}, 3]", n_joints));
    expect_float_dtype(a, path, "offsets");
    expect_finite(a, path, 3);
    std::vector<motion::Vec3> out(n_joints);
    for (int j = 0; j < n_joints; ++j) out[j] = {a.values[j * 3], a.values[j * 3 + 1], a.values[j * 3 + 2]};
    return out;
}

void write_joints_npy(const std::filesystem::path& path, const motion::JointPositions& joints) {
    write_npy_f32(path,
                  {static_cast<size_t>(joints.n_frames), static_cast<size_t>(joints.n_joints), size_t{3}},
                  std::span<const double>(joints.xyz));
}

void write_features_npy(const std::filesystem::path& path, const motion::FeatureFrames& features) {
    write_npy_f32(path, {static_cast<size_t>(features.n_frames), static_cast<size_t>(features.dim)},
                  std::span<const float>(features.values));
}

}  // namespace phasefusion::io
