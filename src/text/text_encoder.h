#pragma once

#include <torch/torch.h>

#include <string>
#include <vector>

namespace phasefusion::text {

// The one face every text encoder shows the diffusion model: captions in, one feature vector per
// caption out. CLIP is frozen (features can be cached per caption); the built-in encoder trains
// with the denoiser, so its parameters() are non-empty and its features must not be cached.
class TextEncoderImpl : public torch::nn::Module {
  public:
    virtual int dim() const        = 0;
    virtual bool trainable() const = 0;
    // [B, dim()] for B captions.
    virtual torch::Tensor encode(const std::vector<std::string>& captions) = 0;
};

}  // namespace phasefusion::text
