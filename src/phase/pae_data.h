#pragma once

#include <random>
#include <string>
#include <vector>

#include "data/dataset_dir.h"
#include "motion/feature_frames.h"
#include "phase/pae_batch.h"
#include "phase/pae_config.h"
#include "phase/segments.h"

namespace phasefusion::phase {

// One training or evaluation window of a clip, with its pool of primary segments (eq. 1), window
// frame indices.
struct PAEWindow {
    int clip = 0, begin = 0, length = 0;
    std::vector<Segment> pool;
};

// The clips of one split, normalised with the dataset's Mean/Std, cut into windows of at most
// window_frames (stride window_stride), each with its top-W (ts, te) pool.
class PAEData {
  public:
    // `mirror`: add every clip's left/right mirror as a clip of its own (id + "_M"), as training
    // augmentation; evaluation splits leave it off.
    PAEData(const data::DatasetDir& dir, const std::string& split, const PAEConfig& config,
            const std::vector<float>& mean, const std::vector<float>& std, bool mirror = false);

    const std::vector<std::string>& ids() const { return ids_; }
    const std::vector<PAEWindow>& windows() const { return windows_; }
    int n_skipped_short() const { return n_short_; }
    long long n_frames() const { return n_frames_; }

    // (window index, pool index) pairs -> a padded batch.
    PAEBatch make_batch(const std::vector<std::pair<int, int>>& items) const;
    // A random training batch; `rng` drives window and pool choice.
    PAEBatch sample_batch(int batch_size, std::mt19937_64& rng) const;

  private:
    PAEConfig config_;
    int dim_ = 0;
    std::vector<std::string> ids_;
    std::vector<motion::FeatureFrames> raw_, norm_;
    std::vector<PAEWindow> windows_;
    int n_short_        = 0;
    long long n_frames_ = 0;
};

// k and the periodic flag for frame t of a window of T frames with primary segment [ts, te]
// (eq. 2: k = (t - ts) / (te - ts) inside; eq. 3: ramps from 0 at the window ends to 1 at ts, te).
double time_control(int t, int T, int ts, int te, bool& periodic);

}  // namespace phasefusion::phase
