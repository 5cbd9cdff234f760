#include "infer/text_encoder.h"

#include <cstring>

#include "core/error.h"
#include "io/bundle_file.h"
#include "io/float16.h"

namespace phasefusion::infer {

TextEncoder TextEncoder::read(const io::BundleReader& r, const std::string& p,
                              const diffusion::DiffusionConfig& c, text::WordVocabulary vocabulary) {
    PF_EXPECT_INPUT(c.text_encoder == "builtin", (Where{r.source(), 0, "config.text_encoder"}),
                    "the torch-free runtime reads the built-in text encoder, not '{}'", c.text_encoder);
    TextEncoder t;
    t.vocabulary_           = std::move(vocabulary);
    t.dim_                  = c.text_dim;
    t.word_dim_             = c.text_word_dim;
    t.max_tokens_           = c.text_max_tokens;
    const int64_t V         = t.vocabulary_.size();
    const std::string table = t.word_dim_ > 0 ? p + "word_vectors" : p + "words.weight";
    const int64_t width     = t.word_dim_ > 0 ? t.word_dim_ : t.dim_;
    auto view               = r.tensor(table);
    PF_EXPECT_INPUT(view.shape == (std::vector<int64_t>{V, width}), (Where{r.source(), 0, "entry " + table}),
                    "expected [{}, {}] (the vocabulary's words)", V, width);
    if (view.dtype == io::BundleDType::F16)
        t.vectors_f16_ = ConstArray<uint16_t>::make(static_cast<size_t>(V * width), [&](uint16_t* out) {
            std::memcpy(out, view.data.data(), view.data.size());
        });
    else
        t.vectors_f32_ = read_weights(r, table, {V, width});
    if (t.word_dim_ > 0) t.word_proj_ = Linear::read(r, p + "word_proj", t.word_dim_, t.dim_);
    t.positions_ = read_weights(r, p + "positions", {t.max_tokens_, t.dim_});
    for (int i = 0; i < c.text_layers; ++i)
        t.layers_.push_back(
            TransformerLayer::read(r, p + "encoder.layers." + std::to_string(i) + ".", t.dim_, c.text_heads));
    t.out_  = Linear::read(r, p + "out", t.dim_, t.dim_);
    t.norm_ = LayerNorm::read(r, p + "norm", t.dim_);
    return t;
}

std::vector<float> TextEncoder::encode(const std::string& caption) const {
    const std::vector<int> ids = vocabulary_.encode(caption, max_tokens_);
    const int L = static_cast<int>(ids.size()), width = word_dim_ > 0 ? word_dim_ : dim_;
    std::vector<float> rows(static_cast<size_t>(L) * width);
    for (int i = 0; i < L; ++i) {
        const size_t from = static_cast<size_t>(ids[i]) * width;
        float* dst        = &rows[static_cast<size_t>(i) * width];
        if (!vectors_f16_.empty())
            io::half_to_float(&vectors_f16_[from], dst, width);
        else
            std::memcpy(dst, &vectors_f32_[from], width * sizeof(float));
    }
    std::vector<float> x(static_cast<size_t>(L) * dim_);
    if (word_dim_ > 0)
        word_proj_.forward(rows.data(), L, x.data());
    else
        x = rows;
    for (size_t i = 0; i < x.size(); ++i) x[i] += positions_[i];
    for (const auto& layer : layers_) layer.forward(x.data(), 1, L);
    std::vector<float> pooled(dim_, 0.f), out(dim_);
    for (int i = 0; i < L; ++i)
        for (int c = 0; c < dim_; ++c) pooled[c] += x[static_cast<size_t>(i) * dim_ + c];
    for (auto& v : pooled) v /= static_cast<float>(L);
    out_.forward(pooled.data(), 1, out.data());
    norm_.forward(out.data(), 1);
    return out;
}

}  // namespace phasefusion::infer
