#include "text/clip_text_encoder.h"

#include <torch/torch.h>

#include <unordered_map>

#include "core/error.h"
#include "core/log.h"

namespace phasefusion::text {

namespace {

constexpr int64_t kBatchRows = 64;  // captions per CLIP call: bounds memory on long caption lists

}  // namespace

std::filesystem::path default_cache_path(const std::filesystem::path& archive) {
    return std::filesystem::path(archive.string() + ".features.pfb");
}

ClipTextEncoderImpl::ClipTextEncoderImpl(const std::filesystem::path& archive,
                                         const std::filesystem::path& vocab_gz,
                                         std::optional<std::filesystem::path> cache_file)
    : ClipTextEncoderImpl(load_clip_text_model(archive),
                          std::make_shared<const ClipTokenizer>(ClipTokenizer::from_file(vocab_gz)),
                          std::move(cache_file)) {}

ClipTextEncoderImpl::ClipTextEncoderImpl(ClipTextModel model, std::shared_ptr<const ClipTokenizer> tokenizer,
                                         std::optional<std::filesystem::path> cache_file)
    : model_(std::move(model)), tokenizer_(std::move(tokenizer)), cache_file_(std::move(cache_file)) {
    PF_CHECK(model_ && tokenizer_, "a CLIP encoder needs a model and a tokenizer");
    const int dim = model_->config().embed_dim;
    // The tokenizer is part of the identity too: another vocabulary gives other ids.
    const std::string identity =
        fmt::format("{}; vocab {}", model_->weights_digest(), tokenizer_->vocab_size());
    cache_ = cache_file_ ? std::make_unique<TextFeatureCache>(identity, dim, *cache_file_)
                         : std::make_unique<TextFeatureCache>(identity, dim);
    if (cache_file_ && cache_->file_state() == TextFeatureCache::FileState::Loaded)
        log::debug("clip", "{}: {} cached caption features", cache_file_->string(), cache_->size());
}

torch::Tensor ClipTextEncoderImpl::token_ids(const std::vector<std::string>& captions) const {
    const int64_t n_ctx = model_->config().context_length;
    torch::Tensor ids = torch::zeros({static_cast<int64_t>(captions.size()), n_ctx}, torch::kLong);  // [B, C]
    auto a            = ids.accessor<int64_t, 2>();
    for (size_t i = 0; i < captions.size(); ++i) {
        const std::vector<int> row = tokenizer_->tokenize(captions[i], static_cast<int>(n_ctx));
        PF_CHECK(static_cast<int64_t>(row.size()) <= n_ctx, "tokenize gave {} ids for context {}", row.size(),
                 n_ctx);
        for (size_t j = 0; j < row.size(); ++j) a[static_cast<int64_t>(i)][static_cast<int64_t>(j)] = row[j];
    }
    return ids;
}

torch::Tensor ClipTextEncoderImpl::encode(const std::vector<std::string>& captions) {
    const int64_t dim = model_->config().embed_dim;
    torch::Tensor out =
        torch::empty({static_cast<int64_t>(captions.size()), dim}, torch::kFloat32);  // [B, E]

    // Rows found in the cache are copied; the distinct missing captions run through CLIP once.
    std::vector<std::string> missing;
    std::unordered_map<std::string, int64_t> missing_row;
    std::vector<int64_t> pending;  // rows of `out` still to fill
    for (size_t i = 0; i < captions.size(); ++i) {
        if (auto f = cache_->find(captions[i])) {
            out[static_cast<int64_t>(i)].copy_(torch::from_blob(f->data(), {dim}, torch::kFloat32));
            continue;
        }
        if (missing_row.emplace(captions[i], static_cast<int64_t>(missing.size())).second)
            missing.push_back(captions[i]);
        pending.push_back(static_cast<int64_t>(i));
    }
    if (!missing.empty()) {
        torch::NoGradGuard no_grad;
        std::vector<torch::Tensor> parts;
        for (size_t begin = 0; begin < missing.size(); begin += kBatchRows) {
            const size_t end = std::min(missing.size(), begin + static_cast<size_t>(kBatchRows));
            const std::vector<std::string> chunk(missing.begin() + static_cast<std::ptrdiff_t>(begin),
                                                 missing.begin() + static_cast<std::ptrdiff_t>(end));
            parts.push_back(model_->forward(token_ids(chunk)).to(torch::kCPU, torch::kFloat32));  // [b, E]
        }
        const torch::Tensor computed = torch::cat(parts).contiguous();  // [n_missing, E]
        for (size_t j = 0; j < missing.size(); ++j)
            cache_->insert(missing[j],
                           std::span<const float>(computed[static_cast<int64_t>(j)].data_ptr<float>(),
                                                  static_cast<size_t>(dim)));
        for (int64_t i : pending) out[i].copy_(computed[missing_row.at(captions[static_cast<size_t>(i)])]);
    }
    const torch::Tensor any = model_->parameters().front();  // a copy: parameters() is a temporary
    return out.to(any.device(), any.scalar_type());
}

void ClipTextEncoderImpl::save_cache() {
    if (!cache_file_ || !cache_->dirty()) return;
    cache_->save(*cache_file_);
    log::debug("clip", "{}: saved {} caption features", cache_file_->string(), cache_->size());
}

void ClipTextEncoderImpl::to(torch::Device device, torch::Dtype dtype, bool non_blocking) {
    TextEncoderImpl::to(device, dtype, non_blocking);
    model_->to(device, dtype, non_blocking);
}

void ClipTextEncoderImpl::to(torch::Device device, bool non_blocking) {
    TextEncoderImpl::to(device, non_blocking);
    model_->to(device, non_blocking);
}

}  // namespace phasefusion::text
