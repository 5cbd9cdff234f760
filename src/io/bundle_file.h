#pragma once

// The single-file container for model bundles and training checkpoints (STYLE.md section D). The
// layout is exactly safetensors', so Python opens our files with `safetensors.numpy.load_file`:
//
//   u64 N (little-endian) | N bytes of UTF-8 JSON header, space-padded | tensor data
//
// The header is one object: "__metadata__" (string -> string) and, per tensor,
// "name": {"dtype": "F32", "shape": [2, 3], "data_offsets": [begin, end]}, offsets relative to the
// data section. Tensors lie back to back in the order they were added (no holes, no overlap); the
// data section starts at a multiple of 8 bytes, but a single tensor may be unaligned after an odd
// sized U8 entry, so read it with memcpy (f32() does). All data is little-endian.
//
// Our metadata keys: "format" = "phasefusion-bundle", "format_version" = "1", "phasefusion" = the
// caller's JSON document (config, provenance), "crc32.<name>" = CRC-32 of each tensor's bytes as 8
// lowercase hex digits. Readers ignore other metadata keys (forward compatibility).
//
// Torch-free: this layer knows bytes and shapes only; model/ maps entries to modules.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace phasefusion::io {

enum class BundleDType { F32, F64, F16, I64, I32, U8 };

size_t dtype_size(BundleDType dtype);                           // bytes per element
std::string_view dtype_name(BundleDType dtype);                 // "F32", as safetensors spells it
std::optional<BundleDType> parse_dtype(std::string_view name);  // nullopt for other names
uint32_t crc32(std::span<const std::byte> bytes);               // IEEE 802.3, reflected

constexpr std::string_view kBundleFormat = "phasefusion-bundle";
constexpr int kBundleFormatVersion       = 1;

// Collects tensors (copied in) and metadata, then writes the file in one go. Programming errors
// (duplicate names, names starting with "__", a byte count that does not match the shape, reserved
// metadata keys) throw Internal. Not thread-safe.
class BundleWriter {
  public:
    void set_json(std::string json);  // the "phasefusion" document; must be valid JSON; default "{}"
    void set_metadata(std::string key, std::string value);  // extra string metadata, not reserved keys
    void add(std::string name, BundleDType dtype, std::vector<int64_t> shape, const void* data,
             size_t n_bytes);
    void add_f32(std::string name, std::vector<int64_t> shape, std::span<const float> values);
    // Stored as F16 (io/float16.h): half the bytes; f32() reads it back as float.
    void add_f16(std::string name, std::vector<int64_t> shape, std::span<const float> values);
    void add_bytes(std::string name, std::string_view bytes);  // U8 [n]: vocabularies, merges

    // Atomic: a temporary file beside `path` renamed into place, removed if anything throws.
    void write(const std::filesystem::path& path) const;
    std::string serialize() const;  // the whole file in memory

  private:
    struct Entry {
        std::string name;
        BundleDType dtype;
        std::vector<int64_t> shape;
        std::string data;
        uint32_t crc;
    };
    std::string header() const;  // the 8-byte length and the padded JSON

    std::string json_ = "{}";
    std::map<std::string, std::string> metadata_;
    std::vector<Entry> entries_;
};

// A whole bundle in memory, validated completely by open()/parse() (framing, header, layout,
// format and version, checksums); errors are BadInput with Where{file, 0, "header" | "entry NAME" |
// "__metadata__.KEY"}. Lookups of missing or mismatched entries throw BadInput the same way.
// Immutable after construction, so const use from several threads is safe. Copies share the bytes
// (they stay valid while any copy lives).
class BundleReader {
  public:
    // Reads the file into huge pages where the kernel has them, else maps it read-only (no copy), and
    // reads it as a stream where it cannot be mapped (empty, a pipe). A mapped file must not be
    // truncated in place while a reader lives (our writers replace files by rename, which is safe).
    static BundleReader open(const std::filesystem::path& path);
    static BundleReader parse(std::string bytes, std::string source);

    // The whole file as read: to hash it without reading it again.
    std::string_view file_bytes() const { return bytes_; }
    const std::string& json() const { return json_; }
    std::optional<std::string> metadata(std::string_view key) const;
    bool has(std::string_view name) const;
    std::vector<std::string> names() const;  // in file order
    const std::string& source() const { return source_; }

    struct TensorView {
        BundleDType dtype;
        std::vector<int64_t> shape;
        std::span<const std::byte> data;  // valid while the reader lives; may be unaligned
    };
    TensorView tensor(std::string_view name) const;
    // Checks dtype F32 (or F16, widened) and the shape (an expected size < 0 matches any size), e.g.
    // "entry pae.w: expected [64, 66, 61], got [64, 63, 61]".
    std::vector<float> f32(std::string_view name, const std::vector<int64_t>& expected_shape) const;
    // For callers that keep weights in memory of their own (no vector, no zero fill): f32_size makes
    // f32()'s checks and returns its number of values; f32_into makes them and writes the values into
    // `out`, which must hold exactly that many (Internal otherwise).
    size_t f32_size(std::string_view name, const std::vector<int64_t>& expected_shape) const;
    void f32_into(std::string_view name, const std::vector<int64_t>& expected_shape,
                  std::span<float> out) const;
    std::string bytes(std::string_view name) const;  // a U8 [n] entry

  private:
    struct Entry {
        BundleDType dtype;
        std::vector<int64_t> shape;
        size_t begin;  // into bytes_, absolute
        size_t n_bytes;
    };
    BundleReader() = default;
    // Validates `bytes`, which `owner` keeps alive (a mapping or a string).
    static BundleReader parse_view(std::string_view bytes, std::shared_ptr<const void> owner,
                                   std::string source);
    const Entry& entry(std::string_view name) const;
    const Entry& f32_entry(std::string_view name, const std::vector<int64_t>& expected_shape) const;
    void convert_f32(const Entry& e, std::span<float> out) const;  // out: e's element count

    std::string source_;
    std::shared_ptr<const void> owner_;
    std::string_view bytes_;  // the whole file, owned by owner_
    std::string json_;
    std::map<std::string, std::string, std::less<>> metadata_;
    std::map<std::string, Entry, std::less<>> entries_;
    std::vector<std::string> order_;
};

}  // namespace phasefusion::io
