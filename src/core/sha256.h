#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace phasefusion {

// SHA-256 (FIPS 180-4), for the digest a model file is known by in every output's provenance.
// On x86 CPUs with the SHA extensions the compression function runs on them (about 10x the portable
// code: a 16 MB model file hashes in a few ms); the digest is the same either way.
class Sha256 {
  public:
    enum class Backend {
        Fastest,   // the SHA extensions where the CPU has them, else portable
        Portable,  // plain C++ (tests compare the two)
    };
    explicit Sha256(Backend backend = Backend::Fastest);
    void update(const void* data, size_t n_bytes);
    void update(std::string_view bytes) { update(bytes.data(), bytes.size()); }
    std::string hex();  // 64 lowercase hex digits; finishes the hash

    // Whether Backend::Fastest uses the SHA extensions on this machine.
    static bool accelerated();

  private:
    void blocks(const uint8_t* p, size_t n_blocks);  // n_blocks whole 64-byte blocks
    uint32_t h_[8];
    uint8_t buf_[64];
    size_t buf_len_ = 0;
    uint64_t total_ = 0;
    bool use_sha_ni_;
};

std::string sha256_hex(std::string_view bytes);
std::string sha256_file(const std::filesystem::path& path);  // Io naming the path on failure

}  // namespace phasefusion
