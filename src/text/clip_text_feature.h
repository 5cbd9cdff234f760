#pragma once

// A torch-free door to ClipTextEncoder for front ends that do not include libtorch's headers (the
// CLI's encode-text), so that they compile in a fraction of a second.

#include <filesystem>
#include <string>
#include <vector>

namespace phasefusion::text {

struct ClipTextFeature {
    int dim     = 0;
    double norm = 0;               // L2 norm of values (encode_text does not normalise)
    std::string encoder_identity;  // the weights' digest, as the feature cache keys it
    std::vector<float> values;     // [dim]
};

// Loads the archive and the vocabulary and encodes one caption; errors as ClipTextEncoder's.
ClipTextFeature encode_text_with_clip(const std::filesystem::path& archive,
                                      const std::filesystem::path& vocab_gz, const std::string& caption);

}  // namespace phasefusion::text
