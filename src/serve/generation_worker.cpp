#include "serve/generation_worker.h"

namespace phasefusion::serve {

std::unique_ptr<GenerationWorker> ModelWorker::load(const std::filesystem::path& model) {
    return std::make_unique<ModelWorker>(model::TextToMotion::load(model));
}

model::GeneratedMotion ModelWorker::generate(const model::GenerateRequest& request) const {
    return model_.generate(request);
}

model::GeneratedMotion ModelWorker::continue_motion(const model::ContinuationPoint& from,
                                                    const model::PromptSegment& next,
                                                    const model::GenerateRequest& options) const {
    return model::continue_motion(model_, from, next, options);
}

}  // namespace phasefusion::serve
