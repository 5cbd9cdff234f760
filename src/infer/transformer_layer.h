#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "infer/dense_ops.h"

namespace phasefusion::infer {

// torch.nn.TransformerEncoderLayer as the denoiser and the built-in text encoder build it: post-norm,
// GELU, batch second in torch but [B, L, d] here; no dropout (eval). Weights under PREFIX.self_attn.*,
// PREFIX.linear1/2, PREFIX.norm1/2, the names the module saves.
class TransformerLayer {
  public:
    static TransformerLayer read(const io::BundleReader& r, const std::string& prefix, int d_model,
                                 int n_heads);

    // x [B, L, d] in place. key_pad [B, L] (nonzero: the key is padding) or nullptr.
    void forward(float* x, int B, int L, const uint8_t* key_pad = nullptr) const;
    int d_model() const { return d_; }
    int ff_dim() const { return linear1_.out; }

  private:
    int d_ = 0, n_heads_ = 1;
    Linear in_proj_, out_proj_, linear1_, linear2_;
    LayerNorm norm1_, norm2_;
};

}  // namespace phasefusion::infer
