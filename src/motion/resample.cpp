#include "motion/resample.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace phasefusion::motion {
namespace {

void check_rates(double source_fps, double target_fps) {
    PF_EXPECT_INPUT(std::isfinite(source_fps) && source_fps > 0, (Where{"", 0, "fps"}),
                    "source frame rate {} must be a positive number", source_fps);
    PF_EXPECT_INPUT(std::isfinite(target_fps) && target_fps > 0, (Where{"", 0, "fps"}),
                    "target frame rate {} must be a positive number", target_fps);
}

}  // namespace

int resampled_frame_count(int n_frames, double source_fps, double target_fps) {
    check_rates(source_fps, target_fps);
    if (n_frames <= 0) return 0;
    // The epsilon absorbs rounding in the ratio (30 -> 20 fps of 265 frames must give 177, not 176).
    double last = (n_frames - 1) * (target_fps / source_fps);
    return static_cast<int>(std::floor(last + 1e-9)) + 1;
}

JointPositions resample_linear(const JointPositions& positions, double source_fps, double target_fps) {
    const int n_out = resampled_frame_count(positions.n_frames, source_fps, target_fps);
    JointPositions out(n_out, positions.n_joints);
    const double step = source_fps / target_fps;
    for (int k = 0; k < n_out; ++k) {
        double s = k * step;
        int t0   = std::min(static_cast<int>(std::floor(s + 1e-9)), positions.n_frames - 1);
        int t1   = std::min(t0 + 1, positions.n_frames - 1);
        double w = std::clamp(s - t0, 0.0, 1.0);
        if (w < 1e-9) w = 0;  // hit source frames exactly, so 60 -> 30 fps copies every other frame
        for (int j = 0; j < positions.n_joints; ++j)
            out.set(k, j, positions.at(t0, j) * (1 - w) + positions.at(t1, j) * w);
    }
    return out;
}

}  // namespace phasefusion::motion
