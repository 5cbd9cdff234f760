#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace phasefusion::io {

enum class NpyDType { Float32, Float64, Int64, Int32 };

// An .npy array read into memory. Values are converted to double whatever the stored dtype, so
// callers index one type; `dtype` tells what the file held. C order only.
struct NpyArray {
    NpyDType dtype = NpyDType::Float32;
    std::vector<size_t> shape;
    std::vector<double> values;  // row-major, product(shape) values

    size_t size() const;
};

// Reads NumPy format 1.0/2.0/3.0 files: little- or big-endian <f4 <f8 <i8 <i4, C order. Errors name
// the file and the header field (Fortran order, other dtypes, a bad header, truncated data).
NpyArray read_npy(const std::filesystem::path& path);

// The dtype and shape from the header alone (reads a few hundred bytes), with the file length
// checked against them: for listing large datasets quickly.
struct NpyHeader {
    NpyDType dtype = NpyDType::Float32;
    std::vector<size_t> shape;
};
NpyHeader read_npy_header(const std::filesystem::path& path);
NpyArray parse_npy(std::string_view bytes, const std::string& source_name);

// Also checks the number of dimensions (and, for entries >= 0 in `expected`, the sizes); the error
// names the file and what was expected, e.g. "expected shape [T, 22, 3], got [170, 263]".
NpyArray read_npy_shaped(const std::filesystem::path& path, const std::vector<long>& expected,
                         const std::string& what);

// Writes float32 (C order, little-endian, format 1.0) atomically.
void write_npy_f32(const std::filesystem::path& path, const std::vector<size_t>& shape,
                   std::span<const float> values);
void write_npy_f32(const std::filesystem::path& path, const std::vector<size_t>& shape,
                   std::span<const double> values);
std::string format_npy_f32(const std::vector<size_t>& shape, std::span<const float> values);

std::string shape_to_string(const std::vector<size_t>& shape);

}  // namespace phasefusion::io
