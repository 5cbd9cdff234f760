#pragma once

#include <filesystem>
#include <memory>

#include "model/motion_continuation.h"
#include "model/text_to_motion.h"

namespace phasefusion::serve {

// What one worker thread of the server generates with. The server runs the loaded model
// (ModelWorker); its tests give one that fails or stalls on purpose, so that the paths a real
// failure takes (a stream closed with a reason, a job cancelled) are exercised.
class GenerationWorker {
  public:
    virtual ~GenerationWorker() = default;

    virtual model::GeneratedMotion generate(const model::GenerateRequest& request) const = 0;
    // model::continue_motion on this worker's model.
    virtual model::GeneratedMotion continue_motion(const model::ContinuationPoint& from,
                                                   const model::PromptSegment& next,
                                                   const model::GenerateRequest& options) const = 0;
    virtual const model::ModelInfo& info() const                                                = 0;
    virtual int feature_dim() const                                                             = 0;
};

// A model loaded once per worker: TextToMotion::generate is const but runs modules whose
// thread-safety under concurrent calls we have not established, so no two threads share one.
class ModelWorker final : public GenerationWorker {
  public:
    explicit ModelWorker(model::TextToMotion model) : model_(std::move(model)) {}
    static std::unique_ptr<GenerationWorker> load(const std::filesystem::path& model);

    model::GeneratedMotion generate(const model::GenerateRequest& request) const override;
    model::GeneratedMotion continue_motion(const model::ContinuationPoint& from,
                                           const model::PromptSegment& next,
                                           const model::GenerateRequest& options) const override;
    const model::ModelInfo& info() const override { return model_.info(); }
    int feature_dim() const override { return model_.feature_dim(); }

  private:
    model::TextToMotion model_;
};

}  // namespace phasefusion::serve
