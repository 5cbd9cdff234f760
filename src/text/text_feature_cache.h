#pragma once

// Features of a frozen text encoder, one vector per caption, so that training and serving run
// CLIP once per distinct caption. Torch-free: features are plain float vectors.

#include <cstddef>
#include <filesystem>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

namespace phasefusion::text {

// caption -> feature [dim], valid for one encoder identity (e.g. ClipTextModelImpl::weights_digest(),
// which changes with any weight). A cache file written for another identity or dim is stale: it is
// never served and the next save() replaces it.
//
// File format: our bundle container (io/bundle_file.h, safetensors-compatible) with entries
// "captions" (U8: a JSON array of the captions) and "features" (F32 [N, dim], row i for caption
// i), and the "phasefusion" document {"kind": "text_feature_cache", "version": 1, "encoder":
// identity, "dim": dim, "n_captions": N}.
//
// Thread-safe: find/insert/save may be called from several threads.
class TextFeatureCache {
  public:
    // How the cache file matched when it was read.
    enum class FileState { NoFile, Absent, Loaded, Stale, Unreadable };

    TextFeatureCache(std::string encoder_identity, int dim);  // empty, in memory
    // The entries of `file` if it was written for this identity and dim; empty if it is missing,
    // stale or unreadable (a cache can always be rebuilt, so an unreadable file is a logged
    // warning, not an error).
    TextFeatureCache(std::string encoder_identity, int dim, const std::filesystem::path& file);
    TextFeatureCache(const TextFeatureCache&)            = delete;
    TextFeatureCache& operator=(const TextFeatureCache&) = delete;

    const std::string& encoder_identity() const { return identity_; }
    int dim() const { return dim_; }
    FileState file_state() const { return file_state_; }

    // The feature, counting a hit or a miss.
    std::optional<std::vector<float>> find(const std::string& caption) const;
    // Adds or replaces; feature.size() must be dim() (Internal otherwise).
    void insert(const std::string& caption, std::span<const float> feature);

    size_t size() const;
    size_t hits() const;
    size_t misses() const;
    bool dirty() const;  // inserted since the last open/save

    // Writes the whole cache atomically (temporary file beside `file`, then rename).
    void save(const std::filesystem::path& file);

  private:
    std::string identity_;
    int dim_;
    FileState file_state_ = FileState::NoFile;
    mutable std::mutex mutex_;
    std::unordered_map<std::string, std::vector<float>> features_;
    mutable size_t hits_ = 0, misses_ = 0;
    bool dirty_ = false;
};

}  // namespace phasefusion::text
