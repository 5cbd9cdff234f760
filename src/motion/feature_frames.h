#pragma once

#include <cstddef>
#include <vector>

namespace phasefusion::motion {

// Per-frame feature vectors: [n_frames, dim], row-major float32 (as HumanML3D stores them).
struct FeatureFrames {
    int n_frames = 0;
    int dim      = 0;
    std::vector<float> values;  // [n_frames, dim]

    FeatureFrames() = default;
    FeatureFrames(int frames, int d)
        : n_frames(frames), dim(d), values(static_cast<size_t>(frames) * d, 0.f) {}

    float* row(int t) { return &values[static_cast<size_t>(t) * dim]; }
    const float* row(int t) const { return &values[static_cast<size_t>(t) * dim]; }
};

}  // namespace phasefusion::motion
