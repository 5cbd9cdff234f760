#pragma once

#include <vector>

#include "motion/feature_frames.h"

namespace phasefusion::phase {

// Primary-motion detection (paper 3.1, eq. 1, supplement 1): choose frames t_s < t_e that bound
// the repeatable part of a clip, and keep the W best pairs for periodicity-based augmentation.
// Frames are 0..T-1 (the paper's t_T is our T-1).
//
// With per-frame embeddings d_i and D(i, j) = ||d_i - d_j||_2 / scale, a pair costs (lower is
// better), exactly as eq. 1 writes it:
//   cost(t_s, t_e) = lambda1 D(t_s, t_e) - lambda2 (t_e - t_s) / (T - 1) - lambda3 D(t_e, T-1)
// The first term wants similar start and end poses (one motion circle), the second a long primary
// motion. The third is subtracted, so it rewards an end pose far from the clip's last pose: a t_e
// inside a still lead-out is as close to frame T-1 as a pose can be, so this term is what keeps
// the separate concluding segment out of [t_s, t_e] (see segments.cpp for why the sign is kept).
// Eq. 1 has no matching term for the lead-in.
//
// scale is the median of D over all pairs i < j (the median of the non-zero ones if more than half
// are 0, and 1 if all are), so the distance terms are O(1) whatever the embedding's units and the
// lambdas weigh them against the length term, which is in [0, 1].
struct SegmentConfig {
    double lambda1     = 1;    // start/end pose similarity
    double lambda2     = 1;    // length reward
    double lambda3     = 0.5;  // reward for t_e far from the last frame
    int min_length     = 10;   // frames: t_e - t_s >= min_length
    int pool_size      = 8;    // W: pairs kept per clip
    int min_separation = 3;    // frames: two kept pairs differ by >= this at t_s or at t_e

    // BadInput naming the field: lambdas finite and >= 0, min_length >= 1, pool_size >= 1,
    // min_separation >= 0.
    void validate() const;
};

struct Segment {
    int ts      = 0;  // first frame of the primary motion (k = 0)
    int te      = 0;  // last frame (k = 1)
    double cost = 0;
};

// D for embeddings d [n_frames, dim] row-major: [n_frames, n_frames] row-major, symmetric, zero
// diagonal, unnormalised Euclidean distances. BadInput unless n_frames >= 1, dim >= 1,
// d.size() == n_frames * dim and every value is finite (the field names the frame and column).
std::vector<double> distance_matrix(const std::vector<double>& d, int n_frames, int dim);

// The scale that find_segments divides distances by (see above), from a distance matrix.
double median_pair_distance(const std::vector<double>& distances, int n_frames);

// Up to pool_size pairs in increasing cost (ties: smaller ts, then smaller te), best first. All
// pairs with te - ts >= min_length are ranked and taken greedily, skipping a pair with
// |ts - ts'| < min_separation and |te - te'| < min_separation for a kept pair (ts', te'), so kept
// pairs differ in their start or their end pose. When n_frames < min_length + 1
// no pair is long enough and the single pair (0, n_frames - 1) is returned. BadInput as
// distance_matrix, and for n_frames < 2, n_frames > 4096 or an invalid config.
std::vector<Segment> find_segments(const std::vector<double>& d, int n_frames, int dim,
                                   const SegmentConfig& config);

// The same from a distance matrix [n_frames, n_frames] (normalised here, as above), e.g. one
// already computed for plotting. BadInput for a wrong size or non-finite or negative entries.
std::vector<Segment> find_segments_from_distances(const std::vector<double>& distances, int n_frames,
                                                  const SegmentConfig& config);

// Per-frame embedding d_i for eq. 1 without a trained auto-encoder (supplement 1 uses one): the
// HumanML3D features normalised with (x - mean) / std, restricted to the pose slices ric, rot6d and
// local_velocity (root motion and foot contacts say nothing about the pose cycle). Returns
// [n_frames, pose_embedding_dim(layout)] row-major. The number of joints is inferred from the
// feature dim (263: 22 joints, 251: 21). BadInput for a dim that is no HumanML3D layout, mean/std
// of another length, std <= 0 or non-finite, or a non-finite feature (named by slice and frame).
std::vector<double> pose_embedding(const motion::FeatureFrames& features,
                                   const std::vector<float>& stats_mean, const std::vector<float>& stats_std);

// Columns per frame of pose_embedding for features of this dim (BadInput if no layout has it).
int pose_embedding_dim(int feature_dim);

}  // namespace phasefusion::phase

namespace phasefusion::phase {

// The PAE encoder's input (paper 3.2): frames [ts, te] of `frames` (normalised features) resampled
// linearly to `n` frames, channel-major [D, n] as the encoder's conv reads it. BadInput unless
// 0 <= ts < te < frames.n_frames and n >= 2.
std::vector<float> resample_segment(const motion::FeatureFrames& frames, int ts, int te, int n);

}  // namespace phasefusion::phase
