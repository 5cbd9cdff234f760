#include "text/text_feature_cache.h"

#include <algorithm>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/log.h"
#include "io/bundle_file.h"

namespace phasefusion::text {

namespace {

constexpr std::string_view kKind = "text_feature_cache";
constexpr int kVersion           = 1;

}  // namespace

TextFeatureCache::TextFeatureCache(std::string encoder_identity, int dim)
    : identity_(std::move(encoder_identity)), dim_(dim) {
    PF_CHECK(dim_ > 0, "feature dim {}", dim_);
}

TextFeatureCache::TextFeatureCache(std::string encoder_identity, int dim, const std::filesystem::path& file)
    : TextFeatureCache(std::move(encoder_identity), dim) {
    std::error_code ec;
    if (!std::filesystem::exists(file, ec)) {
        file_state_ = FileState::Absent;
        return;
    }
    try {
        const io::BundleReader reader = io::BundleReader::open(file);
        const auto doc                = nlohmann::json::parse(reader.json());
        if (doc.value("kind", "") != kKind || doc.value("version", 0) != kVersion ||
            doc.value("encoder", "") != identity_ || doc.value("dim", 0) != dim_) {
            log::info("text", "{}: written for another encoder or version; it will be rebuilt",
                      file.string());
            file_state_ = FileState::Stale;
            return;
        }
        const auto captions = nlohmann::json::parse(reader.bytes("captions"));
        PF_EXPECT_INPUT(captions.is_array(), (Where{file.string(), 0, "entry captions"}),
                        "expected a JSON array of captions");
        const auto n                    = static_cast<int64_t>(captions.size());
        const std::vector<float> values = reader.f32("features", {n, dim_});
        for (int64_t i = 0; i < n; ++i) {
            const float* row = values.data() + i * dim_;
            features_[captions[static_cast<size_t>(i)].get<std::string>()].assign(row, row + dim_);
        }
        file_state_ = FileState::Loaded;
    } catch (const std::exception& e) {  // phasefusion::Error and nlohmann's parse/type errors
        log::warn("text", "ignoring the feature cache {}: {}", file.string(), e.what());
        features_.clear();
        file_state_ = FileState::Unreadable;
    }
}

std::optional<std::vector<float>> TextFeatureCache::find(const std::string& caption) const {
    std::lock_guard lock(mutex_);
    const auto it = features_.find(caption);
    if (it == features_.end()) {
        ++misses_;
        return std::nullopt;
    }
    ++hits_;
    return it->second;
}

void TextFeatureCache::insert(const std::string& caption, std::span<const float> feature) {
    PF_CHECK(feature.size() == static_cast<size_t>(dim_), "feature of {} values for dim {}", feature.size(),
             dim_);
    std::lock_guard lock(mutex_);
    features_[caption].assign(feature.begin(), feature.end());
    dirty_ = true;
}

size_t TextFeatureCache::size() const {
    std::lock_guard lock(mutex_);
    return features_.size();
}

size_t TextFeatureCache::hits() const {
    std::lock_guard lock(mutex_);
    return hits_;
}

size_t TextFeatureCache::misses() const {
    std::lock_guard lock(mutex_);
    return misses_;
}

bool TextFeatureCache::dirty() const {
    std::lock_guard lock(mutex_);
    return dirty_;
}

void TextFeatureCache::save(const std::filesystem::path& file) {
    std::lock_guard lock(mutex_);
    // Sorted captions, so the same cache content always gives the same bytes.
    std::vector<const std::string*> order;
    order.reserve(features_.size());
    for (const auto& [caption, feature] : features_) order.push_back(&caption);
    std::sort(order.begin(), order.end(), [](const auto* a, const auto* b) { return *a < *b; });

    nlohmann::json captions = nlohmann::json::array();
    std::vector<float> values;
    values.reserve(order.size() * static_cast<size_t>(dim_));
    for (const std::string* caption : order) {
        captions.push_back(*caption);
        const auto& f = features_.at(*caption);
        values.insert(values.end(), f.begin(), f.end());
    }
    const auto n = static_cast<int64_t>(order.size());
    io::BundleWriter writer;
    writer.set_json(nlohmann::json{
        {"kind", kKind}, {"version", kVersion}, {"encoder", identity_}, {"dim", dim_}, {"n_captions", n}}
                        .dump());
    // Invalid UTF-8 in a caption becomes U+FFFD rather than an exception: the cache then simply
    // misses for that caption next time.
    writer.add_bytes("captions", captions.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
    writer.add_f32("features", {n, dim_}, values);
    writer.write(file);
    dirty_ = false;
}

}  // namespace phasefusion::text
