#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

namespace phasefusion::eval {

// What composition does to motion, as `phasefusion eval-compose` prints it (docs/composition.md):
//  - transitions: prompt pairs joined with and without the start pose and the cross-fade, and over
//    sweeps of the blend window and the pose's guidance weight: the position step across the join
//    against the clip's median frame step, FlowMDM's Peak Jerk and Area Under Jerk over a window
//    of `jerk_window` frames centred on the join, and how far the second segment strays from what
//    its prompt generates alone (mean over its frames of the nearest frame's root-relative distance);
//    real joins (the middle frame of each real clip of the split) as the reference row;
//  - start poses: real poses of the split given to prompts, the first frame's distance to them,
//    against the same prompts without a pose;
//  - loops: the seam error and step, travelling and in place;
//  - fps: one prompt at 60 fps against 20 fps at shared instants, root metres per second at 20, 30, 60;
//  - tempo: measured cadence (frames per cycle, autocorrelation) and root speed at 0.5, 1 and 2.
struct CompositionReportOptions {
    std::filesystem::path model, data_dir;
    std::string split = "test";
    int seeds         = 3;
    int steps         = 50;
    int jerk_window   = 30;
    int threads       = 0;
    bool quiet        = false;
};

std::string composition_report(const CompositionReportOptions& options);  // JSON

}  // namespace phasefusion::eval
