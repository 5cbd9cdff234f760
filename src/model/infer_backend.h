#pragma once

#include <filesystem>
#include <memory>

#include "infer/infer_model.h"
#include "model/generation_backend.h"

namespace phasefusion::model {

// The torch-free runtime (src/infer) behind the pipeline: what generate, sample and serve use.
class InferBackend : public GenerationBackend {
  public:
    explicit InferBackend(infer::InferModel model) : model_(std::move(model)) {}
    static std::unique_ptr<InferBackend> load(const std::filesystem::path& model);

    int n_phases() const override { return model_.n_phases(); }
    int feature_dim() const override { return model_.pose_dim(); }
    int signal_channels() const override { return model_.decoder().signal_channels(); }
    int diffusion_steps() const override { return model_.config().diffusion_steps; }
    std::string text_encoder() const override { return model_.config().text_encoder; }
    const text::WordVocabulary* vocabulary() const override { return &model_.text_encoder().vocabulary(); }
    void set_threads(int n) const override;

    std::vector<float> text_feature(const std::string& text) const override;
    Timing predict_timing(const std::string& text) const override;
    std::vector<float> sample_phase_params(const std::string& text, const std::vector<float>& raw_pose,
                                           const infer::SamplingOptions& options) const override;
    std::vector<float> signal(const std::vector<float>& X, const std::vector<float>& k,
                              const std::vector<uint8_t>& periodic, int G, int T) const override;
    std::vector<float> decode_signal(const std::vector<float>& signal, int G, int T) const override;
    int receptive_radius() const override { return model_.decoder().receptive_radius(); }

    const infer::InferModel& model() const { return model_; }

  private:
    infer::InferModel model_;
};

}  // namespace phasefusion::model
