#pragma once

#include <torch/nn/modules/embedding.h>
#include <torch/nn/modules/linear.h>
#include <torch/nn/modules/normalization.h>
#include <torch/nn/modules/transformer.h>

#include "text/text_encoder.h"
#include "text/word_vocabulary.h"

namespace phasefusion::text {

struct BuiltinTextConfig {
    int dim        = 256;  // feature size (and the transformer's width)
    int n_layers   = 2;
    int n_heads    = 4;
    int ff_dim     = 512;
    int max_tokens = 32;  // longer captions are cut
    double dropout = 0.1;
    // 0: embeddings of size dim learned with the model. > 0: frozen pre-trained word vectors of this
    // size (a buffer, stored with the model), then a learned Linear to dim.
    int word_dim = 0;
};

// A small text encoder trained jointly with the denoiser, for when no CLIP archive is at hand:
// word embeddings (vocabulary from the training captions, stored in the model bundle) plus a
// learned position embedding, a 2-layer transformer encoder over the words with padding masked,
// then the mean over the words, a Linear and a LayerNorm. trainable() is true: never cache it.
class BuiltinTextEncoderImpl : public TextEncoderImpl {
  public:
    BuiltinTextEncoderImpl(WordVocabulary vocabulary, const BuiltinTextConfig& config);

    int dim() const override { return config_.dim; }
    bool trainable() const override { return true; }
    torch::Tensor encode(const std::vector<std::string>& captions) override;  // [B, dim]
    // ids [B, L] int64 (padding kPad), at least one word a row -> [B, dim].
    torch::Tensor forward(const torch::Tensor& ids);

    // Frozen vectors [V, word_dim] (word_dim > 0), row i for vocabulary id i.
    void set_word_vectors(const torch::Tensor& vectors);

    const WordVocabulary& vocabulary() const { return vocabulary_; }
    const BuiltinTextConfig& config() const { return config_; }

  private:
    WordVocabulary vocabulary_;
    BuiltinTextConfig config_;
    torch::nn::Embedding words_{nullptr};  // word_dim == 0
    torch::Tensor word_vectors_;           // word_dim > 0: [V, word_dim] buffer
    torch::nn::Linear word_proj_{nullptr};
    torch::Tensor positions_;  // [max_tokens, dim]
    torch::nn::TransformerEncoder encoder_{nullptr};
    torch::nn::Linear out_{nullptr};
    torch::nn::LayerNorm norm_{nullptr};
};
TORCH_MODULE(BuiltinTextEncoder);

}  // namespace phasefusion::text
