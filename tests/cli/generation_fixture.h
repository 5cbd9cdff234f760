#pragma once

// What the text-to-motion CLI tests share: the tiny generation model's word vectors and config.
#include <filesystem>

#include "support/temp_dir.h"

namespace phasefusion::test {

// A word-vector file in the npm package's layout: 4-d vectors, "walks" and "ambles" close together.
// dir/vectors.json.
std::filesystem::path tiny_word_vectors(const TempDir& dir);

// A text-to-motion configuration (1-layer 32-d denoiser, timing head, mirrored clips, the word
// vectors above) that train-diffusion fits in seconds: dir/gen.json (and dir/vectors.json).
std::filesystem::path tiny_generation_config(const TempDir& dir);

}  // namespace phasefusion::test
