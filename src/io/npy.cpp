#include "io/npy.h"

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <numeric>

#include "core/atomic_file.h"
#include "core/error.h"

namespace phasefusion::io {
namespace {

constexpr std::string_view kMagic = "\x93NUMPY";
// A header larger than this is not a real npy file; refusing it bounds memory on garbage input.
constexpr size_t kMaxHeaderBytes = 1 << 20;

struct Header {
    std::string descr;
    bool fortran = false;
    std::vector<size_t> shape;
};

Where field(const std::string& source, const std::string& name) {
    return Where{source, 0, name};
}

std::string_view trim(std::string_view s) {
    while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\n')) s.remove_prefix(1);
    while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\n')) s.remove_suffix(1);
    return s;
}

// The header is a Python dict literal, e.g. {'descr': '<f4', 'fortran_order': False, 'shape': (3, 4), }.
// We accept exactly the three keys NumPy writes, in any order, with either quote character.
std::string_view value_of(std::string_view dict, std::string_view key, const std::string& source) {
    for (char quote : {'\'', '"'}) {
        std::string needle = std::string(1, quote) + std::string(key) + std::string(1, quote);
        size_t pos         = dict.find(needle);
        if (pos == std::string_view::npos) continue;
        pos = dict.find(':', pos + needle.size());
        PF_EXPECT_INPUT(pos != std::string_view::npos, field(source, std::string(key)),
                        "no ':' after the key");
        std::string_view rest = trim(dict.substr(pos + 1));
        size_t end;
        if (!rest.empty() && rest.front() == '(') {
            end = rest.find(')');
            PF_EXPECT_INPUT(end != std::string_view::npos, field(source, std::string(key)),
                            "unterminated tuple");
            return rest.substr(0, end + 1);
        }
        if (!rest.empty() && (rest.front() == '\'' || rest.front() == '"')) {
            end = rest.find(rest.front(), 1);
            PF_EXPECT_INPUT(end != std::string_view::npos, field(source, std::string(key)),
                            "unterminated string");
            return rest.substr(1, end - 1);
        }
        end = rest.find_first_of(",}");
        return trim(rest.substr(0, end));
    }
    PF_FAIL_INPUT(field(source, std::string(key)), "npy header has no '{}' key; is this a NumPy .npy file?",
                  key);
}

Header parse_header(std::string_view dict, const std::string& source) {
    Header h;
    h.descr             = std::string(value_of(dict, "descr", source));
    std::string_view fo = value_of(dict, "fortran_order", source);
    PF_EXPECT_INPUT(fo == "False" || fo == "True", field(source, "fortran_order"),
                    "expected True or False, got '{}'", fo);
    h.fortran = fo == "True";
    PF_EXPECT_INPUT(!h.fortran, field(source, "fortran_order"),
                    "Fortran-order arrays are not supported; save with np.ascontiguousarray(x)");
    std::string_view shape = value_of(dict, "shape", source);
    PF_EXPECT_INPUT(shape.size() >= 2 && shape.front() == '(' && shape.back() == ')', field(source, "shape"),
                    "expected a tuple, got '{}'", shape);
    shape = shape.substr(1, shape.size() - 2);
    while (!trim(shape).empty()) {
        size_t comma          = shape.find(',');
        std::string_view item = trim(shape.substr(0, comma));
        if (!item.empty()) {
            // 2^40, or less where size_t has 32 bits (the browser build), so that v * 10 cannot wrap.
            constexpr uint64_t kMaxDimension = std::min<uint64_t>(uint64_t{1} << 40, SIZE_MAX / 10);
            size_t v                         = 0;
            for (char c : item) {
                PF_EXPECT_INPUT(c >= '0' && c <= '9', field(source, "shape"), "bad dimension '{}'", item);
                PF_EXPECT_INPUT(v < kMaxDimension, field(source, "shape"), "dimension '{}' is too large",
                                item);
                v = v * 10 + static_cast<size_t>(c - '0');
            }
            h.shape.push_back(v);
        }
        if (comma == std::string_view::npos) break;
        shape.remove_prefix(comma + 1);
    }
    return h;
}

template <typename T>
T load(const char* p, bool swap) {
    T v;
    std::memcpy(&v, p, sizeof(T));
    if (swap) {
        unsigned char b[sizeof(T)];
        std::memcpy(b, &v, sizeof(T));
        for (size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
        std::memcpy(&v, b, sizeof(T));
    }
    return v;
}

}  // namespace

size_t NpyArray::size() const {
    return std::accumulate(shape.begin(), shape.end(), size_t{1}, std::multiplies<>());
}

std::string shape_to_string(const std::vector<size_t>& shape) {
    std::string s = "[";
    for (size_t i = 0; i < shape.size(); ++i) s += (i ? ", " : "") + std::to_string(shape[i]);
    return s + "]";
}

namespace {

struct ParsedHeader {
    NpyHeader header;
    bool swap         = false;
    size_t item       = 4;
    size_t data_start = 0;
    size_t n_values   = 0;
};

// Parses magic, version and header dict from the start of a file; `file_size` bounds the shape.
ParsedHeader parse_prefix(std::string_view bytes, size_t file_size, const std::string& source) {
    PF_EXPECT_INPUT(bytes.size() >= 10 && bytes.substr(0, 6) == kMagic, field(source, "magic"),
                    "not a NumPy .npy file (no \\x93NUMPY magic)");
    auto major = static_cast<unsigned char>(bytes[6]);
    size_t header_len, header_start;
    if (major == 1) {
        header_len   = static_cast<unsigned char>(bytes[8]) | (static_cast<unsigned char>(bytes[9]) << 8);
        header_start = 10;
    } else if (major == 2 || major == 3) {
        PF_EXPECT_INPUT(bytes.size() >= 12, field(source, "header"), "truncated header");
        header_len = 0;
        for (int i = 3; i >= 0; --i)
            header_len = (header_len << 8) | static_cast<unsigned char>(bytes[8 + i]);
        header_start = 12;
    } else {
        PF_FAIL_INPUT(field(source, "version"), "unsupported .npy format version {}", major);
    }
    PF_EXPECT_INPUT(header_len <= kMaxHeaderBytes && header_start + header_len <= bytes.size(),
                    field(source, "header"), "truncated or oversized header ({} bytes)", header_len);
    Header h = parse_header(bytes.substr(header_start, header_len), source);

    ParsedHeader out;
    out.header.shape   = h.shape;
    std::string_view d = h.descr;
    PF_EXPECT_INPUT(d.size() == 3 && (d[0] == '<' || d[0] == '>' || d[0] == '|' || d[0] == '='),
                    field(source, "descr"),
                    "unsupported dtype '{}'; expected float32, float64, int32 or int64", d);
    bool big              = d[0] == '>';
    out.swap              = big == (std::endian::native == std::endian::little);
    std::string_view code = d.substr(1);
    if (code == "f4")
        out.header.dtype = NpyDType::Float32, out.item = 4;
    else if (code == "f8")
        out.header.dtype = NpyDType::Float64, out.item = 8;
    else if (code == "i8")
        out.header.dtype = NpyDType::Int64, out.item = 8;
    else if (code == "i4")
        out.header.dtype = NpyDType::Int32, out.item = 4;
    else
        PF_FAIL_INPUT(field(source, "descr"),
                      "unsupported dtype '{}'; expected float32, float64, int32 or int64", d);

    size_t n = 1;
    for (size_t dim : out.header.shape) {
        PF_EXPECT_INPUT(dim == 0 || n <= (file_size / out.item) / dim + 1, field(source, "shape"),
                        "shape {} needs more data than the file holds", shape_to_string(out.header.shape));
        n *= dim;
    }
    out.data_start = header_start + header_len;
    out.n_values   = n;
    PF_EXPECT_INPUT(file_size - out.data_start >= n * out.item, field(source, "data"),
                    "truncated data: shape {} needs {} bytes, the file has {}",
                    shape_to_string(out.header.shape), n * out.item, file_size - out.data_start);
    return out;
}

}  // namespace

NpyArray parse_npy(std::string_view bytes, const std::string& source) {
    ParsedHeader ph = parse_prefix(bytes, bytes.size(), source);
    NpyArray out;
    out.dtype         = ph.header.dtype;
    out.shape         = ph.header.shape;
    bool swap         = ph.swap;
    size_t item       = ph.item;
    size_t n          = ph.n_values;
    size_t data_start = ph.data_start;
    out.values.resize(n);
    const char* p = bytes.data() + data_start;
    for (size_t i = 0; i < n; ++i, p += item) {
        switch (out.dtype) {
            case NpyDType::Float32:
                out.values[i] = load<float>(p, swap);
                break;
            case NpyDType::Float64:
                out.values[i] = load<double>(p, swap);
                break;
            case NpyDType::Int64:
                out.values[i] = static_cast<double>(load<int64_t>(p, swap));
                break;
            case NpyDType::Int32:
                out.values[i] = load<int32_t>(p, swap);
                break;
        }
    }
    return out;
}

NpyArray read_npy(const std::filesystem::path& path) {
    return parse_npy(read_file(path), path.string());
}

NpyHeader read_npy_header(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(ErrorKind::Io, Where{path.string(), 0, ""}, "cannot open");
    // Real headers are under 1 KiB; 64 KiB covers any shape NumPy writes.
    std::string prefix(64 << 10, '\0');
    in.read(prefix.data(), static_cast<std::streamsize>(prefix.size()));
    prefix.resize(static_cast<size_t>(in.gcount()));
    return parse_prefix(prefix, static_cast<size_t>(std::filesystem::file_size(path)), path.string()).header;
}

NpyArray read_npy_shaped(const std::filesystem::path& path, const std::vector<long>& expected,
                         const std::string& what) {
    NpyArray a = read_npy(path);
    bool ok    = a.shape.size() == expected.size();
    for (size_t i = 0; ok && i < expected.size(); ++i)
        ok = expected[i] < 0 || a.shape[i] == static_cast<size_t>(expected[i]);
    PF_EXPECT_INPUT(ok, field(path.string(), "shape"), "expected {}, got {}", what, shape_to_string(a.shape));
    return a;
}

std::string format_npy_f32(const std::vector<size_t>& shape, std::span<const float> values) {
    std::string dict = "{'descr': '<f4', 'fortran_order': False, 'shape': (";
    for (size_t i = 0; i < shape.size(); ++i) dict += (i ? ", " : "") + std::to_string(shape[i]);
    if (shape.size() == 1) dict += ",";
    dict += "), }";
    // Pad so that magic + len + header is a multiple of 64 and ends with '\n', as NumPy does.
    size_t total = 10 + dict.size() + 1;
    dict.append((64 - total % 64) % 64, ' ');
    dict += '\n';
    std::string out(kMagic);
    out += '\x01';
    out += '\x00';
    out += static_cast<char>(dict.size() & 0xff);
    out += static_cast<char>((dict.size() >> 8) & 0xff);
    out += dict;
    static_assert(std::endian::native == std::endian::little, "writer assumes a little-endian host");
    out.append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(float));
    return out;
}

void write_npy_f32(const std::filesystem::path& path, const std::vector<size_t>& shape,
                   std::span<const float> values) {
    size_t n = std::accumulate(shape.begin(), shape.end(), size_t{1}, std::multiplies<>());
    PF_CHECK(n == values.size(), "shape {} does not match {} values", shape_to_string(shape), values.size());
    write_file_atomic(path, format_npy_f32(shape, values));
}

void write_npy_f32(const std::filesystem::path& path, const std::vector<size_t>& shape,
                   std::span<const double> values) {
    std::vector<float> f(values.begin(), values.end());
    write_npy_f32(path, shape, std::span<const float>(f));
}

}  // namespace phasefusion::io
