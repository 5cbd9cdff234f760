#pragma once

// The text tower of OpenAI's CLIP (Radford et al. 2021; openai/CLIP model.py encode_text) in
// native libtorch, loaded from the user's TorchScript archive (ViT-B-32.pt). The paper conditions
// the diffusion model on its frozen 512-d features (ViT-B/32: width 512, 12 layers, 8 heads,
// context 77, vocabulary 49408, embed_dim 512).

#include <torch/nn/module.h>
#include <torch/nn/pimpl.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace phasefusion::text {

// Sizes of the text tower, read from the archive's parameter shapes as openai/CLIP's build_model
// does: width from ln_final.weight, context from positional_embedding, vocabulary from
// token_embedding.weight, embed_dim from text_projection [width, embed_dim], layers from the
// transformer.resblocks.N indices, heads = width / 64.
struct ClipTextConfig {
    int width          = 512;
    int n_layers       = 12;
    int n_heads        = 8;
    int context_length = 77;
    int vocab_size     = 49408;
    int embed_dim      = 512;

    void validate() const;          // throws BadInput naming the field
    std::string to_string() const;  // "width 512, layers 12, heads 8, context 77, vocab 49408, embed 512"
};

// Parameters carry CLIP's own state-dict names (named_parameters() lists
// "transformer.resblocks.0.attn.in_proj_weight", ...) so loading is a name-for-name copy and an
// error can name the archive's entry. All parameters are fp32 and frozen (requires_grad false).
class ClipTextModelImpl : public torch::nn::Module {
  public:
    explicit ClipTextModelImpl(const ClipTextConfig& config);  // zero weights; see load_clip_text_model

    const ClipTextConfig& config() const { return config_; }

    // encode_text: ids [B, context_length] int64 (start token, BPE ids, end token, zero padding)
    // -> features [B, embed_dim] float32, taken at each row's argmax id (CLIP's end token is the
    // largest id). Not normalised, as encode_text returns them. Runs on the parameters' device.
    torch::Tensor forward(const torch::Tensor& ids);

    // A digest of the fp32 weights and sizes ("clip-text/1 ... 0123abcd..."), for cache keys: a
    // changed archive gives a different digest whatever its path or time stamp.
    std::string weights_digest() const;

  private:
    struct Block {
        torch::Tensor ln_1_weight, ln_1_bias;          // [W]
        torch::Tensor in_proj_weight, in_proj_bias;    // [3W, W], [3W] (q, k, v stacked)
        torch::Tensor out_proj_weight, out_proj_bias;  // [W, W], [W]
        torch::Tensor ln_2_weight, ln_2_bias;          // [W]
        torch::Tensor c_fc_weight, c_fc_bias;          // [4W, W], [4W]
        torch::Tensor c_proj_weight, c_proj_bias;      // [W, 4W], [W]
    };
    torch::Tensor add(const std::string& dotted_name, std::vector<int64_t> shape);

    ClipTextConfig config_;
    torch::Tensor token_embedding_;       // [V, W]
    torch::Tensor positional_embedding_;  // [C, W]
    std::vector<Block> blocks_;
    torch::Tensor ln_final_weight_, ln_final_bias_;  // [W]
    torch::Tensor text_projection_;                  // [W, E]
};
TORCH_MODULE(ClipTextModel);

// The names and shapes of every entry the text tower needs, in CLIP's state-dict naming.
struct ClipTextEntry {
    std::string name;
    std::vector<int64_t> shape;
};
std::vector<ClipTextEntry> clip_text_entries(const ClipTextConfig& config);

// Reads the text tower from an OpenAI CLIP TorchScript archive (ViT-B-32.pt and the other
// sizes), on the CPU whatever device the archive's graph names, with its fp16 weights cast to
// fp32. visual.* and logit_scale are ignored. Errors are BadInput with Where{archive, 0,
// "entry NAME"}: a missing entry, a wrong shape ("expected [512], got [514]"), a non-float
// entry, or a file that is not a TorchScript archive; a missing file is Io.
ClipTextModel load_clip_text_model(const std::filesystem::path& archive);

}  // namespace phasefusion::text
