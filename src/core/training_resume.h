#pragma once

// What every resumable training command (train-pae, train-diffusion) does the same way around its
// checkpoints: decide whether a checkpoint may be resumed under a config, clear what a killed
// checkpoint write left behind, and keep the validation log beside the model.
#include <array>
#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <string_view>

namespace phasefusion {

// Config fields that change how long, or on how many threads, a run goes but not what it computes;
// a resumed run may change them (for example to extend the time budget).
inline constexpr std::array<std::string_view, 4> kResumableFields = {"time_budget_s", "threads",
                                                                     "validate_every", "checkpoint_every"};

// True when a run under config `now` may resume a checkpoint written under config `then`.
bool same_training(nlohmann::json now, nlohmann::json then);

// A run killed while writing leaves its AtomicFile temporaries (".NAME.tmp-XXXX") behind. The
// files they were for are intact (the rename never happened), so the leftovers of `own_files` in
// `dir` can go; anything else in the folder is left alone.
void remove_stale_temporaries(const std::filesystem::path& dir,
                              std::initializer_list<std::string_view> own_files);

// The log as JSON lines, replaced atomically (a reader never sees half a log).
void write_jsonl_atomic(const std::filesystem::path& path, const nlohmann::json& lines);

// The seed of everything random in training step `step` (batch choice, dropout masks): a function of
// the step alone, so a resumed run draws what an uninterrupted one would have.
inline uint64_t step_seed(int seed, int64_t step) {
    return static_cast<uint64_t>(seed) * 1000003ull + static_cast<uint64_t>(step);
}

// Cosine decay from lr_max at step 0 to lr_min at `steps` (and after).
double cosine_decay(double lr_max, double lr_min, int step, int steps);

}  // namespace phasefusion
