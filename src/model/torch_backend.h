#pragma once

#include <filesystem>
#include <memory>

#include "model/generation_backend.h"
#include "model/motion_generator.h"

namespace phasefusion::model {

// libtorch behind the pipeline: the training-side tools, CLIP models and the reference the
// torch-free runtime is tested against.
class TorchBackend : public GenerationBackend {
  public:
    TorchBackend(DiffusionModel model, phase::PhaseCodec codec);
    // A packed model file or a MODEL_DIR, as TextToMotion::load reads them.
    static std::unique_ptr<TorchBackend> load(const std::filesystem::path& model);

    int n_phases() const override;
    int feature_dim() const override;
    int signal_channels() const override;
    int diffusion_steps() const override;
    std::string text_encoder() const override;
    const text::WordVocabulary* vocabulary() const override;
    void set_threads(int n) const override;

    std::vector<float> text_feature(const std::string& text) const override;
    Timing predict_timing(const std::string& text) const override;
    std::vector<float> sample_phase_params(const std::string& text, const std::vector<float>& raw_pose,
                                           const infer::SamplingOptions& options) const override;
    std::vector<float> signal(const std::vector<float>& X, const std::vector<float>& k,
                              const std::vector<uint8_t>& periodic, int G, int T) const override;
    std::vector<float> decode_signal(const std::vector<float>& signal, int G, int T) const override;
    int receptive_radius() const override;

    const MotionGenerator& generator() const { return gen_; }

  private:
    MotionGenerator gen_;
    text::WordVocabulary vocabulary_;
};

}  // namespace phasefusion::model
