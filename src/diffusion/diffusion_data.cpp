#include "diffusion/diffusion_data.h"

#include <torch/torch.h>

#include <filesystem>

#include "core/error.h"

namespace phasefusion::diffusion {

DiffusionData::DiffusionData(const data::DatasetDir& dir, const std::string& split,
                             const phase::PhaseCodec& codec, bool all_pool_entries)
    : windows_(dir, split, codec.config(), codec.mean(), codec.std()) {
    for (const auto& id : windows_.ids()) {
        std::vector<std::string> texts;
        if (std::filesystem::exists(dir.texts_path(id)))
            for (const auto& c : dir.read_captions(id)) texts.push_back(c.text);
        if (texts.empty()) texts.emplace_back();
        clip_captions_.push_back(std::move(texts));
    }
    const auto& ws = windows_.windows();
    for (size_t w = 0; w < ws.size(); ++w) {
        const size_t n = all_pool_entries ? ws[w].pool.size() : 1;
        for (size_t k = 0; k < n; ++k) items_.emplace_back(static_cast<int>(w), static_cast<int>(k));
    }
    torch::NoGradGuard no_grad;
    std::vector<torch::Tensor> xs, ps;
    double period_sum       = 0;
    constexpr size_t kChunk = 256;
    for (size_t i = 0; i < items_.size(); i += kChunk) {
        std::vector<std::pair<int, int>> chunk(
            items_.begin() + static_cast<long>(i),
            items_.begin() + static_cast<long>(std::min(items_.size(), i + kChunk)));
        phase::PAEBatch b = windows_.make_batch(chunk);
        xs.push_back(codec.encode(b.encoder_input));
        auto ts = torch::tensor(std::vector<int64_t>(b.ts.begin(), b.ts.end()), torch::kLong);
        ps.push_back(b.features.index({torch::arange(static_cast<int64_t>(chunk.size())), ts}));  // [b, D]
        for (size_t k = 0; k < chunk.size(); ++k) period_sum += b.te[k] - b.ts[k];
    }
    x0_          = torch::cat(xs).contiguous();
    poses_       = torch::cat(ps).contiguous();
    mean_period_ = period_sum / static_cast<double>(items_.size());
}

const std::vector<std::string>& DiffusionData::captions(int sample) const {
    return clip_captions_[windows_.windows()[items_[sample].first].clip];
}

std::vector<std::string> DiffusionData::all_captions() const {
    std::vector<std::string> out;
    for (const auto& c : clip_captions_) out.insert(out.end(), c.begin(), c.end());
    return out;
}

}  // namespace phasefusion::diffusion
