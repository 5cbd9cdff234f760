#include "eval/pae_reconstruction_error.h"

#include <torch/torch.h>

#include <algorithm>

#include "core/error.h"
#include "motion/hml_layout.h"
#include "phase/pae_data.h"
#include "phase/phase_codec.h"
#include "phase/segments.h"
#include "phase/torch_hml.h"

namespace phasefusion::eval {

std::vector<double> pae_reconstruction_error(const phase::PhaseCodec& pae, const motion::FeatureFrames& raw) {
    const int T = raw.n_frames, D = raw.dim;
    PF_EXPECT_INPUT(D == pae.feature_dim(), (Where{"", 0, "features"}), "{} features, the PAE reads {}", D,
                    pae.feature_dim());
    PF_EXPECT_INPUT(T >= 2, (Where{"", 0, "frames"}), "needs >= 2 frames, got {}", T);
    const auto &mean = pae.mean(), &std = pae.std();
    motion::FeatureFrames norm = raw;
    for (int t = 0; t < T; ++t)
        for (int k = 0; k < D; ++k) norm.row(t)[k] = (norm.row(t)[k] - mean[k]) / std[k];

    const std::vector<double> d = phase::pose_embedding(raw, mean, std);
    phase::SegmentConfig seg    = pae.config().segments;
    seg.min_length              = std::min(seg.min_length, T - 1);
    const phase::Segment best   = phase::find_segments(d, T, static_cast<int>(d.size() / T), seg).front();
    const int L                 = pae.config().encoder_frames;
    std::vector<float> enc      = phase::resample_segment(norm, best.ts, best.te, L);

    std::vector<float> k(static_cast<size_t>(T));
    std::vector<uint8_t> periodic(static_cast<size_t>(T));
    for (int t = 0; t < T; ++t) {
        bool p      = false;
        k[t]        = static_cast<float>(phase::time_control(t, T, best.ts, best.te, p));
        periodic[t] = p;
    }
    torch::NoGradGuard no_grad;
    auto input = torch::from_blob(enc.data(), {1, D, L}, torch::kFloat);
    auto kt    = torch::from_blob(k.data(), {1, T}, torch::kFloat);
    auto pt    = torch::from_blob(periodic.data(), {1, T}, torch::kUInt8).to(torch::kBool);
    auto recon =
        pae.decode(pae.encode(input), kt, pt) * torch::tensor(std) + torch::tensor(mean);  // [1, T, D]
    auto given = torch::from_blob(const_cast<float*>(raw.values.data()), {1, T, D}, torch::kFloat);
    const motion::HmlLayout layout((D - 8) / 12 + 1);  // D = 12 J - 1
    auto err = phase::mpjpe_per_frame(recon, given, layout, phase::JointFrame::RootRelative)
                   .squeeze(0)
                   .to(torch::kDouble)
                   .contiguous();
    return std::vector<double>(err.data_ptr<double>(), err.data_ptr<double>() + T);
}

}  // namespace phasefusion::eval
