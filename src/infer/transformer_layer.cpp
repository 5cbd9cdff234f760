#include "infer/transformer_layer.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"
#include "io/bundle_file.h"

namespace phasefusion::infer {

TransformerLayer TransformerLayer::read(const io::BundleReader& r, const std::string& p, int d, int n_heads) {
    PF_EXPECT_INPUT(n_heads >= 1 && d % n_heads == 0, (Where{r.source(), 0, p + "self_attn"}),
                    "d_model {} is not a multiple of {} heads", d, n_heads);
    TransformerLayer t;
    t.d_       = d;
    t.n_heads_ = n_heads;
    // nn.MultiheadAttention keeps q, k, v in one [3d, d] matrix, not a Linear of its own.
    t.in_proj_  = Linear::read(r, p + "self_attn.in_proj_weight", p + "self_attn.in_proj_bias", d, 3 * d);
    t.out_proj_ = Linear::read(r, p + "self_attn.out_proj", d, d);
    t.linear1_  = Linear::read(r, p + "linear1", d, -1);
    t.linear2_  = Linear::read(r, p + "linear2", t.linear1_.out, d);
    t.norm1_    = LayerNorm::read(r, p + "norm1", d);
    t.norm2_    = LayerNorm::read(r, p + "norm2", d);
    return t;
}

void TransformerLayer::forward(float* x, int B, int L, const uint8_t* key_pad) const {
    const int d = d_, H = n_heads_, hd = d / H, rows = B * L;
    std::vector<float> qkv(static_cast<size_t>(rows) * 3 * d), att(static_cast<size_t>(rows) * d),
        proj(static_cast<size_t>(rows) * d), scores(L);
    in_proj_.forward(x, rows, qkv.data());
    // Scaled as torch scales it: q times 1/sqrt(head_dim) before the dot products.
    const float scale = 1.0f / std::sqrt(static_cast<float>(hd));
    for (int i = 0; i < rows; ++i)
        for (int c = 0; c < d; ++c) qkv[static_cast<size_t>(i) * 3 * d + c] *= scale;
    for (int b = 0; b < B; ++b)
        for (int h = 0; h < H; ++h)
            for (int i = 0; i < L; ++i) {
                const float* q = &qkv[(static_cast<size_t>(b) * L + i) * 3 * d + h * hd];
                float mx       = -std::numeric_limits<float>::infinity();
                for (int j = 0; j < L; ++j) {
                    if (key_pad && key_pad[b * L + j]) {
                        scores[j] = -std::numeric_limits<float>::infinity();
                        continue;
                    }
                    const float* k = &qkv[(static_cast<size_t>(b) * L + j) * 3 * d + d + h * hd];
                    float s        = 0;
                    for (int c = 0; c < hd; ++c) s += q[c] * k[c];
                    scores[j] = s;
                    mx        = std::max(mx, s);
                }
                float sum = 0;
                for (int j = 0; j < L; ++j) {
                    scores[j] = std::isinf(scores[j]) && scores[j] < 0 ? 0.f : std::exp(scores[j] - mx);
                    sum += scores[j];
                }
                float* o = &att[(static_cast<size_t>(b) * L + i) * d + h * hd];
                std::fill(o, o + hd, 0.f);
                for (int j = 0; j < L; ++j) {
                    const float w = scores[j] / sum;
                    if (w == 0) continue;
                    const float* v = &qkv[(static_cast<size_t>(b) * L + j) * 3 * d + 2 * d + h * hd];
                    for (int c = 0; c < hd; ++c) o[c] += w * v[c];
                }
            }
    out_proj_.forward(att.data(), rows, proj.data());
    for (size_t i = 0; i < proj.size(); ++i) x[i] += proj[i];
    norm1_.forward(x, rows);
    std::vector<float> hidden(static_cast<size_t>(rows) * linear1_.out);
    linear1_.forward(x, rows, hidden.data());
    gelu_inplace(hidden.data(), hidden.size());
    linear2_.forward(hidden.data(), rows, proj.data());
    for (size_t i = 0; i < proj.size(); ++i) x[i] += proj[i];
    norm2_.forward(x, rows);
}

}  // namespace phasefusion::infer
