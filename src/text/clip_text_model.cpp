#include "text/clip_text_model.h"

#include <torch/script.h>
#include <torch/torch.h>

#include <cmath>
#include <cstring>
#include <map>
#include <set>

#include "core/error.h"
#include "core/log.h"

namespace phasefusion::text {

namespace {

constexpr int kHeadWidth         = 64;  // CLIP: heads = width / 64
constexpr double kLayerNormEps   = 1e-5;
constexpr double kQuickGeluScale = 1.702;  // OpenAI CLIP's QuickGELU: x * sigmoid(1.702 x)

std::string shape_string(c10::IntArrayRef shape) {
    std::string s = "[";
    for (size_t i = 0; i < shape.size(); ++i) s += (i ? ", " : "") + std::to_string(shape[i]);
    return s + "]";
}

std::string block_prefix(int i) {
    return fmt::format("transformer.resblocks.{}.", i);
}

}  // namespace

void ClipTextConfig::validate() const {
    const Where w{"", 0, "clip text config"};
    PF_EXPECT_INPUT(width > 0 && width % kHeadWidth == 0, w,
                    "width {} is not a positive multiple of {} (CLIP uses heads = width / {})", width,
                    kHeadWidth, kHeadWidth);
    PF_EXPECT_INPUT(n_heads == width / kHeadWidth, w, "heads {} != width / {} = {}", n_heads, kHeadWidth,
                    width / kHeadWidth);
    PF_EXPECT_INPUT(n_layers > 0, w, "no transformer.resblocks.N entries (layers = {})", n_layers);
    PF_EXPECT_INPUT(context_length > 1, w, "context length {} is too small", context_length);
    PF_EXPECT_INPUT(vocab_size > 1, w, "vocabulary size {} is too small", vocab_size);
    PF_EXPECT_INPUT(embed_dim > 0, w, "embed_dim {} must be positive", embed_dim);
}

std::string ClipTextConfig::to_string() const {
    return fmt::format("width {}, layers {}, heads {}, context {}, vocab {}, embed {}", width, n_layers,
                       n_heads, context_length, vocab_size, embed_dim);
}

std::vector<ClipTextEntry> clip_text_entries(const ClipTextConfig& c) {
    const int64_t w              = c.width;
    std::vector<ClipTextEntry> e = {{"token_embedding.weight", {c.vocab_size, w}},
                                    {"positional_embedding", {c.context_length, w}}};
    for (int i = 0; i < c.n_layers; ++i) {
        const std::string p = block_prefix(i);
        e.push_back({p + "ln_1.weight", {w}});
        e.push_back({p + "ln_1.bias", {w}});
        e.push_back({p + "attn.in_proj_weight", {3 * w, w}});
        e.push_back({p + "attn.in_proj_bias", {3 * w}});
        e.push_back({p + "attn.out_proj.weight", {w, w}});
        e.push_back({p + "attn.out_proj.bias", {w}});
        e.push_back({p + "ln_2.weight", {w}});
        e.push_back({p + "ln_2.bias", {w}});
        e.push_back({p + "mlp.c_fc.weight", {4 * w, w}});
        e.push_back({p + "mlp.c_fc.bias", {4 * w}});
        e.push_back({p + "mlp.c_proj.weight", {w, 4 * w}});
        e.push_back({p + "mlp.c_proj.bias", {w}});
    }
    e.push_back({"ln_final.weight", {w}});
    e.push_back({"ln_final.bias", {w}});
    e.push_back({"text_projection", {w, c.embed_dim}});
    return e;
}

// Registers a frozen parameter under its dotted CLIP name by nesting empty modules, because
// torch::nn::Module forbids dots in a parameter's own name.
torch::Tensor ClipTextModelImpl::add(const std::string& dotted_name, std::vector<int64_t> shape) {
    torch::nn::Module* parent = this;
    size_t begin              = 0;
    for (size_t dot; (dot = dotted_name.find('.', begin)) != std::string::npos; begin = dot + 1) {
        const std::string part = dotted_name.substr(begin, dot - begin);
        std::shared_ptr<torch::nn::Module> child;
        for (const auto& item : parent->named_children())
            if (item.key() == part) child = item.value();
        if (!child) child = parent->register_module(part, std::make_shared<torch::nn::Module>(part));
        parent = child.get();
    }
    return parent->register_parameter(dotted_name.substr(begin), torch::zeros(shape),
                                      /*requires_grad=*/false);
}

ClipTextModelImpl::ClipTextModelImpl(const ClipTextConfig& config) : config_(config) {
    config_.validate();
    const int64_t w       = config_.width;
    token_embedding_      = add("token_embedding.weight", {config_.vocab_size, w});
    positional_embedding_ = add("positional_embedding", {config_.context_length, w});
    for (int i = 0; i < config_.n_layers; ++i) {
        const std::string p = block_prefix(i);
        Block b;
        b.ln_1_weight     = add(p + "ln_1.weight", {w});
        b.ln_1_bias       = add(p + "ln_1.bias", {w});
        b.in_proj_weight  = add(p + "attn.in_proj_weight", {3 * w, w});
        b.in_proj_bias    = add(p + "attn.in_proj_bias", {3 * w});
        b.out_proj_weight = add(p + "attn.out_proj.weight", {w, w});
        b.out_proj_bias   = add(p + "attn.out_proj.bias", {w});
        b.ln_2_weight     = add(p + "ln_2.weight", {w});
        b.ln_2_bias       = add(p + "ln_2.bias", {w});
        b.c_fc_weight     = add(p + "mlp.c_fc.weight", {4 * w, w});
        b.c_fc_bias       = add(p + "mlp.c_fc.bias", {4 * w});
        b.c_proj_weight   = add(p + "mlp.c_proj.weight", {w, 4 * w});
        b.c_proj_bias     = add(p + "mlp.c_proj.bias", {w});
        blocks_.push_back(std::move(b));
    }
    ln_final_weight_ = add("ln_final.weight", {w});
    ln_final_bias_   = add("ln_final.bias", {w});
    text_projection_ = add("text_projection", {w, config_.embed_dim});
}

torch::Tensor ClipTextModelImpl::forward(const torch::Tensor& ids_in) {
    const int64_t n_ctx = config_.context_length, w = config_.width, n_heads = config_.n_heads;
    const Where where{"", 0, "token ids"};
    PF_EXPECT_INPUT(ids_in.dim() == 2 && ids_in.size(1) == n_ctx, where, "expected [B, {}], got {}", n_ctx,
                    shape_string(ids_in.sizes()));
    PF_EXPECT_INPUT(ids_in.scalar_type() == torch::kLong, where, "expected int64 ids, got {}",
                    c10::toString(ids_in.scalar_type()));
    const int64_t n_batch = ids_in.size(0);
    if (n_batch == 0) return torch::zeros({0, config_.embed_dim}, token_embedding_.options());
    const torch::Tensor ids = ids_in.to(token_embedding_.device());
    const int64_t lo = ids.min().item<int64_t>(), hi = ids.max().item<int64_t>();
    PF_EXPECT_INPUT(lo >= 0 && hi < config_.vocab_size, where, "ids must lie in [0, {}), got [{}, {}]",
                    config_.vocab_size, lo, hi);

    // Additive causal mask: token i attends to tokens <= i only (CLIP's build_attention_mask).
    const torch::Tensor mask =
        torch::full({n_ctx, n_ctx}, -std::numeric_limits<float>::infinity(), token_embedding_.options())
            .triu(1);  // [C, C]
    const int64_t head_dim = w / n_heads;
    const double q_scale   = 1.0 / std::sqrt(static_cast<double>(head_dim));

    torch::Tensor x        = torch::embedding(token_embedding_, ids) + positional_embedding_;  // [B, C, W]
    const auto split_heads = [&](const torch::Tensor& t) {                                     // [B, C, W]
        return t.reshape({n_batch, n_ctx, n_heads, head_dim}).transpose(1, 2);                 // [B, H, C, D]
    };
    for (const Block& b : blocks_) {
        // nn.MultiheadAttention with q = k = v = ln_1(x): one stacked in-projection, q scaled
        // by 1/sqrt(head_dim), softmax over keys, heads concatenated, out-projection.
        torch::Tensor h = torch::layer_norm(x, {w}, b.ln_1_weight, b.ln_1_bias, kLayerNormEps);
        const auto qkv  = torch::linear(h, b.in_proj_weight, b.in_proj_bias).chunk(3, -1);  // 3 x [B, C, W]
        const torch::Tensor q = split_heads(qkv[0]) * q_scale, k = split_heads(qkv[1]),
                            v = split_heads(qkv[2]);
        const torch::Tensor attn =
            torch::softmax(torch::matmul(q, k.transpose(-2, -1)) + mask, -1);     // [B, H, C, C]
        h = torch::matmul(attn, v).transpose(1, 2).reshape({n_batch, n_ctx, w});  // [B, C, W]
        x = x + torch::linear(h, b.out_proj_weight, b.out_proj_bias);

        h = torch::linear(torch::layer_norm(x, {w}, b.ln_2_weight, b.ln_2_bias, kLayerNormEps), b.c_fc_weight,
                          b.c_fc_bias);  // [B, C, 4W]
        h = h * torch::sigmoid(kQuickGeluScale * h);
        x = x + torch::linear(h, b.c_proj_weight, b.c_proj_bias);
    }
    x = torch::layer_norm(x, {w}, ln_final_weight_, ln_final_bias_, kLayerNormEps);
    // encode_text takes the features at the end token, which has the largest id in each row.
    const torch::Tensor eot  = ids.argmax(-1);                         // [B]
    const torch::Tensor rows = torch::arange(n_batch, ids.options());  // [B]
    return torch::matmul(x.index({rows, eot}), text_projection_);      // [B, E]
}

std::string ClipTextModelImpl::weights_digest() const {
    // FNV-1a over 8-byte words of every parameter in name order: fast enough for the 63 M
    // weights of ViT-B/32's text tower (one pass), and any changed weight changes the digest.
    uint64_t h     = 0xcbf29ce484222325ull;
    const auto mix = [&h](uint64_t v) {
        h ^= v;
        h *= 0x100000001b3ull;
    };
    for (const auto& item : named_parameters()) {
        const torch::Tensor t = item.value().detach().to(torch::kCPU, torch::kFloat32).contiguous();
        for (char c : item.key()) mix(static_cast<unsigned char>(c));
        const auto* bytes = static_cast<const unsigned char*>(t.data_ptr());
        const size_t n    = static_cast<size_t>(t.numel()) * sizeof(float);
        size_t i          = 0;
        for (; i + 8 <= n; i += 8) {
            uint64_t word;
            std::memcpy(&word, bytes + i, 8);
            mix(word);
        }
        for (; i < n; ++i) mix(bytes[i]);
    }
    return fmt::format("clip-text/1 {:016x} ({})", h, config_.to_string());
}

ClipTextModel load_clip_text_model(const std::filesystem::path& archive) {
    const std::string file = archive.string();
    if (!std::filesystem::is_regular_file(archive))
        throw Error(ErrorKind::Io, Where{file, 0, ""}, "cannot open the CLIP archive: no such file");

    // torch::jit::load rather than reading the zip ourselves: the archive's tensors are named
    // only through its pickled module tree (data.pkl), which libtorch's restricted unpickler
    // rebuilds for every archive version PyTorch has written (OpenAI's is a 1.7-era TorchScript
    // zip) without executing arbitrary pickle code. Loading to kCPU remaps the CUDA storages the
    // real archive was saved with; its graph (CUDA and fp16 constants) is never run.
    torch::jit::Module module;
    try {
        module = torch::jit::load(file, torch::kCPU);
    } catch (const c10::Error& e) {
        PF_FAIL_INPUT((Where{file, 0, ""}),
                      "not a TorchScript archive that libtorch can read (expected OpenAI's CLIP .pt, "
                      "e.g. ViT-B-32.pt): {}",
                      e.what_without_backtrace());
    }

    // Parameters, buffers and plain tensor attributes alike: a traced archive may keep some
    // weights as attributes. visual.* (the image tower) is never needed.
    std::map<std::string, torch::Tensor> entries;
    for (const auto& a : module.named_attributes(/*recurse=*/true))
        if (a.value.isTensor() && !a.name.starts_with("visual.")) entries[a.name] = a.value.toTensor();

    const auto entry = [&](const std::string& name) -> const torch::Tensor& {
        const auto it = entries.find(name);
        PF_EXPECT_INPUT(it != entries.end(), (Where{file, 0, "entry " + name}),
                        "missing from the archive (not an OpenAI CLIP archive, or a truncated one)");
        return it->second;
    };
    const auto expect_rank = [&](const std::string& name, int64_t rank) -> const torch::Tensor& {
        const torch::Tensor& t = entry(name);
        PF_EXPECT_INPUT(t.dim() == rank, (Where{file, 0, "entry " + name}), "expected {} dimensions, got {}",
                        rank, shape_string(t.sizes()));
        return t;
    };

    // Sizes as build_model reads them, except the width: from token_embedding.weight rather than
    // ln_final.weight, so that a mis-sized ln_final is reported as that entry's wrong shape.
    ClipTextConfig config;
    const torch::Tensor& tokens   = expect_rank("token_embedding.weight", 2);
    const torch::Tensor& position = expect_rank("positional_embedding", 2);
    const torch::Tensor& project  = expect_rank("text_projection", 2);
    config.width                  = static_cast<int>(tokens.size(1));
    PF_EXPECT_INPUT(config.width % kHeadWidth == 0, (Where{file, 0, "entry token_embedding.weight"}),
                    "width {} is not a multiple of {} (CLIP's heads = width / {})", config.width, kHeadWidth,
                    kHeadWidth);
    config.vocab_size     = static_cast<int>(tokens.size(0));
    config.context_length = static_cast<int>(position.size(0));
    config.embed_dim      = static_cast<int>(project.size(1));
    config.n_heads        = config.width / kHeadWidth;
    std::set<int> layer_ids;
    const std::string resblocks = "transformer.resblocks.";
    for (const auto& [name, t] : entries) {
        if (!name.starts_with(resblocks)) continue;
        const size_t end = name.find('.', resblocks.size());
        try {
            layer_ids.insert(std::stoi(name.substr(resblocks.size(), end - resblocks.size())));
        } catch (const std::exception&) {
            PF_FAIL_INPUT((Where{file, 0, "entry " + name}), "expected transformer.resblocks.N.*");
        }
    }
    config.n_layers = layer_ids.empty() ? 0 : *layer_ids.rbegin() + 1;
    try {
        config.validate();
    } catch (Error& e) {
        e.set_file_if_empty(file);
        throw;
    }

    ClipTextModel model(config);
    torch::NoGradGuard no_grad;
    auto params = model->named_parameters();
    for (const ClipTextEntry& e : clip_text_entries(config)) {
        const torch::Tensor& t = entry(e.name);
        PF_EXPECT_INPUT(t.sizes() == c10::IntArrayRef(e.shape), (Where{file, 0, "entry " + e.name}),
                        "expected {}, got {} (for {})", shape_string(e.shape), shape_string(t.sizes()),
                        config.to_string());
        PF_EXPECT_INPUT(t.is_floating_point(), (Where{file, 0, "entry " + e.name}),
                        "expected a floating-point tensor, got {}", c10::toString(t.scalar_type()));
        params[e.name].copy_(t.to(torch::kFloat32));
    }
    log::debug("clip", "{}: text tower {}", file, config.to_string());
    return model;
}

}  // namespace phasefusion::text
