#pragma once

#include <vector>

#include "motion/feature_frames.h"
#include "motion/hml_layout.h"

namespace phasefusion::eval {

// The nearest-clip metric of `eval-diffusion` and `eval-generate`: how close generated motion comes
// to some stretch of a real clip, phase-aligned by sliding, on root-relative joints (so neither the
// root's path nor its heading counts).

// The ric slice of raw features: joints 1..J-1 relative to the root, heading frame, metres:
// [T, (J-1) * 3] row-major.
std::vector<float> ric_rows(const motion::FeatureFrames& features, const motion::HmlLayout& layout);

// Which W frames of the query are compared: its first ones, or the W in its middle (offset
// (Tq - W) / 2), which skips a lead-in.
enum class QueryFrames { First, Middle };

// With W = min(window, Tq, Tc): the smallest, over offsets s = 0..Tc-W of the clip, mean over the W
// frames and n_joints joints of the Euclidean distance between query and clip[s..s+W) (metres).
// Rows are [T, n_joints * 3]. BadInput for sizes that do not match or W < 1.
double aligned_distance(const std::vector<float>& query, int query_frames, const std::vector<float>& clip,
                        int clip_frames, int n_joints, int window, QueryFrames frames = QueryFrames::First);

}  // namespace phasefusion::eval
