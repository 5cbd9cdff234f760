#include "text/builtin_text_encoder.h"

#include <torch/torch.h>

#include "core/error.h"

namespace phasefusion::text {

namespace nn = torch::nn;

BuiltinTextEncoderImpl::BuiltinTextEncoderImpl(WordVocabulary vocabulary, const BuiltinTextConfig& c)
    : vocabulary_(std::move(vocabulary)), config_(c) {
    PF_CHECK(c.dim % c.n_heads == 0, "dim must be a multiple of n_heads");
    if (c.word_dim > 0) {
        word_vectors_ = register_buffer("word_vectors", torch::zeros({vocabulary_.size(), c.word_dim}));
        word_proj_    = register_module("word_proj", nn::Linear(c.word_dim, c.dim));
    } else {
        words_ = register_module(
            "words",
            nn::Embedding(nn::EmbeddingOptions(vocabulary_.size(), c.dim).padding_idx(WordVocabulary::kPad)));
    }
    positions_ = register_parameter("positions", torch::randn({c.max_tokens, c.dim}) * 0.02);
    auto layer = nn::TransformerEncoderLayer(nn::TransformerEncoderLayerOptions(c.dim, c.n_heads)
                                                 .dim_feedforward(c.ff_dim)
                                                 .dropout(c.dropout)
                                                 .activation(torch::kGELU));
    encoder_ =
        register_module("encoder", nn::TransformerEncoder(nn::TransformerEncoderOptions(layer, c.n_layers)));
    out_  = register_module("out", nn::Linear(c.dim, c.dim));
    norm_ = register_module("norm", nn::LayerNorm(nn::LayerNormOptions({c.dim})));
}

torch::Tensor BuiltinTextEncoderImpl::forward(const torch::Tensor& ids) {
    PF_CHECK(ids.dim() == 2 && ids.size(1) <= config_.max_tokens, "ids must be [B, <= max_tokens]");
    const int64_t L = ids.size(1);
    auto pad        = ids.eq(WordVocabulary::kPad);  // [B, L] true = ignore
    auto embedded =
        config_.word_dim > 0
            ? word_proj_->forward(
                  word_vectors_.index_select(0, ids.flatten()).view({ids.size(0), L, config_.word_dim}))
            : words_->forward(ids);                                               // [B, L, d]
    auto x      = embedded + positions_.slice(0, 0, L).unsqueeze(0);              // [B, L, d]
    auto h      = encoder_->forward(x.transpose(0, 1), {}, pad).transpose(0, 1);  // [B, L, d]
    auto keep   = (~pad).to(torch::kFloat).unsqueeze(-1);                         // [B, L, 1]
    auto pooled = (h * keep).sum(1) / keep.sum(1).clamp_min(1);                   // [B, d]
    return norm_->forward(out_->forward(pooled));
}

void BuiltinTextEncoderImpl::set_word_vectors(const torch::Tensor& vectors) {
    PF_CHECK(config_.word_dim > 0 && vectors.dim() == 2 && vectors.size(0) == vocabulary_.size() &&
                 vectors.size(1) == config_.word_dim,
             "word vectors must be [{}, {}]", vocabulary_.size(), config_.word_dim);
    torch::NoGradGuard no_grad;
    word_vectors_.copy_(vectors);
}

torch::Tensor BuiltinTextEncoderImpl::encode(const std::vector<std::string>& captions) {
    std::vector<std::vector<int>> rows;
    size_t L = 1;
    for (const auto& c : captions) {
        rows.push_back(vocabulary_.encode(c, config_.max_tokens));
        L = std::max(L, rows.back().size());
    }
    const auto B = static_cast<int64_t>(rows.size());
    auto ids     = torch::zeros({B, static_cast<int64_t>(L)}, torch::kLong);
    auto acc     = ids.accessor<int64_t, 2>();
    for (int64_t i = 0; i < B; ++i)
        for (size_t k = 0; k < rows[i].size(); ++k) acc[i][static_cast<int64_t>(k)] = rows[i][k];
    return forward(ids);
}

}  // namespace phasefusion::text
