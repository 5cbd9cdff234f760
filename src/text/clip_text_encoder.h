#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "text/clip_text_model.h"
#include "text/clip_tokenizer.h"
#include "text/text_encoder.h"
#include "text/text_feature_cache.h"

namespace phasefusion::text {

// Frozen CLIP text features for the diffusion model: captions -> ClipTokenizer ids (padded with
// zeros to the context length, as clip.tokenize does) -> ClipTextModel -> [B, embed_dim].
//
// The CLIP weights are deliberately not registered as parameters or submodules: parameters() is
// empty, so optimisers and checkpoints of the model that owns this encoder neither train nor store
// 63 M frozen weights (the user's archive stays the source). to(device) still moves them.
//
// Features are looked up in a TextFeatureCache keyed by the weights' digest before CLIP runs;
// with a cache file, save_cache() persists what was computed. Not thread-safe (libtorch modules
// are not); the cache itself is.
class ClipTextEncoderImpl : public TextEncoderImpl {
  public:
    // Loads the TorchScript archive and the gzip'd BPE vocabulary; errors name the file. A cache
    // file (e.g. default_cache_path(archive)) is read if it matches these weights.
    ClipTextEncoderImpl(const std::filesystem::path& archive, const std::filesystem::path& vocab_gz,
                        std::optional<std::filesystem::path> cache_file = std::nullopt);
    ClipTextEncoderImpl(ClipTextModel model, std::shared_ptr<const ClipTokenizer> tokenizer,
                        std::optional<std::filesystem::path> cache_file = std::nullopt);

    int dim() const override { return model_->config().embed_dim; }
    bool trainable() const override { return false; }
    // [B, dim()] float32 on the model's device; the same caption always gives the same row.
    torch::Tensor encode(const std::vector<std::string>& captions) override;

    // [B, context_length] int64: start token, BPE ids, end token, zeros.
    torch::Tensor token_ids(const std::vector<std::string>& captions) const;

    // Writes the cache file if one was given and new features were computed since; atomic.
    void save_cache();

    const TextFeatureCache& cache() const { return *cache_; }
    const ClipTextModel& model() const { return model_; }
    const std::string& encoder_identity() const { return cache_->encoder_identity(); }

    using TextEncoderImpl::to;
    void to(torch::Device device, torch::Dtype dtype, bool non_blocking = false) override;
    void to(torch::Device device, bool non_blocking = false) override;

  private:
    ClipTextModel model_;
    std::shared_ptr<const ClipTokenizer> tokenizer_;
    std::optional<std::filesystem::path> cache_file_;
    std::unique_ptr<TextFeatureCache> cache_;
};
TORCH_MODULE(ClipTextEncoder);

// "<archive>.features.pfb": the feature cache beside the user's CLIP archive.
std::filesystem::path default_cache_path(const std::filesystem::path& archive);

}  // namespace phasefusion::text
