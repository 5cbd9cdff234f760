#pragma once

#include <torch/types.h>

#include <string>
#include <utility>
#include <vector>

#include "data/dataset_dir.h"
#include "phase/pae_data.h"
#include "phase/phase_codec.h"

namespace phasefusion::diffusion {

// The diffusion model's samples of one split (paper 3.3): every (window, pool entry) pair is one
// sample, so the W start poses of a window's segment pool are the periodicity-based augmentation.
// Per sample: X^0 = E(J[ts:te]) from the frozen PAE (computed once here, in batches), the start
// pose j = the normalised feature frame at ts, and the captions of the clip (texts/ID.txt; a clip
// without captions gets one empty caption, i.e. <unk>). Windows and pools come from PAEData with
// the PAE's own config and Mean/Std, so they match what the PAE was trained on.
// "waves the left hand" -> "waves the right hand": whole words left/right swapped, case kept.
std::string mirror_caption(const std::string& caption);

class DiffusionData {
  public:
    // all_pool_entries false: only each window's best segment (validation).
    // mirror: every clip's left/right mirror as a clip of its own, its captions with left and right
    // swapped (mirror_caption), as training augmentation.
    DiffusionData(const data::DatasetDir& dir, const std::string& split, const phase::PhaseCodec& codec,
                  bool all_pool_entries, bool mirror = false);

    int size() const { return static_cast<int>(items_.size()); }
    const phase::PAEData& windows() const { return windows_; }
    // (window, pool entry) of each sample, for PAEData::make_batch.
    const std::vector<std::pair<int, int>>& items() const { return items_; }
    const torch::Tensor& x0() const { return x0_; }        // [N, 3, M] (a, p, o)
    const torch::Tensor& poses() const { return poses_; }  // [N, D] normalised
    const std::vector<std::string>& captions(int sample) const;
    std::vector<std::string> all_captions() const;  // every caption of every clip, clip order
    double mean_period_frames() const { return mean_period_; }
    // [N, 3] float frames of each sample's window: period te - ts, lead-in ts, lead-out T - 1 - te.
    const torch::Tensor& timing() const { return timing_; }
    // The clip ID of a sample (mirrored clips end in "_M").
    const std::string& clip_id(int sample) const;

  private:
    phase::PAEData windows_;
    std::vector<std::pair<int, int>> items_;
    std::vector<std::vector<std::string>> clip_captions_;
    torch::Tensor x0_, poses_, timing_;
    double mean_period_ = 0;
};

}  // namespace phasefusion::diffusion
