#pragma once

#include <string>
#include <vector>

#include "diffusion/diffusion_config.h"
#include "infer/dense_ops.h"
#include "infer/transformer_layer.h"
#include "text/word_vocabulary.h"

namespace phasefusion::infer {

// The built-in text encoder (text/builtin_text_encoder.h) without libtorch: word rows (frozen
// vectors and their Linear, or learned embeddings), position embeddings, the transformer over the
// words, the mean over them, a Linear and a LayerNorm. One caption at a time (no padding).
class TextEncoder {
  public:
    // Entries PREFIX.* of a diffusion bundle ("text." in diffusion.pfb, "diffusion.text." packed).
    static TextEncoder read(const io::BundleReader& r, const std::string& prefix,
                            const diffusion::DiffusionConfig& config, text::WordVocabulary vocabulary);

    std::vector<float> encode(const std::string& caption) const;  // [dim]
    int dim() const { return dim_; }
    const text::WordVocabulary& vocabulary() const { return vocabulary_; }

  private:
    text::WordVocabulary vocabulary_;
    int dim_ = 0, word_dim_ = 0, max_tokens_ = 0;
    // word_dim_ > 0: frozen vectors [V, word_dim] kept in half precision when the file has them so
    // (widened per word: a caption reads a few of 28k rows), then word_proj_. Else embeddings [V, dim].
    ConstArray<uint16_t> vectors_f16_;
    Weights vectors_f32_;
    Linear word_proj_;
    Weights positions_;  // [max_tokens, dim]
    std::vector<TransformerLayer> layers_;
    Linear out_;
    LayerNorm norm_;
};

}  // namespace phasefusion::infer
