#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace phasefusion {

// SHA-256 (FIPS 180-4), for the digest a model file is known by in every output's provenance.
class Sha256 {
  public:
    Sha256();
    void update(const void* data, size_t n_bytes);
    void update(std::string_view bytes) { update(bytes.data(), bytes.size()); }
    std::string hex();  // 64 lowercase hex digits; finishes the hash

  private:
    void block(const uint8_t* p);
    uint32_t h_[8];
    uint8_t buf_[64];
    size_t buf_len_ = 0;
    uint64_t total_ = 0;
};

std::string sha256_hex(std::string_view bytes);
std::string sha256_file(const std::filesystem::path& path);  // Io naming the path on failure

}  // namespace phasefusion
