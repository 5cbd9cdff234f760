#include "phase/segments.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "core/error.h"
#include "motion/hml_layout.h"

namespace phasefusion::phase {

// Why eq. 1's third term keeps its minus sign. The paper writes
//   argmin lambda1 ||d_ts - d_te|| - lambda2 (te - ts) / t_T - lambda3 ||d_te - d_tT||
// and says "the third term excludes the separate segments". Read as written, minimising rewards a
// t_e whose pose is far from the final pose. Clips in HumanML3D mostly end in a still concluding
// pose; every t_e inside that lead-out has d_te ~ d_tT, i.e. the smallest possible reward, so the
// term pushes t_e back into the moving part, which is exactly "excluding" the separate segment.
// With a plus sign the term would instead pull t_e towards poses that look like the last one, into
// the lead-out, and together with the length term it would favour (0, T-1) on any clip that starts
// and ends at rest: the opposite of the stated purpose. So the sign is implemented as written; the
// test SegmentsTest.ThirdTermExcludesTheLeadOut shows the lead-out being chosen once lambda3 = 0.
// Eq. 1 is asymmetric: nothing similar excludes a lead-in, which is why the default lambda3 is
// modest (0.5) and the pool keeps several pairs.

namespace {

// All O(T^2) pairs are ranked; HumanML3D clips have at most 196 frames, imports cut longer takes.
constexpr int kMaxSegmentFrames = 4096;

void check_square(const std::vector<double>& distances, int n_frames) {
    PF_EXPECT_INPUT(n_frames >= 1, (Where{"", 0, "n_frames"}), "need at least 1 frame, got {}", n_frames);
    const size_t n = static_cast<size_t>(n_frames);
    PF_EXPECT_INPUT(distances.size() == n * n, (Where{"", 0, "distances"}),
                    "expected [{}, {}] = {} values, got {}", n, n, n * n, distances.size());
    for (size_t i = 0; i < distances.size(); ++i)
        PF_EXPECT_INPUT(std::isfinite(distances[i]) && distances[i] >= 0,
                        (Where{"", 0, fmt::format("distances[{}, {}]", i / n, i % n)}),
                        "distances must be finite and >= 0, got {}", distances[i]);
}

}  // namespace

void SegmentConfig::validate() const {
    const std::pair<const char*, double> lambdas[] = {
        {"lambda1", lambda1}, {"lambda2", lambda2}, {"lambda3", lambda3}};
    for (const auto& [name, value] : lambdas)
        PF_EXPECT_INPUT(std::isfinite(value) && value >= 0, (Where{"", 0, name}),
                        "must be finite and >= 0, got {}", value);
    PF_EXPECT_INPUT(min_length >= 1, (Where{"", 0, "min_length"}), "must be >= 1 frame, got {}", min_length);
    PF_EXPECT_INPUT(pool_size >= 1, (Where{"", 0, "pool_size"}), "must be >= 1, got {}", pool_size);
    PF_EXPECT_INPUT(min_separation >= 0, (Where{"", 0, "min_separation"}), "must be >= 0 frames, got {}",
                    min_separation);
}

std::vector<double> distance_matrix(const std::vector<double>& d, int n_frames, int dim) {
    PF_EXPECT_INPUT(n_frames >= 1, (Where{"", 0, "n_frames"}), "need at least 1 frame, got {}", n_frames);
    PF_EXPECT_INPUT(dim >= 1, (Where{"", 0, "dim"}), "frame embeddings need at least 1 column, got {}", dim);
    const size_t t_count = static_cast<size_t>(n_frames), f_count = static_cast<size_t>(dim);
    PF_EXPECT_INPUT(d.size() == t_count * f_count, (Where{"", 0, "d"}),
                    "expected [{}, {}] = {} values, got {}", n_frames, dim, t_count * f_count, d.size());
    for (size_t i = 0; i < d.size(); ++i)
        PF_EXPECT_INPUT(std::isfinite(d[i]),
                        (Where{"", 0, fmt::format("d[frame {}, column {}]", i / f_count, i % f_count)}),
                        "not finite ({})", d[i]);

    std::vector<double> distances(t_count * t_count, 0.0);  // [T, T]
    for (size_t i = 0; i < t_count; ++i) {
        const double* a = &d[i * f_count];
        for (size_t j = i + 1; j < t_count; ++j) {
            const double* b = &d[j * f_count];
            double sum      = 0;
            for (size_t c = 0; c < f_count; ++c) sum += (a[c] - b[c]) * (a[c] - b[c]);
            distances[i * t_count + j] = distances[j * t_count + i] = std::sqrt(sum);
        }
    }
    return distances;
}

double median_pair_distance(const std::vector<double>& distances, int n_frames) {
    check_square(distances, n_frames);
    const size_t n = static_cast<size_t>(n_frames);
    std::vector<double> upper;
    upper.reserve(n * (n - 1) / 2);
    for (size_t i = 0; i < n; ++i)
        for (size_t j = i + 1; j < n; ++j) upper.push_back(distances[i * n + j]);
    auto median = [](std::vector<double>& v) {
        auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
        std::nth_element(v.begin(), mid, v.end());
        return *mid;
    };
    if (upper.empty()) return 1.0;
    if (double m = median(upper); m > 0) return m;
    // A mostly still clip: more than half the pairs are identical poses.
    std::erase(upper, 0.0);
    return upper.empty() ? 1.0 : median(upper);
}

std::vector<Segment> find_segments_from_distances(const std::vector<double>& distances, int n_frames,
                                                  const SegmentConfig& config) {
    config.validate();
    check_square(distances, n_frames);
    PF_EXPECT_INPUT(n_frames >= 2, (Where{"", 0, "n_frames"}),
                    "need at least 2 frames to choose ts < te, got {}", n_frames);
    PF_EXPECT_INPUT(
        n_frames <= kMaxSegmentFrames, (Where{"", 0, "n_frames"}),
        "{} frames is too long to rank every (ts, te) pair; cut the clip into windows of at most {}",
        n_frames, kMaxSegmentFrames);
    const int last     = n_frames - 1;
    const double scale = median_pair_distance(distances, n_frames);
    auto dist = [&](int i, int j) { return distances[static_cast<size_t>(i) * n_frames + j] / scale; };
    auto cost = [&](int ts, int te) {  // eq. 1
        return config.lambda1 * dist(ts, te) - config.lambda2 * (te - ts) / last -
               config.lambda3 * dist(te, last);
    };

    if (last < config.min_length) return {Segment{0, last, cost(0, last)}};

    std::vector<Segment> candidates;
    for (int ts = 0; ts + config.min_length <= last; ++ts)
        for (int te = ts + config.min_length; te <= last; ++te) candidates.push_back({ts, te, cost(ts, te)});
    std::sort(candidates.begin(), candidates.end(), [](const Segment& a, const Segment& b) {
        if (a.cost != b.cost) return a.cost < b.cost;
        if (a.ts != b.ts) return a.ts < b.ts;
        return a.te < b.te;
    });

    std::vector<Segment> pool;
    for (const Segment& c : candidates) {
        if (pool.size() == static_cast<size_t>(config.pool_size)) break;
        const bool too_close = std::any_of(pool.begin(), pool.end(), [&](const Segment& kept) {
            return std::abs(c.ts - kept.ts) < config.min_separation &&
                   std::abs(c.te - kept.te) < config.min_separation;
        });
        if (!too_close) pool.push_back(c);
    }
    return pool;
}

std::vector<Segment> find_segments(const std::vector<double>& d, int n_frames, int dim,
                                   const SegmentConfig& config) {
    config.validate();
    PF_EXPECT_INPUT(n_frames >= 2, (Where{"", 0, "n_frames"}),
                    "need at least 2 frames to choose ts < te, got {}", n_frames);
    return find_segments_from_distances(distance_matrix(d, n_frames, dim), n_frames, config);
}

namespace {

motion::HmlLayout layout_for_dim(int feature_dim) {
    // HumanML3D's dim is 12 J - 1 (4 root + 3 (J-1) ric + 6 (J-1) rot6d + 3 J velocity + 4 contacts).
    const int joints = (feature_dim + 1) / 12;
    PF_EXPECT_INPUT(joints >= 2 && motion::HmlLayout(joints).dim == feature_dim, (Where{"", 0, "dim"}),
                    "{} feature columns is no HumanML3D layout (263 for 22 joints, 251 for 21)", feature_dim);
    return motion::HmlLayout(joints);
}

}  // namespace

int pose_embedding_dim(int feature_dim) {
    const motion::HmlLayout layout = layout_for_dim(feature_dim);
    return layout.ric.size + layout.rot6d.size + layout.local_velocity.size;
}

std::vector<double> pose_embedding(const motion::FeatureFrames& features,
                                   const std::vector<float>& stats_mean,
                                   const std::vector<float>& stats_std) {
    const motion::HmlLayout layout = layout_for_dim(features.dim);
    const size_t dim               = static_cast<size_t>(features.dim);
    PF_EXPECT_INPUT(features.n_frames >= 1, (Where{"", 0, "n_frames"}), "no frames");
    PF_EXPECT_INPUT(features.values.size() == static_cast<size_t>(features.n_frames) * dim,
                    (Where{"", 0, "features"}), "expected [{}, {}] values, got {}", features.n_frames, dim,
                    features.values.size());
    PF_EXPECT_INPUT(stats_mean.size() == dim, (Where{"", 0, "stats_mean"}),
                    "{} values for {} feature columns", stats_mean.size(), dim);
    PF_EXPECT_INPUT(stats_std.size() == dim, (Where{"", 0, "stats_std"}), "{} values for {} feature columns",
                    stats_std.size(), dim);

    const motion::Slice slices[] = {layout.ric, layout.rot6d, layout.local_velocity};
    for (const motion::Slice& s : slices)
        for (int c = s.begin; c < s.end(); ++c) {
            PF_EXPECT_INPUT(std::isfinite(stats_mean[c]),
                            (Where{"", 0, "stats_mean " + layout.describe_column(c)}), "not finite");
            PF_EXPECT_INPUT(std::isfinite(stats_std[c]) && stats_std[c] > 0,
                            (Where{"", 0, "stats_std " + layout.describe_column(c)}),
                            "must be finite and > 0, got {}", stats_std[c]);
        }

    const size_t out_dim = static_cast<size_t>(pose_embedding_dim(features.dim));
    std::vector<double> d(static_cast<size_t>(features.n_frames) * out_dim);  // [T, out_dim]
    for (int t = 0; t < features.n_frames; ++t) {
        const float* in = features.row(t);
        double* out     = &d[static_cast<size_t>(t) * out_dim];
        for (const motion::Slice& s : slices)
            for (int c = s.begin; c < s.end(); ++c) {
                PF_EXPECT_INPUT(std::isfinite(in[c]),
                                (Where{"", 0, fmt::format("{}, frame {}", layout.describe_column(c), t)}),
                                "not finite");
                *out++ = (static_cast<double>(in[c]) - stats_mean[c]) / stats_std[c];
            }
    }
    return d;
}

}  // namespace phasefusion::phase

namespace phasefusion::phase {

std::vector<float> resample_segment(const motion::FeatureFrames& f, int ts, int te, int n) {
    PF_EXPECT_INPUT(0 <= ts && ts < te && te < f.n_frames, (Where{"", 0, "segment"}),
                    "[{}, {}] is not a segment of {} frames", ts, te, f.n_frames);
    PF_EXPECT_INPUT(n >= 2, (Where{"", 0, "encoder_frames"}), "needs >= 2 frames, got {}", n);
    const int D = f.dim;
    std::vector<float> out(static_cast<size_t>(D) * n);
    for (int l = 0; l < n; ++l) {
        const double x = ts + (te - ts) * static_cast<double>(l) / static_cast<double>(n - 1);
        const int x0 = static_cast<int>(x), x1 = std::min(x0 + 1, te);
        const double u = x - x0;
        for (int k = 0; k < D; ++k)
            out[static_cast<size_t>(k) * n + l] =
                static_cast<float>((1 - u) * f.row(x0)[k] + u * f.row(x1)[k]);
    }
    return out;
}

}  // namespace phasefusion::phase
