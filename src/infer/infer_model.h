#pragma once

#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "diffusion/diffusion_config.h"
#include "infer/denoiser.h"
#include "infer/pae_decoder.h"
#include "infer/phase_sampler.h"
#include "infer/text_encoder.h"

namespace phasefusion::infer {

// Everything generation needs from a model, read without libtorch: the packed model file
// (model/model_file.h) or a MODEL_DIR with pae.pfb and diffusion.pfb, by the entry names the torch
// modules save. Immutable after load: const use from several threads is safe.
class InferModel {
  public:
    static InferModel load(const std::filesystem::path& model);
    // A packed model file already in memory (generation reads the file once).
    static InferModel from_packed(const io::BundleReader& bundle);

    const diffusion::DiffusionConfig& config() const { return config_; }
    int n_phases() const { return n_phases_; }
    int pose_dim() const { return pose_dim_; }
    double period_frames() const { return period_frames_; }
    const TextEncoder& text_encoder() const { return *text_; }
    const Denoiser& denoiser() const { return *denoiser_; }
    const PAEDecoder& decoder() const { return *decoder_; }
    const ScheduleTable& schedule() const { return schedule_; }

    std::vector<float> text_feature(const std::string& caption) const { return text_->encode(caption); }
    // The timing head's frames (period, lead-in, lead-out); without a head: period_frames, 0, 0.
    struct Timing {
        double period = 0, lead_in = 0, lead_out = 0;
    };
    Timing predict_timing(const std::vector<float>& text_feature) const;
    // Phase parameters X [3, M] (a, p, o) for one caption's feature; raw_pose [D] (un-normalised
    // features) or empty.
    std::vector<float> sample_phase_params(const std::vector<float>& text_feature,
                                           const std::vector<float>& raw_pose,
                                           const SamplingOptions& o) const;

  private:
    static InferModel build(const io::BundleReader& pae, const io::BundleReader& diffusion,
                            const nlohmann::json& pae_config, const nlohmann::json& diffusion_doc,
                            const std::string& stats_prefix, const std::string& diffusion_prefix);

    diffusion::DiffusionConfig config_;
    int n_phases_ = 0, pose_dim_ = 0;
    double period_frames_ = 0;
    std::vector<float> latent_mean_, latent_std_;  // [3, M]
    std::vector<float> motion_mean_, motion_std_;  // [D] pose normalisation
    std::optional<TextEncoder> text_;
    std::optional<Denoiser> denoiser_;
    std::optional<PAEDecoder> decoder_;
    std::optional<Linear> timing1_, timing2_;
    ScheduleTable schedule_;
};

}  // namespace phasefusion::infer
