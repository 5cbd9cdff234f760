#pragma once

// What the training CLI tests share: a tiny real dataset imported once per test binary, a tiny
// PAE configuration, the train-pae command line and the weights of a model file as bytes.
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "support/temp_dir.h"

namespace phasefusion::test {

// A dataset of 7 walks and 2 runs from ../shared's Bandai dataset 2 (enough for every split).
const std::filesystem::path& tiny_dataset();

// A PAE configuration small enough to train `steps` steps in seconds: dir/tiny.json.
std::filesystem::path tiny_config(const TempDir& dir, int steps, int checkpoint_every = 25);

std::vector<std::string> train_args(const std::filesystem::path& out, const std::filesystem::path& config);

// Every "pae.*" tensor of a model file, as bytes (for bit-for-bit comparisons).
std::map<std::string, std::string> weights(const std::filesystem::path& file);

}  // namespace phasefusion::test
