#pragma once

// What the training CLI tests share: a tiny real dataset imported once per test binary, a tiny PAE
// trained on it once, tiny train-pae and train-diffusion configurations and command lines, and the
// weights of a model file as bytes.
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "support/temp_dir.h"

namespace phasefusion::test {

// A dataset of 7 walks and 2 runs from ../shared's Bandai dataset 2 (enough for every split).
const std::filesystem::path& tiny_dataset();

// A PAE configuration small enough to train `steps` steps in seconds: dir/tiny.json. It has encoder
// dropout, so that the kill-and-resume tests also cover the per-step reseeding of its masks.
std::filesystem::path tiny_config(const TempDir& dir, int steps, int checkpoint_every = 25);

std::vector<std::string> train_args(const std::filesystem::path& out, const std::filesystem::path& config);

// Every "pae.*" tensor of a model file, as bytes (for bit-for-bit comparisons).
std::map<std::string, std::string> weights(const std::filesystem::path& file);

// A pae.pfb trained for 20 steps on tiny_dataset(), once per test binary.
const std::filesystem::path& tiny_pae_model();

// dir/name, created, with tiny_pae_model() copied in: a folder train-diffusion can start in.
std::filesystem::path diffusion_model_dir(const TempDir& dir, const std::string& name);

// A diffusion configuration small enough to train `steps` steps in seconds: dir/tiny_diffusion.json.
std::filesystem::path tiny_diffusion_config(const TempDir& dir, int steps, int d_model = 32,
                                            int checkpoint_every = 10);

std::vector<std::string> train_diffusion_args(const std::filesystem::path& model_dir,
                                              const std::filesystem::path& config);

// Every "denoiser.*" and "text.*" tensor of a diffusion model file, as bytes.
std::map<std::string, std::string> diffusion_weights(const std::filesystem::path& file);

}  // namespace phasefusion::test
