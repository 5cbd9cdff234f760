#pragma once

// TextToMotion's state, shared by its torch-free part (text_to_motion.cpp) and the libtorch-only
// accessors (text_to_motion_torch.cpp). Not for other users.

#include <memory>
#include <mutex>

#include "model/generation_backend.h"
#include "model/text_to_motion.h"

namespace phasefusion::model {

struct TextToMotion::Impl {
    ModelInfo info;
    std::unique_ptr<GenerationBackend> backend;
    // codec() on a torch-free backend: a phase::PhaseCodec, typed only in the libtorch part.
    mutable std::mutex torch_mutex;
    mutable std::shared_ptr<void> torch_codec;
};

}  // namespace phasefusion::model
