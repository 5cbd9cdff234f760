#include "phase/pae_data.h"

#include <algorithm>

#include "core/error.h"
#include "motion/hml_layout.h"
#include "motion/hml_mirror.h"

namespace phasefusion::phase {

double time_control(int t, int T, int ts, int te, bool& periodic) {
    periodic = t >= ts && t <= te;
    if (periodic) return te > ts ? static_cast<double>(t - ts) / (te - ts) : 0.0;
    if (t < ts) return static_cast<double>(t) / ts;
    return static_cast<double>(T - 1 - t) / (T - 1 - te);
}

PAEData::PAEData(const data::DatasetDir& dir, const std::string& split, const PAEConfig& config,
                 const std::vector<float>& mean, const std::vector<float>& std, bool mirror)
    : config_(config) {
    std::vector<std::pair<std::string, motion::FeatureFrames>> clips;
    for (const auto& id : dir.split_ids(split)) {
        motion::FeatureFrames f = dir.read_features(id);
        if (dim_ == 0) dim_ = f.dim;
        PF_EXPECT_INPUT(f.dim == dim_ && static_cast<size_t>(f.dim) == mean.size(),
                        (Where{dir.features_path(id).string(), 0, "shape"}), "{} columns, expected {}", f.dim,
                        mean.size());
        if (f.n_frames < config.min_frames) {
            ++n_short_;
            continue;
        }
        if (mirror) {
            const auto& skeleton = f.dim == motion::kit_skeleton().feature_dim() ? motion::kit_skeleton()
                                                                                 : motion::t2m_skeleton();
            clips.emplace_back(id + "_M", motion::mirror_hml_features(f, skeleton));
        }
        clips.emplace_back(id, std::move(f));
    }
    for (auto& [id, f] : clips) {
        motion::FeatureFrames n = f;
        for (int t = 0; t < n.n_frames; ++t)
            for (int k = 0; k < n.dim; ++k) n.row(t)[k] = (n.row(t)[k] - mean[k]) / std[k];
        const int clip = static_cast<int>(ids_.size());
        ids_.push_back(id);
        n_frames_ += f.n_frames;
        // Windows: the whole clip when short enough, else overlapping windows ending on the last frame.
        std::vector<int> begins;
        if (f.n_frames <= config.window_frames) {
            begins.push_back(0);
        } else {
            for (int b = 0; b + config.window_frames <= f.n_frames; b += config.window_stride)
                begins.push_back(b);
            if (begins.back() + config.window_frames < f.n_frames)
                begins.push_back(f.n_frames - config.window_frames);
        }
        for (int b : begins) {
            PAEWindow w;
            w.clip   = clip;
            w.begin  = b;
            w.length = std::min(config.window_frames, f.n_frames - b);
            motion::FeatureFrames part(w.length, f.dim);
            std::copy(f.values.begin() + static_cast<long>(b) * f.dim,
                      f.values.begin() + static_cast<long>(b + w.length) * f.dim, part.values.begin());
            std::vector<double> d = pose_embedding(part, mean, std);
            int F                 = static_cast<int>(d.size() / w.length);
            SegmentConfig seg     = config.segments;
            seg.min_length        = std::min(seg.min_length, w.length - 1);
            w.pool                = find_segments(d, w.length, F, seg);
            windows_.push_back(std::move(w));
        }
        raw_.push_back(std::move(f));
        norm_.push_back(std::move(n));
    }
    PF_EXPECT_INPUT(!windows_.empty(), (Where{dir.root().string(), 0, split}),
                    "no clip of at least {} frames in this split", config.min_frames);
}

PAEBatch PAEData::make_batch(const std::vector<std::pair<int, int>>& items) const {
    const int64_t B = static_cast<int64_t>(items.size()), D = dim_, L = config_.encoder_frames;
    int64_t T = 0;
    for (auto [w, _] : items) T = std::max<int64_t>(T, windows_[w].length);
    std::vector<float> feats(B * T * D, 0.f), raw(B * T * D, 0.f), mask(B * T, 0.f), enc(B * D * L, 0.f),
        kk(B * T, 0.f);
    std::vector<uint8_t> per(B * T, 0);
    PAEBatch batch;
    for (int64_t i = 0; i < B; ++i) {
        const PAEWindow& w = windows_[items[i].first];
        const Segment& seg = w.pool[std::min<size_t>(items[i].second, w.pool.size() - 1)];
        const auto& n      = norm_[w.clip];
        const auto& r      = raw_[w.clip];
        for (int t = 0; t < T; ++t) {
            // Frames past the window's end repeat its last frame; the mask keeps them out of losses.
            int src = w.begin + std::min<int>(t, w.length - 1);
            std::copy(n.row(src), n.row(src) + D, feats.begin() + (i * T + t) * D);
            std::copy(r.row(src), r.row(src) + D, raw.begin() + (i * T + t) * D);
            mask[i * T + t] = t < w.length ? 1.f : 0.f;
            bool periodic   = false;
            kk[i * T + t]   = static_cast<float>(
                time_control(std::min<int>(t, w.length - 1), w.length, seg.ts, seg.te, periodic));
            per[i * T + t] = periodic;
        }
        // The primary segment [ts, te] resampled linearly to L frames for the encoder: [D, L].
        for (int64_t l = 0; l < L; ++l) {
            double x = seg.ts + (seg.te - seg.ts) * static_cast<double>(l) / static_cast<double>(L - 1);
            int x0 = static_cast<int>(x), x1 = std::min(x0 + 1, seg.te);
            double u = x - x0;
            for (int64_t k = 0; k < D; ++k)
                enc[(i * D + k) * L + l] =
                    static_cast<float>((1 - u) * n.row(w.begin + x0)[k] + u * n.row(w.begin + x1)[k]);
        }
        batch.lengths.push_back(w.length);
        batch.ts.push_back(seg.ts);
        batch.te.push_back(seg.te);
    }
    batch.features      = torch::from_blob(feats.data(), {B, T, D}, torch::kFloat).clone();
    batch.raw_features  = torch::from_blob(raw.data(), {B, T, D}, torch::kFloat).clone();
    batch.mask          = torch::from_blob(mask.data(), {B, T}, torch::kFloat).clone();
    batch.encoder_input = torch::from_blob(enc.data(), {B, D, L}, torch::kFloat).clone();
    batch.k             = torch::from_blob(kk.data(), {B, T}, torch::kFloat).clone();
    batch.periodic      = torch::from_blob(per.data(), {B, T}, torch::kUInt8).clone().to(torch::kBool);
    return batch;
}

PAEBatch PAEData::sample_batch(int batch_size, std::mt19937_64& rng) const {
    std::uniform_int_distribution<int> pick(0, static_cast<int>(windows_.size()) - 1);
    std::vector<std::pair<int, int>> items;
    for (int i = 0; i < batch_size; ++i) {
        int w = pick(rng);
        std::uniform_int_distribution<int> pool(0, static_cast<int>(windows_[w].pool.size()) - 1);
        items.emplace_back(w, pool(rng));
    }
    return make_batch(items);
}

}  // namespace phasefusion::phase
