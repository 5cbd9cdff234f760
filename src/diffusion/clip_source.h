#pragma once

#include <filesystem>

namespace phasefusion::diffusion {

// The frozen CLIP text tower (config.text_encoder "clip"): the user's TorchScript archive
// (ViT-B-32.pt) and BPE vocabulary. The model bundle records both paths and the weights' digest
// (never the 63 M weights); loading checks the digest.
struct ClipSource {
    std::filesystem::path archive, vocab;
    bool empty() const { return archive.empty(); }
};

}  // namespace phasefusion::diffusion
