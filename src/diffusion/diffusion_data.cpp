#include "diffusion/diffusion_data.h"

#include <torch/torch.h>

#include <filesystem>

#include "core/error.h"

namespace phasefusion::diffusion {

std::string mirror_caption(const std::string& caption) {
    std::string out;
    size_t i       = 0;
    auto is_letter = [](char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z'); };
    while (i < caption.size()) {
        if (!is_letter(caption[i])) {
            out += caption[i++];
            continue;
        }
        size_t j = i;
        while (j < caption.size() && is_letter(caption[j])) ++j;
        std::string word = caption.substr(i, j - i), lower;
        for (char c : word) lower += static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
        const char* swap = lower == "left" ? "right" : lower == "right" ? "left" : nullptr;
        if (swap) {
            std::string w = swap;
            if (word[0] >= 'A' && word[0] <= 'Z') w[0] = static_cast<char>(w[0] - 'a' + 'A');
            out += w;
        } else {
            out += word;
        }
        i = j;
    }
    return out;
}

DiffusionData::DiffusionData(const data::DatasetDir& dir, const std::string& split,
                             const phase::PhaseCodec& codec, bool all_pool_entries, bool mirror)
    : windows_(dir, split, codec.config(), codec.mean(), codec.std(), mirror) {
    for (const auto& id : windows_.ids()) {
        const bool mirrored         = mirror && id.size() > 2 && id.compare(id.size() - 2, 2, "_M") == 0;
        const std::string source_id = mirrored ? id.substr(0, id.size() - 2) : id;
        std::vector<std::string> texts;
        if (std::filesystem::exists(dir.texts_path(source_id)))
            for (const auto& c : dir.read_captions(source_id))
                texts.push_back(mirrored ? mirror_caption(c.text) : c.text);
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
    std::vector<float> timing;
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
        for (size_t k = 0; k < chunk.size(); ++k) {
            period_sum += b.te[k] - b.ts[k];
            timing.insert(timing.end(), {static_cast<float>(b.te[k] - b.ts[k]), static_cast<float>(b.ts[k]),
                                         static_cast<float>(b.lengths[k] - 1 - b.te[k])});
        }
    }
    x0_          = torch::cat(xs).contiguous();
    poses_       = torch::cat(ps).contiguous();
    mean_period_ = period_sum / static_cast<double>(items_.size());
    timing_ =
        torch::from_blob(timing.data(), {static_cast<int64_t>(items_.size()), 3}, torch::kFloat).clone();
}

const std::string& DiffusionData::clip_id(int sample) const {
    return windows_.ids()[windows_.windows()[items_[sample].first].clip];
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
