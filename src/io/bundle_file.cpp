#include "io/bundle_file.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>
#ifndef __EMSCRIPTEN__
#include <zlib.h>
#endif

#include <algorithm>
#include <array>
#include <bit>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <nlohmann/json.hpp>
#include <tuple>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/huge_pages.h"
#include "io/float16.h"

namespace phasefusion::io {
namespace {

static_assert(std::endian::native == std::endian::little, "bundles are little-endian; so is the host");

// safetensors' own limit (MAX_HEADER_SIZE); it bounds memory on garbage input.
constexpr uint64_t kMaxHeaderBytes      = 100'000'000;
constexpr std::string_view kMetadataKey = "__metadata__";
constexpr std::string_view kCrcPrefix   = "crc32.";

std::string shape_string(const std::vector<int64_t>& shape) {
    std::string s = "[";
    for (size_t i = 0; i < shape.size(); ++i)
        s += (i ? ", " : "") + (shape[i] < 0 ? std::string("?") : std::to_string(shape[i]));
    return s + "]";
}

// Elements times dtype size, or nullopt on overflow (also for a size beyond int64).
std::optional<uint64_t> n_bytes_of(const std::vector<int64_t>& shape, BundleDType dtype) {
    uint64_t n = dtype_size(dtype);
    for (int64_t d : shape)
        if (d < 0 || __builtin_mul_overflow(n, static_cast<uint64_t>(d), &n)) return std::nullopt;
    return n;
}

bool is_reserved_key(std::string_view key) {
    return key == "format" || key == "format_version" || key == "phasefusion" || key.starts_with(kCrcPrefix);
}

std::string crc_hex(uint32_t crc) {
    return fmt::format("{:08x}", crc);
}

// The whole file in memory with as few page faults as the machine allows (core/huge_pages.h): read
// into huge pages where the kernel has them (a dozen faults and one copy), else mapped read-only and
// populated up front (one call, no copy; on a virtual machine its first read still faults per
// 4 KiB page, which is why it comes second). Empty where neither applies: not a regular file (a
// pipe), empty, or a size that changed under us; the caller then reads it as a stream.
struct FileBytes {
    std::shared_ptr<const void> owner;
    std::string_view bytes;
};

FileBytes read_whole_file(int fd, size_t n) {
    std::shared_ptr<void> buffer = map_huge_pages(n);
    char* p                      = static_cast<char*>(buffer.get());
    for (size_t got = 0; got < n;) {
        const ssize_t k = ::read(fd, p + got, n - got);
        if (k < 0 && errno == EINTR) continue;
        if (k <= 0) return {};  // an error, or the file shrank
        got += static_cast<size_t>(k);
    }
    char extra = 0;
    if (::read(fd, &extra, 1) != 0) return {};  // it grew
    return {std::move(buffer), std::string_view(p, n)};
}

FileBytes map_whole_file(int fd, size_t n) {
    void* p = ::mmap(nullptr, n, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
    if (p == MAP_FAILED) return {};
    return {std::shared_ptr<const void>(p, [n](const void* q) { ::munmap(const_cast<void*>(q), n); }),
            std::string_view(static_cast<const char*>(p), n)};
}

FileBytes load_file(const std::filesystem::path& path) {
    struct Fd {
        int fd;
        ~Fd() {
            if (fd >= 0) ::close(fd);  // a mapping keeps the file
        }
    } file{::open(path.c_str(), O_RDONLY | O_CLOEXEC)};
    struct stat st {};
    if (file.fd < 0 || ::fstat(file.fd, &st) != 0 || !S_ISREG(st.st_mode) || st.st_size <= 0) return {};
    const auto n = static_cast<size_t>(st.st_size);
    return huge_pages_enabled() ? read_whole_file(file.fd, n) : map_whole_file(file.fd, n);
}

}  // namespace

size_t dtype_size(BundleDType dtype) {
    switch (dtype) {
        case BundleDType::F32:
            return 4;
        case BundleDType::F64:
            return 8;
        case BundleDType::F16:
            return 2;
        case BundleDType::I64:
            return 8;
        case BundleDType::I32:
            return 4;
        case BundleDType::U8:
            return 1;
    }
    PF_CHECK(false, "unknown dtype {}", static_cast<int>(dtype));
}

std::string_view dtype_name(BundleDType dtype) {
    switch (dtype) {
        case BundleDType::F32:
            return "F32";
        case BundleDType::F64:
            return "F64";
        case BundleDType::F16:
            return "F16";
        case BundleDType::I64:
            return "I64";
        case BundleDType::I32:
            return "I32";
        case BundleDType::U8:
            return "U8";
    }
    PF_CHECK(false, "unknown dtype {}", static_cast<int>(dtype));
}

std::optional<BundleDType> parse_dtype(std::string_view name) {
    for (BundleDType d : {BundleDType::F32, BundleDType::F64, BundleDType::F16, BundleDType::I64,
                          BundleDType::I32, BundleDType::U8})
        if (dtype_name(d) == name) return d;
    return std::nullopt;
}

#ifdef __EMSCRIPTEN__
// The browser build has no zlib (emscripten's is a port fetched on first use): the same CRC,
// sliced by 8 bytes as zlib does, so a 16 MB model still checks in tens of ms, not hundreds.
namespace {

using CrcTable = std::array<std::array<uint32_t, 256>, 8>;

const CrcTable& crc_table() {
    static const CrcTable table = [] {
        CrcTable t{};
        for (uint32_t i = 0; i < 256; ++i) {
            uint32_t c = i;
            for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
            t[0][i] = c;
        }
        for (uint32_t i = 0; i < 256; ++i)
            for (size_t s = 1; s < 8; ++s) t[s][i] = (t[s - 1][i] >> 8) ^ t[0][t[s - 1][i] & 0xFF];
        return t;
    }();
    return table;
}

// A piece at a time, not inlined: WebAssembly engines move a function to their optimising tier
// between calls, never during one (a model's largest entry is megabytes).
__attribute__((noinline)) uint32_t crc_piece(uint32_t c, const unsigned char* p, size_t n) {
    const CrcTable& t = crc_table();
    for (; n >= 8; n -= 8, p += 8) {
        uint32_t lo = 0, hi = 0;
        std::memcpy(&lo, p, 4);
        std::memcpy(&hi, p + 4, 4);
        lo ^= c;
        c = t[7][lo & 0xFF] ^ t[6][(lo >> 8) & 0xFF] ^ t[5][(lo >> 16) & 0xFF] ^ t[4][lo >> 24] ^
            t[3][hi & 0xFF] ^ t[2][(hi >> 8) & 0xFF] ^ t[1][(hi >> 16) & 0xFF] ^ t[0][hi >> 24];
    }
    for (; n > 0; --n, ++p) c = t[0][(c ^ *p) & 0xFF] ^ (c >> 8);
    return c;
}

}  // namespace

uint32_t crc32(std::span<const std::byte> bytes) {
    constexpr size_t kPiece = size_t{64} << 10;
    uint32_t c              = 0xFFFFFFFFu;
    const auto* p           = reinterpret_cast<const unsigned char*>(bytes.data());
    for (size_t i = 0; i < bytes.size(); i += kPiece)
        c = crc_piece(c, p + i, std::min(kPiece, bytes.size() - i));
    return c ^ 0xFFFFFFFFu;
}
#else
uint32_t crc32(std::span<const std::byte> bytes) {
    // zlib's is the same CRC (IEEE 802.3, reflected, initial and final XOR 0xFFFFFFFF), sliced over
    // several bytes at a time: a 16 MB model checks in a few ms instead of 40.
    if (bytes.empty()) return 0;
    return static_cast<uint32_t>(
        ::crc32_z(0, reinterpret_cast<const Bytef*>(bytes.data()), static_cast<z_size_t>(bytes.size())));
}
#endif

// ---- writer ----

void BundleWriter::set_json(std::string json) {
    PF_CHECK(nlohmann::json::accept(json), "the phasefusion metadata must be valid JSON");
    json_ = std::move(json);
}

void BundleWriter::set_metadata(std::string key, std::string value) {
    PF_CHECK(!key.empty() && !is_reserved_key(key), "metadata key '{}' is reserved", key);
    metadata_[std::move(key)] = std::move(value);
}

void BundleWriter::add(std::string name, BundleDType dtype, std::vector<int64_t> shape, const void* data,
                       size_t n_bytes) {
    PF_CHECK(!name.empty() && !name.starts_with("__"), "bad entry name '{}'", name);
    const bool is_new =
        std::none_of(entries_.begin(), entries_.end(), [&](const Entry& e) { return e.name == name; });
    PF_CHECK(is_new, "duplicate entry '{}'", name);
    std::optional<uint64_t> expected = n_bytes_of(shape, dtype);
    PF_CHECK(expected && *expected == n_bytes, "entry '{}': {} {} does not hold {} bytes", name,
             dtype_name(dtype), shape_string(shape), n_bytes);
    PF_CHECK(data != nullptr || n_bytes == 0, "entry '{}': no data", name);
    std::string bytes(static_cast<const char*>(data), n_bytes);
    uint32_t crc = crc32(std::as_bytes(std::span(bytes)));
    entries_.push_back(Entry{std::move(name), dtype, std::move(shape), std::move(bytes), crc});
}

void BundleWriter::add_f32(std::string name, std::vector<int64_t> shape, std::span<const float> values) {
    add(std::move(name), BundleDType::F32, std::move(shape), values.data(), values.size_bytes());
}

void BundleWriter::add_f16(std::string name, std::vector<int64_t> shape, std::span<const float> values) {
    std::vector<uint16_t> half(values.size());
    for (size_t i = 0; i < values.size(); ++i) half[i] = float_to_half(values[i]);
    add(std::move(name), BundleDType::F16, std::move(shape), half.data(), half.size() * sizeof(uint16_t));
}

void BundleWriter::add_bytes(std::string name, std::string_view bytes) {
    add(std::move(name), BundleDType::U8, {static_cast<int64_t>(bytes.size())}, bytes.data(), bytes.size());
}

std::string BundleWriter::header() const {
    // ordered_json keeps insertion order: metadata first, then entries in data order, which makes
    // the header readable and the layout test exact. Readers do not depend on the order.
    nlohmann::ordered_json meta = nlohmann::ordered_json::object();
    meta["format"]              = kBundleFormat;
    meta["format_version"]      = std::to_string(kBundleFormatVersion);
    meta["phasefusion"]         = json_;
    for (const auto& [key, value] : metadata_) meta[key] = value;
    for (const Entry& e : entries_) meta[std::string(kCrcPrefix) + e.name] = crc_hex(e.crc);

    nlohmann::ordered_json header     = nlohmann::ordered_json::object();
    header[std::string(kMetadataKey)] = std::move(meta);
    uint64_t offset                   = 0;
    for (const Entry& e : entries_) {
        header[e.name] = {{"dtype", dtype_name(e.dtype)},
                          {"shape", e.shape},
                          {"data_offsets", {offset, offset + e.data.size()}}};
        offset += e.data.size();
    }
    std::string text;
    try {
        text = header.dump();
    } catch (const nlohmann::json::exception& ex) {  // invalid UTF-8 in a name or value
        PF_CHECK(false, "cannot encode the bundle header: {}", ex.what());
    }
    // Spaces are valid JSON whitespace; safetensors pads the same way so the data is 8-aligned.
    text.append((8 - text.size() % 8) % 8, ' ');
    PF_CHECK(text.size() <= kMaxHeaderBytes, "bundle header of {} bytes is too large", text.size());
    std::string out(8, '\0');
    for (int i = 0; i < 8; ++i) out[i] = static_cast<char>((uint64_t{text.size()} >> (8 * i)) & 0xFF);
    return out + text;
}

std::string BundleWriter::serialize() const {
    std::string out = header();
    for (const Entry& e : entries_) out += e.data;
    return out;
}

void BundleWriter::write(const std::filesystem::path& path) const {
    std::string head = header();
    AtomicFile file(path);
    file.write(head);
    for (const Entry& e : entries_) file.write(e.data);  // streamed: no second copy of the weights
    file.commit();
}

// ---- reader ----

BundleReader BundleReader::open(const std::filesystem::path& path) {
    FileBytes file = load_file(path);
    if (!file.owner) return parse(read_file(path), path.string());
    return parse_view(file.bytes, std::move(file.owner), path.string());
}

BundleReader BundleReader::parse(std::string bytes, std::string source) {
    // On the heap, so that the view stays put when the reader moves (a short string's bytes live in
    // the string object itself).
    auto owned                  = std::make_shared<const std::string>(std::move(bytes));
    const std::string_view view = *owned;
    return parse_view(view, std::move(owned), std::move(source));
}

BundleReader BundleReader::parse_view(std::string_view bytes, std::shared_ptr<const void> owner,
                                      std::string source) {
    const Where header_where{source, 0, "header"};
    auto entry_where = [&](std::string_view name) { return Where{source, 0, fmt::format("entry {}", name)}; };
    auto meta_where  = [&](std::string_view key) {
        return Where{source, 0, fmt::format("__metadata__.{}", key)};
    };

    PF_EXPECT_INPUT(bytes.size() >= 8, header_where,
                    "file is {} bytes; a bundle starts with an 8-byte header length", bytes.size());
    uint64_t n_header = 0;
    for (int i = 7; i >= 0; --i) n_header = (n_header << 8) | static_cast<uint8_t>(bytes[i]);
    PF_EXPECT_INPUT(n_header <= kMaxHeaderBytes, header_where,
                    "header length {} exceeds the {}-byte limit; is this a bundle?", n_header,
                    kMaxHeaderBytes);
    PF_EXPECT_INPUT(n_header <= bytes.size() - 8, header_where,
                    "header length {} is larger than the rest of the file ({} bytes); the file is truncated",
                    n_header, bytes.size() - 8);
    std::string_view text(bytes.data() + 8, n_header);
    // safetensors will require the header to start with '{'; nlohmann checks the UTF-8.
    PF_EXPECT_INPUT(text.starts_with('{'), header_where,
                    "header is not a JSON object (it must start with '{{')");
    nlohmann::json header;
    try {
        header = nlohmann::json::parse(text);
    } catch (const nlohmann::json::exception& ex) {
        PF_FAIL_INPUT(header_where, "header is not valid JSON: {}", ex.what());
    }
    PF_EXPECT_INPUT(header.is_object(), header_where, "header is not a JSON object");

    BundleReader r;
    if (auto it = header.find(kMetadataKey); it != header.end()) {
        PF_EXPECT_INPUT(it->is_object(), (Where{source, 0, std::string(kMetadataKey)}), "expected an object");
        for (const auto& [key, value] : it->items()) {
            PF_EXPECT_INPUT(value.is_string(), meta_where(key), "metadata values must be strings");
            r.metadata_.emplace(key, value.get<std::string>());
        }
    }
    // The version first: a newer file may mean anything below, and "upgrade" is the useful answer.
    auto format = r.metadata("format");
    PF_EXPECT_INPUT(format == kBundleFormat, meta_where("format"),
                    "not a PhaseFusion bundle (format is '{}', expected '{}')", format.value_or(""),
                    kBundleFormat);
    std::string version = r.metadata("format_version").value_or("");
    int n_version       = 0;
    auto [end_ptr, ec]  = std::from_chars(version.data(), version.data() + version.size(), n_version);
    PF_EXPECT_INPUT(ec == std::errc() && end_ptr == version.data() + version.size() && n_version >= 1,
                    meta_where("format_version"), "bad format version '{}'", version);
    PF_EXPECT_INPUT(n_version <= kBundleFormatVersion, meta_where("format_version"),
                    "format version {} was written by a newer PhaseFusion; upgrade", n_version);
    r.json_ = r.metadata("phasefusion").value_or("{}");

    const size_t data_start = 8 + n_header;
    const size_t n_data     = bytes.size() - data_start;
    struct Span {
        uint64_t begin, end;
        std::string name;
    };
    std::vector<Span> spans;
    for (const auto& [name, info] : header.items()) {
        if (name == kMetadataKey) continue;
        const Where where = entry_where(name);
        PF_EXPECT_INPUT(info.is_object(), where, "expected an object with dtype, shape and data_offsets");
        for (const char* key : {"dtype", "shape", "data_offsets"})
            PF_EXPECT_INPUT(info.contains(key), where, "missing '{}'", key);
        const auto& j_dtype = info["dtype"];
        PF_EXPECT_INPUT(j_dtype.is_string(), where, "dtype must be a string");
        std::optional<BundleDType> dtype = parse_dtype(j_dtype.get<std::string>());
        PF_EXPECT_INPUT(dtype, where, "unknown dtype '{}'; expected F32, F64, F16, I64, I32 or U8",
                        j_dtype.get<std::string>());
        const auto& j_shape = info["shape"];
        PF_EXPECT_INPUT(j_shape.is_array(), where, "shape must be an array");
        std::vector<int64_t> shape;
        for (const auto& d : j_shape) {
            PF_EXPECT_INPUT(d.is_number_integer(), where, "shape {} has a non-integer size", j_shape.dump());
            PF_EXPECT_INPUT(d.is_number_unsigned(), where, "shape {} has a negative size", j_shape.dump());
            PF_EXPECT_INPUT(d.get<uint64_t>() <= uint64_t{INT64_MAX}, where, "shape {} is too large",
                            j_shape.dump());
            shape.push_back(d.get<int64_t>());
        }
        std::optional<uint64_t> n_bytes = n_bytes_of(shape, *dtype);
        PF_EXPECT_INPUT(n_bytes, where, "shape {} is too large", j_shape.dump());
        const auto& j_off = info["data_offsets"];
        PF_EXPECT_INPUT(j_off.is_array() && j_off.size() == 2 && j_off[0].is_number_unsigned() &&
                            j_off[1].is_number_unsigned(),
                        where, "data_offsets must be [begin, end], got {}", j_off.dump());
        uint64_t begin = j_off[0].get<uint64_t>(), end = j_off[1].get<uint64_t>();
        PF_EXPECT_INPUT(begin <= end && end <= n_data, where,
                        "data_offsets [{}, {}] lie outside the data section ({} bytes)", begin, end, n_data);
        PF_EXPECT_INPUT(end - begin == *n_bytes, where, "{} {} needs {} bytes, data_offsets give {}",
                        dtype_name(*dtype), shape_string(shape), *n_bytes, end - begin);
        r.entries_.emplace(name, Entry{*dtype, std::move(shape), data_start + begin, end - begin});
        spans.push_back(Span{begin, end, name});
    }
    // safetensors' validator: sorted by offsets, each entry starts where the previous one ended.
    std::sort(spans.begin(), spans.end(), [](const Span& a, const Span& b) {
        return std::tie(a.begin, a.end) < std::tie(b.begin, b.end);
    });
    uint64_t at = 0;
    std::string previous;
    for (const Span& s : spans) {
        PF_EXPECT_INPUT(s.begin >= at, entry_where(s.name), "data overlaps entry {}", previous);
        PF_EXPECT_INPUT(s.begin == at, entry_where(s.name), "a hole of {} bytes lies before this entry",
                        s.begin - at);
        at       = s.end;
        previous = s.name;
        r.order_.push_back(s.name);
    }
    PF_EXPECT_INPUT(at == n_data, header_where, "the data section is {} bytes but the entries end at {}",
                    n_data, at);

    r.owner_ = std::move(owner);
    r.bytes_ = bytes;
    for (const std::string& name : r.order_) {
        const Where where = entry_where(name);
        auto crc          = r.metadata(std::string(kCrcPrefix) + name);
        uint32_t want     = 0;
        PF_EXPECT_INPUT(crc.has_value(), where, "entry {} has no checksum ({}{})", name, kCrcPrefix, name);
        auto [p, err] = std::from_chars(crc->data(), crc->data() + crc->size(), want, 16);
        PF_EXPECT_INPUT(err == std::errc() && p == crc->data() + crc->size() && crc->size() == 8, where,
                        "bad checksum '{}'", *crc);
        PF_EXPECT_INPUT(crc32(r.tensor(name).data) == want, where, "entry {} is corrupt (checksum)", name);
    }
    r.source_ = std::move(source);
    return r;
}

std::optional<std::string> BundleReader::metadata(std::string_view key) const {
    auto it = metadata_.find(key);
    if (it == metadata_.end()) return std::nullopt;
    return it->second;
}

bool BundleReader::has(std::string_view name) const {
    return entries_.find(name) != entries_.end();
}

std::vector<std::string> BundleReader::names() const {
    return order_;
}

const BundleReader::Entry& BundleReader::entry(std::string_view name) const {
    auto it = entries_.find(name);
    PF_EXPECT_INPUT(it != entries_.end(), (Where{source_, 0, fmt::format("entry {}", name)}),
                    "missing from the bundle");
    return it->second;
}

BundleReader::TensorView BundleReader::tensor(std::string_view name) const {
    const Entry& e = entry(name);
    return TensorView{e.dtype, e.shape, std::as_bytes(std::span(bytes_.data() + e.begin, e.n_bytes))};
}

const BundleReader::Entry& BundleReader::f32_entry(std::string_view name,
                                                   const std::vector<int64_t>& expected_shape) const {
    const Entry& e    = entry(name);
    const Where where = {source_, 0, fmt::format("entry {}", name)};
    PF_EXPECT_INPUT(e.dtype == BundleDType::F32 || e.dtype == BundleDType::F16, where,
                    "expected dtype F32, got {}", dtype_name(e.dtype));
    bool ok = e.shape.size() == expected_shape.size();
    for (size_t i = 0; ok && i < e.shape.size(); ++i)
        ok = expected_shape[i] < 0 || expected_shape[i] == e.shape[i];
    PF_EXPECT_INPUT(ok, where, "expected {}, got {}", shape_string(expected_shape), shape_string(e.shape));
    return e;
}

void BundleReader::convert_f32(const Entry& e, std::span<float> out) const {
    if (e.dtype == BundleDType::F16)
        half_to_float(bytes_.data() + e.begin, out.data(), out.size());
    else if (!out.empty())
        std::memcpy(out.data(), bytes_.data() + e.begin, out.size_bytes());
}

std::vector<float> BundleReader::f32(std::string_view name,
                                     const std::vector<int64_t>& expected_shape) const {
    const Entry& e = f32_entry(name, expected_shape);
    std::vector<float> out(e.n_bytes / dtype_size(e.dtype));
    convert_f32(e, out);
    return out;
}

size_t BundleReader::f32_size(std::string_view name, const std::vector<int64_t>& expected_shape) const {
    const Entry& e = f32_entry(name, expected_shape);
    return e.n_bytes / dtype_size(e.dtype);
}

void BundleReader::f32_into(std::string_view name, const std::vector<int64_t>& expected_shape,
                            std::span<float> out) const {
    const Entry& e = f32_entry(name, expected_shape);
    const size_t n = e.n_bytes / dtype_size(e.dtype);
    PF_CHECK(out.size() == n, "entry {} has {} values, the buffer {}", name, n, out.size());
    convert_f32(e, out);
}

std::string BundleReader::bytes(std::string_view name) const {
    const Entry& e = entry(name);
    PF_EXPECT_INPUT(e.dtype == BundleDType::U8 && e.shape.size() == 1,
                    (Where{source_, 0, fmt::format("entry {}", name)}), "expected U8 [n], got {} {}",
                    dtype_name(e.dtype), shape_string(e.shape));
    return std::string(bytes_.substr(e.begin, e.n_bytes));
}

}  // namespace phasefusion::io
